"""A corner's step values, taken message by message in batches, give the metrics ``simulate``
computes from its whole trace at once: the batches' boundaries (the first of each kind cut
shorter) change nothing, stateful filters included; the trace kept is ``simulate``'s columns."""

import numpy as np
import pytest

from suspension_regen.config import resolve
from suspension_regen.graph.step_values import PENDING_STEPS, StepValues
from suspension_regen.metrics import MetricsAccumulator
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.simulation import simulate

DURATION_S = 0.7
"""700 steps at 1 kHz: several batches of each kind, the last one partial."""


@pytest.fixture(scope="module")
def drive():
    config = resolve(None, ["road_profile.grade=C"], DURATION_S)
    return config, simulate(config).trace


def fed(config, trace, keep_trace):
    """The values each topic would carry, step by step, taken in topic order within a step."""
    values = StepValues(config, keep_trace)
    rate_hz, steps = config["sim.rate_hz"], len(trace["time_s"])
    masses = (config["quarter_car.body_mass_kg"], config["quarter_car.wheel_mass_kg"])
    distance = np.append(
        trace["distance_m"], trace["distance_m"][-1] + trace["speed_mps"][-1] / rate_hz
    )
    for step in range(steps):
        values.take(ifc.ROAD_PROFILE.name, step, (distance[step], trace["height_m"][step]))
        state = QuarterCarState(*(trace[name][step] for name in QuarterCarState._fields))
        joints = ifc.plant_joints(state, 0.0, *masses, trace["actuator_force_n"][step])
        values.take(ifc.PLANT_STATE.name, step, joints)
        values.take(ifc.FORCE_COMMAND.name, step, trace["commanded_force_n"][step])
        values.take(ifc.LINKAGE_FORCE.name, step, trace["linkage_force_n"][step])
        power = trace["bus_power_w"][step]
        values.take(
            ifc.ENERGY_POWER.name, step, ifc.EnergyPower(max(power, 0.0), max(-power, 0.0), power)
        )
        storage = ifc.StorageState(
            trace["bus_voltage_v"][step], trace["bus_current_a"][step], 0.0, 0.0, 0.5, 0, 0, 0.0
        )
        values.take(ifc.STORAGE_STATE.name, step, storage)
    values.take(ifc.ROAD_PROFILE.name, steps, (distance[steps], 0.0))
    return values


def test_the_batched_values_give_the_whole_traces_metrics(drive):
    config, trace = drive
    assert len(trace["time_s"]) > 2 * PENDING_STEPS
    whole = MetricsAccumulator(config)
    whole.add_trace(trace)
    expected = whole.metrics(None, None, None)
    got = fed(config, trace, keep_trace=False).metrics(None, None, None)
    assert got.keys() == expected.keys()
    for key, value in expected.items():
        if isinstance(value, float):
            assert got[key] == pytest.approx(value, rel=1e-12, abs=1e-15), key
        else:
            assert got[key] == value, key


def test_the_kept_trace_holds_simulates_columns(drive):
    config, trace = drive
    kept = fed(config, trace, keep_trace=True).trace()
    for name in (
        "distance_m",
        "height_m",
        "speed_mps",
        "body_accel_mps2",
        "linkage_force_n",
        "bus_power_w",
    ):
        assert np.allclose(kept[name], trace[name], rtol=1e-12, atol=1e-15), name
    assert np.array_equal(kept["actuator_force_n"], trace["linkage_force_n"])
