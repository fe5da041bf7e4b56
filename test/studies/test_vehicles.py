"""Studies of a whole car: a spec's ``vehicle:``, its keys (every corner's, one corner's, the
vehicle's own), rows equal to a direct ``simulate --vehicle``, failed rows, resume after a kill."""

import pytest
import yaml
from study_runs import killed_and_resumed, rows_of

from suspension_regen.config import default_config_path
from suspension_regen.errors import ConfigError
from suspension_regen.metrics import flat_metrics
from suspension_regen.studies.spec import parse_spec
from suspension_regen.studies.sweep import run_sweep
from suspension_regen.studies.vehicles import VEHICLE_KEY
from suspension_regen.vehicle import load_vehicle, override_text, simulate_vehicle

SPEC = {
    "vehicle": "full_car.yaml",
    "set": {"sim.duration_s": 0.5, "road_profile.grade": "C"},
    "grid": {
        "front_left.linkage_generator.gear_ratio": [8.0, 12.0],
        "vehicle.body.pitch_inertia_kg_m2": [1800.0, 2400.0],
    },
    "zip": {"vehicle.wheelbase_m": [2.6, 2.8]},
    "seeds": 1,
}


def direct_metrics(task, tmp_path):
    """``simulate --vehicle`` of a task, as a user would run it: the task's vehicle written as a
    vehicle file (its corner config named by path), its every-corner keys as ``--set``."""
    carried = task.values[VEHICLE_KEY]
    section = {**carried["section"], "corner_config": carried["corner_source"]}
    path = tmp_path / f"{task.task_id}.yaml"
    path.write_text(yaml.safe_dump({"vehicle": section}))
    overrides = [override_text(key, value) for key, value in task.values["set"].items()]
    return flat_metrics(simulate_vehicle(load_vehicle(path, overrides)).metrics)


def test_a_vehicles_keys_reach_the_vehicle_its_corner_and_every_corner(tmp_path):
    spec = parse_spec(SPEC, "spec.yaml", tmp_path)
    tasks = spec.tasks()
    assert len(tasks) == 8
    task = tasks[-1]
    point = dict(task.point)
    vehicle = load_vehicle(default_config_path("full_car.yaml"), [])
    section = task.values[VEHICLE_KEY]["section"]
    assert section["wheelbase_m"] == point["vehicle.wheelbase_m"]
    assert section["body"]["pitch_inertia_kg_m2"] == point["vehicle.body.pitch_inertia_kg_m2"]
    gear = point["front_left.linkage_generator.gear_ratio"]
    assert section["corners"]["front_left"] == {"linkage_generator.gear_ratio": gear}
    assert task.values["set"]["road_profile.grade"] == "C"
    assert task.values["set"]["road_profile.seed"] == task.seed
    assert vehicle.wheelbase_m != section["wheelbase_m"]


def test_a_row_is_exactly_a_direct_simulate_of_its_vehicle(threaded_cluster, tmp_path):
    spec = parse_spec(SPEC, "spec.yaml", tmp_path)
    done, failed, _ = run_sweep(spec, tmp_path / "out", scheduler=threaded_cluster)
    assert (done, failed) == (8, 0)
    rows = {row["task"]: row for row in rows_of(tmp_path / "out" / "results.csv")}
    for task in (spec.tasks()[0], spec.tasks()[-1]):
        row = rows[task.task_id]
        direct = direct_metrics(task, tmp_path)
        for name in (
            "front_left.rms_dynamic_tire_load_n",
            "vehicle.harvested_energy_j",
            "vehicle.rms_weighted_seat_accel_mps2",
            "vehicle.rms_weighted_pitch_accel_radps2",
            "vehicle.rms_roll_accel_radps2",
        ):
            assert name in direct, name
        for name, value in direct.items():
            assert row[name] == ("" if value is None else str(value)), name
    first, last = (rows[task.task_id] for task in (spec.tasks()[0], spec.tasks()[-1]))
    assert first["front_left.harvested_energy_j"] != last["front_left.harvested_energy_j"]
    summary = rows_of(tmp_path / "out" / "summary.csv")
    assert len(summary) == 8


def test_a_value_the_vehicle_refuses_is_a_failed_row(threaded_cluster, tmp_path):
    spec = parse_spec(
        {
            "vehicle": "full_car.yaml",
            "set": {"sim.duration_s": 0.2},
            "grid": {"vehicle.body.cg_behind_front_axle_m": [1.26, 2.6]},
        },
        "spec.yaml",
        tmp_path,
    )
    done, failed, _ = run_sweep(spec, tmp_path / "out", scheduler=threaded_cluster)
    assert (done, failed) == (2, 1)
    (refused,) = [row for row in rows_of(tmp_path / "out" / "results.csv") if row["error"]]
    assert refused["vehicle.body.cg_behind_front_axle_m"] == "2.6"
    assert "cg_behind_front_axle_m" in refused["error"]
    assert refused["vehicle.harvested_energy_j"] == ""


@pytest.mark.parametrize(
    ("spec", "said"),
    [
        ({"vehicle": "full_car.yaml", "base": "default.yaml"}, "not both"),
        ({"vehicle": "no_such_car.yaml"}, "no vehicle file"),
        ({"vehicle": "full_car.yaml", "grid": {"middle.x": [1.0]}}, "CORNER.KEY"),
        (
            {"vehicle": "full_car.yaml", "grid": {"front_left.road_profile.speed_kmh": [40.0]}},
            "the road is the vehicle's",
        ),
        ({"vehicle": "vehicle.yaml", "grid": {"vehicle.body.mass_kg": [900.0]}}, "has no body"),
        ({"vehicle": "full_car.yaml", "grid": {"vehicle.body.mass": [900.0]}}, "body's keys"),
        ({"vehicle": "full_car.yaml", "grid": {"vehicle.wheelbase_m": [9.0]}}, "give a number"),
        (
            {"vehicle": "full_car.yaml", "grid": {"rear_left.linkage_generator.gear_ratio": [-1]}},
            "rear_left.linkage_generator.gear_ratio",
        ),
    ],
)
def test_a_bad_vehicle_spec_is_refused_in_one_line(spec, said, tmp_path):
    with pytest.raises(ConfigError) as refused:
        parse_spec(spec, "spec.yaml", tmp_path)
    assert said in str(refused.value)
    assert "\n" not in str(refused.value)


def test_a_vehicle_sweep_resumes_where_it_was_killed_and_runs_each_task_once(tmp_path):
    killed_and_resumed({**SPEC, "set": {"sim.duration_s": 4.0}}, tmp_path, 2, 8)


def test_a_front_design_of_a_vehicle_is_a_vehicle_file_whose_drive_gives_its_scores(
    threaded_cluster, tmp_path
):
    from suspension_regen.studies.optimize import parse_optimize_spec, run_optimize
    from suspension_regen.studies.spec import road_seeds

    spec = parse_optimize_spec(
        {
            "vehicle": "full_car.yaml",
            "set": {"sim.duration_s": 0.5, "active_controller.mode": "regen"},
            "design": {
                "linkage_generator.gear_ratio": [6.0, 14.0],
                "rear_left.quarter_car.parasitic_damping_n_s_per_m": [0.0, 800.0],
                "vehicle.body.roll_inertia_kg_m2": [400.0, 700.0],
            },
            "seeds": 1,
            "population": 2,
        },
        "spec.yaml",
        tmp_path,
    )
    front = run_optimize(spec, tmp_path / "out", 4, scheduler=threaded_cluster)
    assert front
    design = tmp_path / "out" / "designs" / "design_01.yaml"
    assert (tmp_path / "out" / "designs" / "design_01.corners.yaml").is_file()
    (seed,) = road_seeds(0, 1)
    seeded = [f"road_profile.seed={seed}"]
    vehicle = load_vehicle(design, seeded)
    params = front[0].params
    assert vehicle.body is not None
    assert vehicle.body.roll_inertia_kg_m2 == params["vehicle.body.roll_inertia_kg_m2"]
    damping = "quarter_car.parasitic_damping_n_s_per_m"
    assert vehicle.corners["rear_left"][damping] == params[f"rear_left.{damping}"]
    assert all(
        corner["linkage_generator.gear_ratio"] == params["linkage_generator.gear_ratio"]
        for corner in vehicle.corners.values()
    )
    drive = simulate_vehicle(vehicle).metrics
    passive = simulate_vehicle(load_vehicle(design, [*seeded, "active_controller.mode=passive"]))
    seat = "vehicle.rms_seat_accel_mps2"
    inhibition = 100.0 * (1.0 - drive[seat] / passive.metrics[seat])
    tire = max(
        drive[f"{corner}.rms_dynamic_tire_load_n"]
        / passive.metrics[f"{corner}.rms_dynamic_tire_load_n"]
        for corner in vehicle.corners
    )
    assert front[0].values == pytest.approx([inhibition, tire], rel=1e-12)
