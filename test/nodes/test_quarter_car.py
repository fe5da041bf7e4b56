"""The plant's node steps its block as the offline runner does: step ``k`` takes the road at
``t_k`` and the linkage's force over step ``k - 1`` and reports the state at ``t_k``; the last
step (``t_N``) only closes the run, and its ledger holds the work the force did."""

import math

import pytest
from node_harness import Composed

from suspension_regen.blocks import build_quarter_car, build_road, step_count
from suspension_regen.config import resolve
from suspension_regen.model.quarter_car import GRAVITY_MPS2
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.quarter_car import QuarterCarNode

DURATION_S = 0.05


@pytest.fixture
def composed():
    config = resolve(None, ["road_profile.profile=bump", "road_profile.speed_kmh=60.0"], DURATION_S)
    plant = Composed(QuarterCarNode, config, (ifc.PLANT_STATE, ifc.BODY_IMU))
    yield config, plant
    plant.close()


def force_at(step):
    """A force of the linkage's over step ``step``: enough to move the plant."""
    return 300.0 * math.sin(0.3 * step)


def test_each_step_reports_the_blocks_state_under_the_last_steps_force(composed):
    config, plant = composed
    steps = step_count(config)
    road = build_road(config)
    samples = [road.step() for _ in range(steps + 1)]
    for step, sample in enumerate(samples):
        plant.give(ifc.ROAD_PROFILE, step, (sample.distance_m, sample.height_m))
        if step < steps:
            plant.give(ifc.LINKAGE_FORCE, step, force_at(step))
    block = build_quarter_car(config, samples[0].height_m)
    states = plant.heard[ifc.PLANT_STATE.name]
    assert sorted(states) == list(range(steps))  # none for t_N
    work_j = 0.0
    for step in range(steps):
        if step > 0:
            work_j -= block.advance(
                samples[step - 1].height_m, samples[step].height_m, force_at(step - 1)
            )
        expected = block.observe(samples[step].height_m)
        got = ifc.plant_state_of(
            states[step], config["quarter_car.body_mass_kg"], config["quarter_car.wheel_mass_kg"]
        )
        assert got == pytest.approx(tuple(expected), rel=1e-12, abs=1e-15), step
        imu = plant.heard[ifc.BODY_IMU.name][step]
        assert imu == pytest.approx(expected.body_accel_mps2 + GRAVITY_MPS2, rel=1e-12)
    work_j -= block.advance(
        samples[steps - 1].height_m, samples[steps].height_m, force_at(steps - 1)
    )
    assert plant.node.ledger_values()["mechanical_input_j"] == pytest.approx(work_j, rel=1e-12)
