"""The run-info record a bag carries re-creates the run: its config resolves to the same values,
and a vehicle's record holds every corner's, as YAML rcl can read (no aliases)."""

import yaml

from suspension_regen.config import parse_params_document, resolve
from suspension_regen.graph.processes import Corner
from suspension_regen.graph.run_info import run_info, vehicle_run_info


def test_one_corners_record_resolves_to_the_run_it_records():
    config = resolve(None, ["road_profile.seed=7", "sim.rate_hz=500.0"], 2.0)
    info = run_info(config, "/car")
    assert info["namespace"] == "/car" and info["seed"] == "7"
    assert info["rate_hz"] == "500.0" and info["steps"] == "1000"
    values = parse_params_document(yaml.safe_load(info["config"]), "run info")
    assert {key: config[key] for key in values} == values


def test_a_vehicles_record_holds_every_corner_without_yaml_aliases():
    shared = resolve(None, [], 1.0)
    corners = [Corner("/front_left", shared), Corner("/front_right", shared, clock=False)]
    info = vehicle_run_info(corners, shared_bus=True)
    assert info["storage_bus"] == "shared" and "&" not in info["vehicle"]
    vehicle = yaml.safe_load(info["vehicle"])
    assert list(vehicle) == ["front_left", "front_right"]
    assert vehicle["front_right"]["namespace"] == "/front_right"
    assert info["namespace"] == "/front_left"
