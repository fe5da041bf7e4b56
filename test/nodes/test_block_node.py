"""Lockstep stepping of a block node, on a local bus in this process: a step is taken only once
every input it needs is there, steps are taken in order and each once, whatever order the
messages come in, a node's inputs lag as it declares, and a block that fails ends the node with
a message naming the step and the block."""

import math

import pytest
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

from suspension_regen.config import SPECS, resolve
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.block_node import BlockNode, Input, NodePhase, require_finite
from suspension_regen.nodes.codecs import codec_of
from suspension_regen.nodes.step_message import StepMessage
from suspension_regen.nodes.transport import LocalBus

STEPS = 6


class Probe(BlockNode):
    """A bus node that only records what each step was given: the linkage's output of the same
    step and, from step 1 on, the bus of the step before."""

    block = "rectifier_supercap"
    inputs = (Input(ifc.DC_OUTPUT), Input(ifc.STORAGE_BUS, lag=1, first_step=1))
    fail_at: int | None = None

    def configure(self, config):
        self.taken = []
        self.publisher(ifc.STORAGE_STATE)

    def on_step(self, step, messages):
        if step == self.fail_at:
            raise ZeroDivisionError("division by zero")
        stamps = {name: int(values[0]) for name, values in messages.items()}
        self.taken.append((step, stamps))


@pytest.fixture
def probe():
    import rclpy

    context = rclpy.Context()
    rclpy.init(context=context)
    config = resolve(None, [f"sim.duration_s={STEPS / 1000}", "sim.rate_hz=1000"])
    overrides = [
        Parameter(SPECS[key].name, value=config[key]) for key in ("sim.duration_s", "sim.rate_hz")
    ]
    bus = LocalBus()
    node = Probe(
        shared_values=config.values,
        local_bus=bus,
        context=context,
        parameter_overrides=overrides,
    )
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
    yield node, bus
    node.destroy_node()
    rclpy.shutdown(context=context)


def dc(step):
    """The linkage's output of ``step``, its first value the step, as the bus hands it on."""
    return message(ifc.DC_OUTPUT, step, ifc.DcOutput(float(step), 0.0, 0.0))


def bus_at(step):
    return message(ifc.STORAGE_BUS, step, ifc.StorageBus(float(step), 0.0, 0.0))


def message(topic, step, values):
    return StepMessage(codec_of(topic), step, ifc.time_ns_of(step, 1000.0), values)


def deliver(bus, topic, sent):
    bus.publish(topic.name, sent)
    bus.drain()


def test_a_step_waits_for_every_input_and_steps_come_in_order(probe):
    node, bus = probe
    for step in (2, 0, 1):
        deliver(bus, ifc.DC_OUTPUT, dc(step))
    assert [step for step, _ in node.taken] == [0]  # step 1 also needs the bus of step 0
    deliver(bus, ifc.STORAGE_BUS, bus_at(1))
    assert [step for step, _ in node.taken] == [0]
    deliver(bus, ifc.STORAGE_BUS, bus_at(0))
    assert [step for step, _ in node.taken] == [0, 1, 2]
    assert node.taken[2] == (2, {ifc.DC_OUTPUT.name: 2, ifc.STORAGE_BUS.name: 1})
    assert node.taken[0] == (0, {ifc.DC_OUTPUT.name: 0})
    for step in range(3, STEPS):
        deliver(bus, ifc.STORAGE_BUS, bus_at(step - 1))
        deliver(bus, ifc.DC_OUTPUT, dc(step))
    assert [step for step, _ in node.taken] == list(range(STEPS))
    assert node.phase == NodePhase.FINISHED
    assert all(not buffer for buffer in node._buffers.values())
    deliver(bus, ifc.DC_OUTPUT, dc(STEPS))
    assert len(node.taken) == STEPS


def test_an_inactive_node_holds_its_steps_and_steps_on_once_active_again(probe):
    """``deactivate`` holds the node between steps (its inputs are kept), ``activate`` steps on
    from where it stopped; a transition its state does not have is refused, not raised."""
    node, bus = probe
    deliver(bus, ifc.DC_OUTPUT, dc(0))
    assert node.trigger_deactivate() == TransitionCallbackReturn.SUCCESS
    assert node.lifecycle_state() == "inactive"
    deliver(bus, ifc.STORAGE_BUS, bus_at(0))
    deliver(bus, ifc.DC_OUTPUT, dc(1))
    assert [step for step, _ in node.taken] == [0]
    assert node.trigger_deactivate() == TransitionCallbackReturn.FAILURE
    assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
    assert [step for step, _ in node.taken] == [0, 1]


def test_cleanup_takes_a_node_back_to_before_its_first_step(probe):
    node, bus = probe
    deliver(bus, ifc.DC_OUTPUT, dc(0))
    deliver(bus, ifc.STORAGE_BUS, bus_at(0))
    assert node.trigger_deactivate() == TransitionCallbackReturn.SUCCESS
    assert node.trigger_cleanup() == TransitionCallbackReturn.SUCCESS
    assert (node.lifecycle_state(), node.config, node.next_step) == ("unconfigured", None, 0)
    assert not node.is_ready() and all(not buffer for buffer in node._buffers.values())
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
    deliver(bus, ifc.DC_OUTPUT, dc(0))
    assert [step for step, _ in node.taken] == [0]
    assert node.trigger_shutdown() == TransitionCallbackReturn.SUCCESS
    assert node.lifecycle_state() == "finalized"


def test_a_block_that_fails_ends_the_node_naming_its_step(probe):
    node, bus = probe
    node.fail_at = 1
    deliver(bus, ifc.STORAGE_BUS, bus_at(0))
    for step in range(3):
        deliver(bus, ifc.DC_OUTPUT, dc(step))
    assert [step for step, _ in node.taken] == [0]
    assert node.phase == NodePhase.FINISHED
    assert node.failure is not None
    assert str(node.failure) == (
        "step 1: the rectifier_supercap block failed (ZeroDivisionError: division by zero);"
        " the run diverged"
    )


def test_an_output_that_is_no_longer_finite_is_refused():
    require_finite(1.0, -2.0, 0.0)
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(FloatingPointError):
            require_finite(1.0, bad)
    with pytest.raises(FloatingPointError):
        require_finite(math.inf, -math.inf)
