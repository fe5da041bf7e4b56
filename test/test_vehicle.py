"""A whole car offline (``simulate --vehicle``): the corners' roads, the totals, bad vehicle
files."""

import dataclasses
import json
import re

import numpy as np
import pytest
from conftest import cli

from suspension_regen.blocks import build_road
from suspension_regen.cli import main
from suspension_regen.config import default_config_path, with_values
from suspension_regen.errors import ConfigError
from suspension_regen.metrics import BODY_METRICS, flat_metrics
from suspension_regen.model.kinds import CORNERS
from suspension_regen.simulation import simulate
from suspension_regen.vehicle import CORNER_METRICS, load_vehicle, simulate_vehicle

ROAD = ["road_profile.speed_kmh=36.0", "road_profile.grade=C"]
"""10 m/s at 1 kHz: a centimetre a step, so the wheelbase is a whole number of steps."""


def assert_refused(capsys, says, *arguments):
    """The command, in this process (as ``test_cli``'s subprocess check of the same path shows,
    the exit status is the process's), refuses with exit 2 and one line that says ``says``."""
    assert main(list(arguments)) == 2
    stderr = capsys.readouterr().err
    assert stderr.count("\n") == 1 and says in stderr, stderr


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
def test_a_bad_vehicle_file_is_one_line_and_exit_2(tmp_path, capsys, corners, geometry, says):
    path = vehicle_file(tmp_path, corners, **geometry)
    with pytest.raises(ConfigError, match=None) as raised:
        load_vehicle(path, [], 1.0)
    assert says in str(raised.value)
    assert_refused(capsys, says, "simulate", "--vehicle", str(path), "--duration", "1")


BODY = (
    "  body:\n    mass_kg: 1200.0\n    pitch_inertia_kg_m2: 2100.0\n    roll_inertia_kg_m2: 500.0\n"
    "    cg_behind_front_axle_m: 1.26\n"
)


def full_car_file(tmp_path, body=BODY, corners=None):
    path = vehicle_file(tmp_path, corners)
    text = path.read_text().replace("  corners:\n", body + "  corners:\n")
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("body", "corners", "says"),
    [
        (BODY + "    wings: 2\n", None, "vehicle.body.wings: unknown key; allowed: mass_kg"),
        (
            BODY.replace("1200.0", "90000.0"),
            None,
            "vehicle.body.mass_kg: 90000.0; give a number from 200 to 5000 kg",
        ),
        (
            BODY.replace("1.26", "2.6"),
            None,
            "vehicle.body.cg_behind_front_axle_m: 2.6; give a number from 0.27 to 2.43 m",
        ),
        (
            BODY,
            "\n".join(
                f"    {c}: {{quarter_car.body_mass_kg: 300}}"
                if c == "rear_left"
                else f"    {c}: {{}}"
                for c in CORNERS
            ),
            "carries its share of vehicle.body.mass_kg",
        ),
    ],
    ids=["unknown body key", "mass", "centre of mass", "corner body mass"],
)
def test_a_bad_body_is_one_line_and_exit_2(tmp_path, capsys, body, corners, says):
    path = full_car_file(tmp_path, body, corners)
    assert_refused(capsys, says, "simulate", "--vehicle", str(path), "--duration", "1")


def test_the_full_car_in_the_decoupled_limit_rides_and_harvests_as_four_quarter_cars(tmp_path):
    """Centre of mass midway, ``I_theta = M a b``, ``I_phi = M t^2 / 4`` and the same road under
    the left and right wheels: every corner, its energy chain included, equals ``simulate`` of
    the quarter car with a quarter of the body on that road (metrics and audit). The plants agree
    to 1e-9 a step (``test_full_car``); the chains' own decisions (the clutch, the controller's
    switching), taken on states that differ by rounding, leave a few parts in a million here."""
    mass = 4 * 320.0
    body = (
        f"  body:\n    mass_kg: {mass}\n    pitch_inertia_kg_m2: {mass * 1.35 * 1.35}\n"
        f"    roll_inertia_kg_m2: {mass * 1.5**2 / 4}\n    cg_behind_front_axle_m: 1.35\n"
    )
    vehicle = load_vehicle(full_car_file(tmp_path, body), ROAD, 3.0)
    same_track = {"front_right": "front_left", "rear_right": "rear_left"}
    corners = {
        name: with_values(config, {"road_profile.wheel": same_track.get(name, name)})
        for name, config in vehicle.corners.items()
    }
    metrics = simulate_vehicle(dataclasses.replace(vehicle, corners=corners)).metrics
    for name in CORNERS:
        quarter = flat_metrics(simulate(corners[name], keep_trace=False).metrics)
        for key in CORNER_METRICS:
            # the audit's residual is a small difference of large terms: its share of the input
            # agrees to a few parts in a million of the input, not of itself
            expected = (
                pytest.approx(quarter[key], abs=1e-5)
                if key == "energy_balance_error"
                else pytest.approx(quarter[key], rel=1e-4)
            )
            assert metrics[f"{name}.{key}"] == expected, (name, key)
    pitch = metrics["vehicle.rms_pitch_accel_radps2"]
    assert pitch > 0.01
    assert metrics["vehicle.rms_roll_accel_radps2"] < 1e-3 * pitch


def test_the_shipped_full_car_rides_in_heave_pitch_and_roll_and_its_audit_closes():
    """Grade C at 60 km/h, end stops included: the whole vehicle's audit within 1 %, each
    corner's too; the body's comfort metrics from its own accelerations."""
    vehicle = load_vehicle(
        default_config_path("full_car.yaml"),
        ["road_profile.grade=C", "road_profile.speed_kmh=60"],
        3.0,
    )
    metrics = simulate_vehicle(vehicle).metrics
    assert metrics["vehicle.energy_balance_error"] < 0.01
    assert all(metrics[f"{name}.energy_balance_error"] < 0.01 for name in CORNERS)
    for key in BODY_METRICS:
        assert 0.0 < metrics[f"vehicle.{key}"] < 10.0, key
    assert metrics["vehicle.rms_weighted_seat_accel_mps2"] < metrics["vehicle.rms_seat_accel_mps2"]


def shared_bus_file(tmp_path):
    """The shipped full car on one shared bus."""
    text = default_config_path("full_car.yaml").read_text()
    text = text.replace("  corners:\n", "  storage_bus: shared\n  corners:\n")
    text = text.replace("corner_config: default.yaml", f"corner_config: {default_config_path()}")
    path = tmp_path / "shared.yaml"
    path.write_text(text)
    return path


def test_one_shared_bus_takes_every_corners_charge_and_the_vehicles_audit_closes(tmp_path):
    """One supercapacitor for the car: the whole vehicle's audit (every corner's linkage and the
    bus once) within 1 % on a rough road; no corner has an audit of its own; the bus charges from
    four corners, so it ends higher than a corner's own bus."""
    road = ["road_profile.grade=C", "road_profile.speed_kmh=60"]
    shared = simulate_vehicle(load_vehicle(shared_bus_file(tmp_path), road, 3.0)).metrics
    separate = simulate_vehicle(
        load_vehicle(default_config_path("full_car.yaml"), road, 3.0)
    ).metrics
    assert shared["vehicle.energy_balance_error"] < 0.01
    assert not any(f"{name}.energy_balance_error" in shared for name in CORNERS)
    assert shared["vehicle.harvested_energy_j"] > 0.0
    assert shared["vehicle.harvested_energy_j"] != pytest.approx(
        separate["vehicle.harvested_energy_j"], rel=1e-6
    )


@pytest.mark.parametrize(
    ("edit", "says"),
    [
        (
            lambda text: re.sub(r"  body:\n(    .*\n)+", "  storage_bus: shared\n", text),
            "vehicle.storage_bus: 'shared' ties the corners together through the bus; give the"
            " vehicle a body",
        ),
        (
            lambda text: text.replace("  corners:\n", "  storage_bus: pooled\n  corners:\n"),
            "vehicle.storage_bus: 'pooled'; allowed: per_corner, shared",
        ),
        (
            lambda text: text.replace(
                "  corners:\n", "  storage_bus: shared\n  corners:\n"
            ).replace("rear_left: {}", "rear_left: {rectifier_supercap.capacitance_f: 5.0}"),
            "vehicle.corners.rear_left.rectifier_supercap.capacitance_f: the shared bus is the"
            " corner config's",
        ),
    ],
    ids=["shared without a body", "unknown bus", "a corner's own bus key"],
)
def test_a_bad_storage_bus_is_one_line_and_exit_2(tmp_path, capsys, edit, says):
    text = default_config_path("full_car.yaml").read_text()
    text = text.replace("corner_config: default.yaml", f"corner_config: {default_config_path()}")
    path = tmp_path / "bad.yaml"
    path.write_text(edit(text))
    assert_refused(capsys, says, "simulate", "--vehicle", str(path), "--duration", "1")
