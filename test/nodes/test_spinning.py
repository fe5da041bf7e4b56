"""The events executor spun in slices: a slice ends on time even while callbacks keep coming
(the lockstep graph never lets the queue run empty), and at once when a callback ends it."""

import time

import pytest
import rclpy
from rclpy.experimental import EventsExecutor

from suspension_regen.nodes.spinning import SliceSpinner


@pytest.fixture
def busy_node():
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("spinning_test", context=context)
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()
    context.try_shutdown()


def test_a_slice_ends_on_time_while_callbacks_keep_coming(busy_node):
    node, executor = busy_node
    calls = []
    node.create_timer(0.0, lambda: calls.append(time.monotonic()))  # always ready: never idle
    spinner = SliceSpinner(executor, node, slice_s=0.05)
    began = time.monotonic()
    for _ in range(5):
        spinner.spin_slice()
    took = time.monotonic() - began
    assert len(calls) > 50  # the executor did run the callbacks
    assert took < 1.0  # five slices of 50 ms, not an endless spin


def test_a_callback_that_ends_the_slice_ends_it_at_once(busy_node):
    node, executor = busy_node
    spinner = SliceSpinner(executor, node, slice_s=5.0)
    node.create_timer(0.01, spinner.end_slice)
    began = time.monotonic()
    spinner.spin_slice()
    assert time.monotonic() - began < 1.0
