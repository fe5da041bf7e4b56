"""A vehicle's full-car node steps the whole-car plant as the offline runner does: step ``k``
waits for every corner's road at ``t_k`` and force over step ``k - 1``, then reports each corner's
state on the corner's own topic and the body's accelerations; its ledger is per corner. The
vehicle description the launcher writes reads back as the body and the corners' configs."""

import numpy as np
import pytest
from node_harness import Composed

from suspension_regen.blocks import end_stops, quarter_car_parameters, step_count
from suspension_regen.config import default_config_path
from suspension_regen.model.full_car import FullCar
from suspension_regen.model.kinds import CORNERS
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.full_car import (
    FullCarNode,
    corner_topic,
    read_vehicle_file,
    write_vehicle_file,
)
from suspension_regen.vehicle import load_vehicle

STATES = tuple(corner_topic(corner, ifc.PLANT_STATE) for corner in CORNERS)


def height(step, corner):
    return 0.01 * np.sin(0.2 * step + corner)


def force(step, corner):
    return 200.0 * np.cos(0.3 * step - corner)


@pytest.fixture
def vehicle_file(tmp_path):
    vehicle = load_vehicle(default_config_path("full_car.yaml"), [], 0.03)
    path = tmp_path / "vehicle.yaml"
    assert vehicle.body is not None
    write_vehicle_file(
        path, vehicle.body, {c: config.to_params_file() for c, config in vehicle.corners.items()}
    )
    return vehicle, path


def test_the_vehicle_description_reads_back_as_written(vehicle_file):
    vehicle, path = vehicle_file
    body, configs = read_vehicle_file(path)
    assert body == vehicle.body
    assert [config.values for config in configs] == [vehicle.corners[c].values for c in CORNERS]


def test_each_corners_state_is_the_whole_cars_under_the_last_steps_forces(vehicle_file):
    vehicle, path = vehicle_file
    config = vehicle.corners[CORNERS[0]]
    plant = Composed(FullCarNode, config, (*STATES, ifc.BODY_ACCEL), vehicle_file=str(path))
    try:
        steps = step_count(config)
        for step in range(steps + 1):
            if step > 0:
                for index, corner in enumerate(CORNERS[:3]):
                    plant.give(
                        corner_topic(corner, ifc.LINKAGE_FORCE), step - 1, force(step - 1, index)
                    )
            for index, corner in enumerate(CORNERS):
                plant.give(corner_topic(corner, ifc.ROAD_PROFILE), step, (0.0, height(step, index)))
            if step > 0:
                assert max(plant.heard[STATES[0].name]) == step - 1  # the fourth force is missing
                plant.give(
                    corner_topic(CORNERS[3], ifc.LINKAGE_FORCE), step - 1, force(step - 1, 3)
                )
            assert max(plant.heard[STATES[0].name]) == min(step, steps - 1)
        configs = [vehicle.corners[c] for c in CORNERS]
        heights = [np.array([height(step, i) for i in range(4)]) for step in range(steps + 1)]
        model = FullCar(
            vehicle.body,
            [quarter_car_parameters(c) for c in configs],
            [end_stops(c) for c in configs],
            1.0 / config["sim.rate_hz"],
            heights[0],
        )
        masses = [(c["quarter_car.body_mass_kg"], c["quarter_car.wheel_mass_kg"]) for c in configs]
        for step in range(steps):
            if step > 0:
                model.advance(
                    heights[step - 1],
                    heights[step],
                    np.array([force(step - 1, i) for i in range(4)]),
                )
            observed = model.observe(heights[step])
            for index, topic in enumerate(STATES):
                got = ifc.plant_state_of(plant.heard[topic.name][step], *masses[index])
                assert tuple(got) == pytest.approx(tuple(observed[index]), rel=1e-12, abs=1e-15)
            assert plant.heard[ifc.BODY_ACCEL.name][step] == pytest.approx(tuple(model.body_accel))
        ledger = plant.node.ledger_values()
        assert {key.split(".")[0] for key in ledger} == set(CORNERS)
    finally:
        plant.close()
