"""The graph's messages as another stack sees them: each topic's bytes, written by the package's
own encoders, are read by rclpy as the topic's declared standard type, with the stamp ``t_k``,
the documented fields in their documented places, and the package's decoders give back what
was encoded."""

import math
from typing import Any

import pytest
from rclpy.serialization import deserialize_message

from suspension_regen.config import NODE_NAMES
from suspension_regen.model.quarter_car import GRAVITY_MPS2, QuarterCarState
from suspension_regen.nodes import interfaces as ifc

RATE_HZ = 1000.0
STEP = 1234
TIME_NS = ifc.time_ns_of(STEP, RATE_HZ)


def typed(topic, data):
    """The message as rclpy reads it from the bytes, its stamp checked to be ``t_k``."""
    message = deserialize_message(data, topic.type)
    header = getattr(message, "header", message)  # drive_mode is a bare Header
    assert header.stamp.sec * 10**9 + header.stamp.nanosec == TIME_NS
    assert ifc.step_of_bytes(data, RATE_HZ) == STEP
    return message


def test_a_steps_time_is_exact_in_nanoseconds_and_back():
    assert TIME_NS == 1_234_000_000
    assert ifc.time_ns_of(3, 3.0) == 10**9
    for rate in (100.0, 1000.0, 7919.0):
        for step in (0, 1, 999, 123_457):
            assert round(ifc.time_ns_of(step, rate) * rate / 1e9) == step
    stamp = ifc.stamp(STEP, RATE_HZ)
    assert (stamp.sec, stamp.nanosec) == (1, 234_000_000)


def test_every_topic_names_the_graphs_own_nodes():
    for topic in ifc.STEP_TOPICS:
        assert topic.publisher in NODE_NAMES, topic.name
        assert set(topic.readers) <= set(NODE_NAMES), topic.name
        assert topic.fields, topic.name


def test_the_road_and_the_clock():
    data = ifc.road_profile(TIME_NS, 12.5, -0.0031)
    point = typed(ifc.ROAD_PROFILE, data).point
    assert (point.x, point.y, point.z) == (12.5, 0.0, -0.0031)
    assert ifc.road_profile_of(data) == (12.5, -0.0031)
    clock = deserialize_message(ifc.clock(TIME_NS), ifc.CLOCK.type).clock
    assert clock.sec * 10**9 + clock.nanosec == TIME_NS


def test_the_plant_state_carries_positions_velocities_and_forces_per_joint():
    state = QuarterCarState(0.31, -0.12, 0.012, -0.004, 1.5, -20.0, 0.016, -0.0042, 310.0)
    data = ifc.plant_message(TIME_NS, ifc.plant_joints(state, 0.05, 400.0, 40.0, -120.0))
    message = typed(ifc.PLANT_STATE, data)
    assert list(message.name) == ["body", "wheel", "suspension", "tire"]
    assert list(message.position) == [0.012, -0.004, 0.016, -0.0042]
    assert list(message.velocity) == pytest.approx([0.31, -0.12, 0.43, -0.17])
    assert list(message.effort) == pytest.approx([600.0, -800.0, -120.0, 310.0])
    joints = ifc.plant_joints_of(data)
    assert joints == ifc.plant_joints(state, 0.05, 400.0, 40.0, -120.0)
    assert ifc.plant_state_of(joints, 400.0, 40.0) == pytest.approx(state)
    imu = typed(ifc.BODY_IMU, ifc.specific_force(TIME_NS, 1.5 + GRAVITY_MPS2))
    assert imu.linear_acceleration.z == pytest.approx(1.5 + GRAVITY_MPS2)
    assert imu.orientation_covariance[0] == -1.0


def test_forces_and_the_drive():
    for topic, encode in (
        (ifc.FORCE_COMMAND, ifc.force_command),
        (ifc.LINKAGE_FORCE, ifc.linkage_force),
    ):
        data = encode(TIME_NS, -512.25)
        assert typed(topic, data).wrench.force.z == -512.25
        assert ifc.force_of(data) == -512.25
    for drive in ("off", "regenerate", "motor"):
        data = ifc.drive_mode(TIME_NS, drive)
        assert typed(ifc.DRIVE_MODE, data).frame_id == drive
        assert ifc.drive_of(data) == drive


def test_the_linkage_and_the_energy_vectors():
    state = ifc.LinkageState(2.1, 310.0, -0.4, -120.0, 3.5, -0.9)
    data = ifc.linkage_state(TIME_NS, state)
    message = typed(ifc.LINKAGE_STATE, data)
    assert list(message.name) == ["disc", "rotor"]
    assert list(message.position) == [2.1, 310.0]
    assert ifc.linkage_state_of(data) == state
    cases: tuple[tuple[Any, Any, Any, Any], ...] = (
        (ifc.DC_OUTPUT, ifc.dc_output, ifc.dc_output_of, ifc.DcOutput(1e-3, 2e-4, 0.011)),
        (ifc.ENERGY_POWER, ifc.energy_power, ifc.energy_power_of, ifc.EnergyPower(4.0, 1.0, 3.0)),
        (ifc.STORAGE_BUS, ifc.storage_bus, ifc.storage_bus_of, ifc.StorageBus(12.1, 0.05, 12.0)),
    )
    for topic, encode, decode, values in cases:
        data = encode(TIME_NS, values)
        vector = typed(topic, data).vector
        assert (vector.x, vector.y, vector.z) == tuple(values)
        assert decode(data) == values


def test_the_bus_state_is_a_battery_state_of_one_cell():
    state = ifc.StorageState(12.5, -0.75, 0.02, 0.05, 0.4, 2, 1, 12.4)
    data = ifc.storage_state(TIME_NS, state)
    battery = typed(ifc.STORAGE_STATE, data)
    assert battery.voltage == pytest.approx(12.5) and battery.current == pytest.approx(-0.75)
    assert battery.percentage == pytest.approx(0.4)
    assert list(battery.cell_voltage) == [pytest.approx(12.4)]
    assert battery.present
    decoded = ifc.storage_state_of(data)
    assert decoded == ifc.carried(state) and decoded != state  # 32-bit floats on the wire
    assert decoded[:2] == pytest.approx((12.5, -0.75))
    assert math.isnan(
        deserialize_message(
            ifc.storage_state(TIME_NS, state._replace(percentage=math.nan)), ifc.STORAGE_STATE.type
        ).percentage
    )
