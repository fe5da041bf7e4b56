"""Sweep specs: parsing, expansion into tasks, seeding, and refusal of bad specs."""

import pytest
import yaml

from suspension_regen.errors import ConfigError
from suspension_regen.studies.spec import SEED_KEY, load_spec, parse_spec, task_hash


def spec_of(document, tmp_path):
    return parse_spec(document, "spec.yaml", tmp_path)


def test_a_grid_times_zipped_rows_times_seeds_gives_every_task(tmp_path):
    spec = spec_of(
        {
            "set": {"sim.duration_s": 2.0},
            "grid": {
                "road_profile.speed_kmh": [40, 60.0],
                "linkage_generator.gear_ratio": {"from": 5.0, "to": 15.0, "count": 3},
            },
            "zip": {"road_profile.grade": ["B", "C"], "quarter_car.body_mass_kg": [300.0, 350.0]},
            "seeds": 3,
        },
        tmp_path,
    )
    tasks = spec.tasks()
    assert len(tasks) == 2 * 3 * 2 * 3
    assert len({task.task_id for task in tasks}) == len(tasks)
    assert {task.values["linkage_generator.gear_ratio"] for task in tasks} == {5.0, 10.0, 15.0}
    assert {task.values["road_profile.speed_kmh"] for task in tasks} == {40.0, 60.0}
    pairs = {(t.values["road_profile.grade"], t.values["quarter_car.body_mass_kg"]) for t in tasks}
    assert pairs == {("B", 300.0), ("C", 350.0)}
    assert all(task.values["sim.duration_s"] == 2.0 for task in tasks)
    assert spec.swept_keys[:2] == ("road_profile.speed_kmh", "linkage_generator.gear_ratio")


def test_every_point_runs_the_same_reproducible_seeds_from_the_root_seed(tmp_path):
    document = {"grid": {"road_profile.speed_kmh": [40.0, 60.0]}, "seeds": 4, "root_seed": 7}
    tasks = spec_of(document, tmp_path).tasks()
    by_point: dict[float, list[int]] = {}
    for task in tasks:
        by_point.setdefault(task.values["road_profile.speed_kmh"], []).append(task.seed)
    assert by_point[40.0] == by_point[60.0] and len(set(by_point[40.0])) == 4
    assert [t.seed for t in spec_of(document, tmp_path).tasks()] == [t.seed for t in tasks]
    other = spec_of({**document, "root_seed": 8}, tmp_path).tasks()
    assert {t.seed for t in other}.isdisjoint(by_point[40.0])
    assert all(
        0 <= seed < 2**63 and task.values[SEED_KEY] == seed
        for task in tasks
        for seed in [task.seed]
    )


def test_a_range_by_step_and_a_swept_seed(tmp_path):
    spec = spec_of(
        {"grid": {"road_profile.speed_kmh": {"from": 20, "to": 80, "step": 20}, SEED_KEY: [1, 2]}},
        tmp_path,
    )
    assert [t.values["road_profile.speed_kmh"] for t in spec.tasks()][::2] == [
        20.0,
        40.0,
        60.0,
        80.0,
    ]
    assert [t.seed for t in spec.tasks()][:2] == [1, 2]


def test_the_hash_names_the_whole_config(tmp_path):
    spec = spec_of({"grid": {"road_profile.speed_kmh": [40.0]}}, tmp_path)
    (task,) = spec.tasks()
    assert task.task_id == task_hash(task.values)
    assert task_hash({**task.values, "road_profile.speed_kmh": 41.0}) != task.task_id


def test_a_base_file_relative_to_the_spec(tmp_path):
    (tmp_path / "car.yaml").write_text(
        yaml.safe_dump({"/**/quarter_car": {"ros__parameters": {"body_mass_kg": 400.0}}})
    )
    spec = spec_of({"base": "car.yaml", "grid": {"road_profile.speed_kmh": [40.0]}}, tmp_path)
    assert spec.tasks()[0].values["quarter_car.body_mass_kg"] == 400.0


@pytest.mark.parametrize(
    ("document", "names"),
    [
        ({"grid": {"road_profile.speeed_kmh": [40.0]}}, "road_profile.speeed_kmh"),
        ({"grid": {"road_profile.speed_kmh": [40.0, 900.0]}}, "road_profile.speed_kmh[1]"),
        ({"grid": {"road_profile.speed_kmh": []}}, "axis is empty"),
        ({"grid": {"road_profile.grade": ["Z"]}}, "one of A, B"),
        ({"zip": {"road_profile.grade": ["B"], "road_profile.speed_kmh": [40.0, 60.0]}}, "zip"),
        ({"grid": {"road_profile.speed_kmh": {"from": 40, "to": 60}}}, "range"),
        ({"sweeps": {}}, "unknown field 'sweeps'"),
        ({"seeds": 0}, "seeds"),
        (
            {"set": {"road_profile.speed_kmh": 40.0}, "grid": {"road_profile.speed_kmh": [50.0]}},
            "twice",
        ),
        ({"base": "missing.yaml"}, "missing.yaml"),
        ([1, 2], "mapping"),
    ],
)
def test_bad_specs_are_refused_in_one_line_naming_what(document, names, tmp_path):
    with pytest.raises(ConfigError) as refused:
        spec_of(document, tmp_path)
    assert names in str(refused.value) and "\n" not in str(refused.value)


def test_a_file_that_is_not_yaml_is_refused(tmp_path):
    path = tmp_path / "spec.yaml"
    path.write_text("grid: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML at line"):
        load_spec(path)
    with pytest.raises(ConfigError, match="cannot read"):
        load_spec(tmp_path / "absent.yaml")


def test_the_shipped_study_specs_are_valid():
    from pathlib import Path

    from suspension_regen.studies.optimize import load_optimize_spec

    folder = Path(__file__).resolve().parents[2] / "config" / "studies"
    specs = sorted(folder.glob("*.yaml"))
    assert specs
    for path in specs:
        spec = load_optimize_spec(path) if path.name.startswith("optimize") else load_spec(path)
        assert spec.seeds >= 1
