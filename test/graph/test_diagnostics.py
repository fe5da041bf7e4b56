"""The run's one ``/diagnostics`` subscription: every array reaches every corner's monitor and
the ``also`` hook, and is recorded once; a fault quotes what the surviving nodes said, waiting a
moment for them and no longer."""

import time
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor

from suspension_regen.graph import diagnostics
from suspension_regen.graph.diagnostics import listen_to_diagnostics, what_the_nodes_say
from suspension_regen.nodes import interfaces as ifc


class Monitor:
    """A corner's monitor as the subscription sees it."""

    def __init__(self, says="", progress_at=None):
        self.fed = []
        self.says = says
        self.progress_at = time.monotonic() if progress_at is None else progress_at

    def feed_diagnostics(self, message):
        self.fed.append(message)

    def diagnosed(self):
        return self.says


def monitors(*sayings: str, progress_at=None) -> list[Any]:
    return [Monitor(says, progress_at) for says in sayings]


class Recorder:
    def __init__(self):
        self.topics, self.written = [], []

    def add_topic(self, name, kind, **qos):
        self.topics.append(name)

    def write(self, name, data, stamp_ns):
        self.written.append((name, stamp_ns))


class Spinner:
    def __init__(self):
        self.slices = 0

    def spin_slice(self):
        self.slices += 1
        time.sleep(0.01)


def test_every_array_reaches_every_monitor_and_is_recorded_once():
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("diagnostics_test", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        corners = monitors("", "")
        recorder, also = Recorder(), list[Any]()
        listen_to_diagnostics(node, corners, recorder, also.append)
        assert recorder.topics == [ifc.DIAGNOSTICS.name]
        publisher = node.create_publisher(
            DiagnosticArray, ifc.DIAGNOSTICS.name, ifc.DIAGNOSTICS_QOS
        )
        array = DiagnosticArray(status=[DiagnosticStatus(name="/x/road_profile", message="ok")])
        array.header.stamp.sec = 3
        deadline = time.monotonic() + 10
        while not also and time.monotonic() < deadline:
            publisher.publish(array)
            executor.spin_once(timeout_sec=0.1)
        assert also and all(len(monitor.fed) == len(also) for monitor in corners)
        assert recorder.written[0] == (ifc.DIAGNOSTICS.name, 3_000_000_000)
        assert len(recorder.written) == len(also)
    finally:
        executor.shutdown()
        context.try_shutdown()


def test_a_fault_quotes_what_the_nodes_said():
    said = what_the_nodes_say(Spinner(), monitors("", "quarter_car: stalled at step 9"))
    assert said == "; /diagnostics: quarter_car: stalled at step 9"


def test_a_fault_waits_for_silent_nodes_a_moment_and_no_longer():
    spinner = Spinner()
    began = time.monotonic()
    assert what_the_nodes_say(spinner, monitors("")) == ""
    waited = time.monotonic() - began
    assert diagnostics.NOTICE_S <= waited < diagnostics.NOTICE_S + 1.0 and spinner.slices > 10
    assert what_the_nodes_say(None, monitors("x")) == ""


def test_the_wait_runs_from_the_last_progress_not_from_the_fault():
    """A stall is named a second after the last progress: the watchdogs get what is left of
    ``NOTICE_S`` from then, not ``NOTICE_S`` more (which would push the line past 2 s)."""
    spinner = Spinner()
    began = time.monotonic()
    quiet = monitors("", "", progress_at=began - 1.0)
    quiet[1].progress_at = began - 0.2
    assert what_the_nodes_say(spinner, quiet) == ""
    waited = time.monotonic() - began
    assert diagnostics.NOTICE_S - 1.0 <= waited < diagnostics.NOTICE_S - 0.8, waited
    long_ago = monitors("", progress_at=began - 10.0)
    began = time.monotonic()
    assert what_the_nodes_say(spinner, long_ago) == ""
    assert time.monotonic() - began < 0.1
