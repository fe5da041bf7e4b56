"""A whole car offline (``simulate --vehicle``): the corners' roads, the totals, bad vehicle
files."""

import json

import numpy as np
import pytest
from test_cli import cli

from suspension_regen.errors import ConfigError
from suspension_regen.model.kinds import CORNERS
from suspension_regen.blocks import build_road
from suspension_regen.vehicle import load_vehicle, simulate_vehicle

ROAD = ["road_profile.speed_kmh=36.0", "road_profile.grade=C"]
"""10 m/s at 1 kHz: a centimetre a step, so the wheelbase is a whole number of steps."""


def vehicle_file(tmp_path, corners=None, **geometry):
    corners = corners if corners is not None else "\n".join(f"    {c}: {{}}" for c in CORNERS)
    text = (
        "vehicle:\n  corner_config: default.yaml\n"
        f"  wheelbase_m: {geometry.get('wheelbase_m', 2.7)}\n"
        f"  track_width_m: {geometry.get('track_width_m', 1.5)}\n"
        f"  corners:\n{corners}\n"
    )
    path = tmp_path / "car.yaml"
    path.write_text(text)
    return path


def test_the_rear_wheels_drive_the_front_wheels_road_a_wheelbase_later(tmp_path):
    vehicle = load_vehicle(vehicle_file(tmp_path), ROAD, 3.0)
    roads = {name: build_road(config) for name, config in vehicle.corners.items()}
    heights = {name: road.kernel_arrays[4][1] for name, road in roads.items()}
    behind = round(vehicle.wheelbase_m / 0.01)
    assert np.allclose(heights["rear_left"][behind:], heights["front_left"][:-behind], atol=1e-12)
    assert np.allclose(heights["rear_right"][behind:], heights["front_right"][:-behind], atol=1e-12)
    assert not np.allclose(heights["front_left"], heights["front_right"])
    distances = {name: road.kernel_arrays[4][0] for name, road in roads.items()}
    assert all(np.array_equal(distances[name], distances["front_left"]) for name in CORNERS)


def test_the_vehicle_adds_up_its_corners_and_keeps_each_corners_overrides(tmp_path):
    corners = "\n".join(
        f"    {c}: {{active_controller.mode: regen}}" if c.startswith("rear") else f"    {c}: {{}}"
        for c in CORNERS
    )
    vehicle = load_vehicle(vehicle_file(tmp_path, corners), ROAD, 4.0)
    assert vehicle.corners["rear_left"]["active_controller.mode"] == "regen"
    assert vehicle.corners["front_left"]["active_controller.mode"] == "energy_aware"
    metrics = simulate_vehicle(vehicle).metrics
    for key in ("harvested_energy_j", "net_energy_j", "mean_harvested_power_w"):
        total = sum(metrics[f"{name}.{key}"] for name in CORNERS)
        assert metrics[f"vehicle.{key}"] == pytest.approx(total, rel=1e-12)
    assert metrics["rear_left.actuation_energy_j"] == 0.0
    assert metrics["front_left.actuation_energy_j"] > 0.0
    assert all(metrics[f"{name}.energy_balance_error"] < 0.01 for name in CORNERS)


def test_simulate_vehicle_prints_the_shipped_cars_metrics():
    done = cli("simulate", "--vehicle", "--duration", "2", "--json")
    assert done.returncode == 0, done.stderr
    printed = json.loads(done.stdout)
    assert {f"{name}.harvested_energy_j" for name in CORNERS} <= set(printed)
    assert printed["vehicle.harvested_energy_j"] > 0.0


@pytest.mark.parametrize(
    ("corners", "geometry", "says"),
    [
        ("    front_left: {}\n    front_left: {}", {}, "'front_left' is given twice"),
        (
            "\n".join(f"    {c}: {{}}" for c in CORNERS) + "\n    middle: {}",
            {},
            "give each of front_left, front_right, rear_left, rear_right once",
        ),
        (
            "\n".join(f"    {c}: {{}}" for c in CORNERS[:3]),
            {},
            "give each of front_left",
        ),
        (None, {"wheelbase_m": 9.0}, "vehicle.wheelbase_m: 9.0; give a number from 1.5 to 5"),
        (None, {"track_width_m": 0.2}, "vehicle.track_width_m: 0.2; give a number from 1 to 2.5"),
        (
            "\n".join(
                f"    {c}: {{quarter_car.nonsense: 1}}" if c == "rear_left" else f"    {c}: {{}}"
                for c in CORNERS
            ),
            {},
            "vehicle.corners.rear_left:",
        ),
        (
            "\n".join(
                f"    {c}: {{road_profile.grade: D}}" if c == "rear_left" else f"    {c}: {{}}"
                for c in CORNERS
            ),
            {},
            "the road is the vehicle's",
        ),
    ],
    ids=[
        "corner twice",
        "unknown corner",
        "missing corner",
        "wheelbase",
        "track",
        "unknown key",
        "road key",
    ],
)
def test_a_bad_vehicle_file_is_one_line_and_exit_2(tmp_path, corners, geometry, says):
    path = vehicle_file(tmp_path, corners, **geometry)
    with pytest.raises(ConfigError, match=None) as raised:
        load_vehicle(path, [], 1.0)
    assert says in str(raised.value)
    done = cli("simulate", "--vehicle", str(path), "--duration", "1")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and says in done.stderr, done.stderr
