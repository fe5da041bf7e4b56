"""Each topic's codec: what a reader in this process takes (the values) is what a reader over
DDS decodes from the bytes, and what a held writer keeps as numbers rebuilds the same values."""

from rclpy.serialization import deserialize_message

from suspension_regen.model.quarter_car import GRAVITY_MPS2, QuarterCarState
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.codecs import codec_of
from suspension_regen.nodes.step_message import StepMessage

RATE_HZ = 1000.0
STEP = 1234
TIME_NS = ifc.time_ns_of(STEP, RATE_HZ)


def test_every_topics_values_survive_their_bytes_exactly():
    """What a reader in this process takes (the values) is what a reader over DDS decodes."""
    state = QuarterCarState(0.31, -0.12, 0.012, -0.004, 1.5, -20.0, 0.016, -0.0042, 310.0)
    values = {
        ifc.ROAD_PROFILE: (12.5, -0.0031),
        ifc.CLOCK: None,
        ifc.PLANT_STATE: ifc.plant_joints(state, 0.05, 400.0, 40.0, -120.0),
        ifc.BODY_IMU: 1.5 + GRAVITY_MPS2,
        ifc.FORCE_COMMAND: -512.25,
        ifc.DRIVE_MODE: "regenerate",
        ifc.LINKAGE_STATE: ifc.LinkageState(2.1, 310.0, -0.4, -120.0, 3.5, -0.9),
        ifc.LINKAGE_FORCE: 0.1,
        ifc.DC_OUTPUT: ifc.DcOutput(1e-3, 2e-4, 0.011),
        ifc.ENERGY_POWER: ifc.EnergyPower(4.0, 1.0, 3.0),
        ifc.STORAGE_BUS: ifc.StorageBus(12.1, 0.05, 12.0),
        ifc.STORAGE_STATE: ifc.carried(ifc.StorageState(12.5, -0.75, 0.02, 0.05, 0.4, 2, 1, 12.4)),
        ifc.BODY_ACCEL: (0.4, -0.02, 0.01),
    }
    assert set(values) == {*ifc.STEP_TOPICS, ifc.BODY_ACCEL}
    for topic, sent in values.items():
        message = StepMessage(codec_of(topic), STEP, TIME_NS, sent)
        received = StepMessage.received(codec_of(topic), message.data, RATE_HZ)
        assert received.step == STEP and received.time_ns == TIME_NS, topic.name
        assert received.values == sent, topic.name
        codec = codec_of(topic)
        numbers = codec.flatten(sent)
        assert len(numbers) == codec.width, topic.name
        assert codec.rebuild([float(n) for n in numbers]) == sent, topic.name
        if topic != ifc.CLOCK:
            typed = deserialize_message(message.data, topic.type)
            header = getattr(typed, "header", typed)
            assert header.stamp.sec * 10**9 + header.stamp.nanosec == TIME_NS, topic.name
