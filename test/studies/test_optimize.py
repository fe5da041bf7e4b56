"""The design search: specs, and NSGA-II on a toy problem whose Pareto front is known."""

import csv

import pytest
import yaml

from suspension_regen.errors import ConfigError
from suspension_regen.studies.optimize import (
    Dimension,
    Problem,
    parse_optimize_spec,
    run_optimize,
    starting_design,
    suspension_problem,
)


def toy_drive(x):
    """f1 = x^2 and f2 = (x - 2)^2: the unconstrained front is 0 <= x <= 2."""
    return {"status": "ok", "f1": x * x, "f2": (x - 2.0) ** 2}


def toy_score(design, tasks, outcomes):
    (outcome,) = outcomes
    return [outcome["f1"], outcome["f2"]], design["x"] - 1.5  # feasible: x <= 1.5


TOY = Problem(
    names=("f1", "f2"),
    directions=("minimize", "minimize"),
    space=(Dimension("x", -1.0, 3.0),),
    tasks=lambda design: [design["x"]],
    run=toy_drive,
    score=toy_score,
    describe=lambda design, name: {f"{name}.yaml": {"x": design["x"]}},
)


def spec_for(tmp_path, **fields):
    document = {"design": {"active_controller.skyhook_damping_n_s_per_m": [500.0, 5000.0]}}
    return parse_optimize_spec({**document, **fields}, "spec.yaml", tmp_path)


def test_nsga2_finds_the_constrained_front_of_a_toy_problem(threaded_cluster, tmp_path):
    spec = spec_for(tmp_path, population=10)
    front = run_optimize(spec, tmp_path / "out", 30, scheduler=threaded_cluster, problem=TOY)
    front = run_optimize(
        spec, tmp_path / "out", 80, scheduler=threaded_cluster, resume=True, problem=TOY
    )
    xs = [trial.params["x"] for trial in front]
    assert len(front) >= 8
    assert all(-0.05 <= x <= 1.5 for x in xs)
    assert max(xs) - min(xs) >= 1.2
    with open(tmp_path / "out" / "pareto.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert [float(row["x"]) for row in rows] == xs
    assert all(float(row["constraint"]) <= 0.0 for row in rows)
    designs = sorted((tmp_path / "out" / "designs").glob("*.yaml"))
    assert len(designs) == len(front)
    assert yaml.safe_load(designs[0].read_text()) == {"x": xs[0]}
    assert (tmp_path / "out" / "pareto.png").stat().st_size > 1000
    import optuna

    stored = optuna.load_study(
        study_name="optimize",
        storage=optuna.storages.JournalStorage(
            optuna.storages.journal.JournalFileBackend(str(tmp_path / "out" / "study.log"))
        ),
    )
    assert len(stored.trials) == 80


def test_a_front_design_is_a_params_file_simulate_accepts(threaded_cluster, tmp_path):
    spec = spec_for(tmp_path, set={"sim.duration_s": 0.5}, seeds=1, population=2)
    front = run_optimize(spec, tmp_path / "out", 4, scheduler=threaded_cluster)
    assert front
    from suspension_regen.config import resolve

    config = resolve(tmp_path / "out" / "designs" / "design_01.yaml")
    designed = front[0].params["active_controller.skyhook_damping_n_s_per_m"]
    assert config["active_controller.skyhook_damping_n_s_per_m"] == designed
    assert suspension_problem(spec).names == ("inhibition_pct", "tire_load_ratio")


@pytest.mark.parametrize(
    ("document", "names"),
    [
        ({"design": {}}, "at least one design key"),
        (
            {"design": {"active_controller.skyhook_damping_n_s_per_m": [5000.0, 500.0]}},
            "increasing",
        ),
        ({"design": {"active_controller.skyhook_damping_n_s_per_m": [-5.0, 500.0]}}, "[0]"),
        ({"design": {"linkage_generator.clutch": ["one_way", "magic"]}}, "one of"),
        ({"design": {"no.such_key": [1.0, 2.0]}}, "unknown key"),
        ({"design": {"road_profile.speed_kmh": [20.0, 80.0]}, "trials": 0}, "trials"),
        ({"design": {"road_profile.speed_kmh": [20.0, 80.0]}, "generations": 3}, "unknown field"),
        (
            {"design": {"active_controller.lqr_tire_weight_per_s4": [0.0, 1.0e5, "log"]}},
            "above zero",
        ),
        (
            {"design": {"active_controller.lqr_tire_weight_per_s4": [10.0, 1.0e5, "ln"]}},
            "[low, high, log]",
        ),
    ],
)
def test_bad_optimize_specs_are_refused_in_one_line(document, names, tmp_path):
    with pytest.raises(ConfigError) as refused:
        parse_optimize_spec(document, "spec.yaml", tmp_path)
    assert names in str(refused.value) and "\n" not in str(refused.value)


def test_a_log_scaled_key_is_searched_over_its_orders_of_magnitude(tmp_path):
    import optuna

    key = "active_controller.lqr_tire_weight_per_s4"
    spec = parse_optimize_spec({"design": {key: [10.0, 1.0e5, "log"]}}, "spec.yaml", tmp_path)
    (dimension,) = spec.space
    assert (dimension.low, dimension.high, dimension.log) == (10.0, 1.0e5, True)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    values = [dimension.suggest(study.ask()) for _ in range(400)]
    assert all(isinstance(value, float) for value in values)
    assert all(10.0 <= float(value) <= 1.0e5 for value in values)  # type: ignore[arg-type]
    below_1000 = sum(float(value) < 1000.0 for value in values) / len(values)  # type: ignore[arg-type]
    assert below_1000 == pytest.approx(0.5, abs=0.08)  # half the decades; linear: 1 %


def test_a_new_study_tries_the_car_it_starts_from_first(threaded_cluster, tmp_path):
    from dataclasses import replace

    from suspension_regen.studies.hybrid import open_study

    key = "active_controller.skyhook_damping_n_s_per_m"
    assert starting_design(spec_for(tmp_path)) == {key: 3000.0}  # the default, inside the bounds
    outside = parse_optimize_spec({"design": {key: [4000.0, 5000.0]}}, "spec.yaml", tmp_path)
    assert starting_design(outside) == {}  # a value the space does not hold is not forced on it
    started = replace(TOY, start={"x": 2.5})
    run_optimize(
        spec_for(tmp_path, population=4),
        tmp_path / "out",
        6,
        scheduler=threaded_cluster,
        problem=started,
    )
    run_optimize(
        spec_for(tmp_path, population=4),
        tmp_path / "out",
        9,
        scheduler=threaded_cluster,
        resume=True,
        problem=started,
    )
    trials = sorted(open_study(tmp_path / "out").trials, key=lambda trial: trial.number)
    assert trials[0].params == {"x": 2.5}
    assert [trial.params["x"] for trial in trials[1:]].count(2.5) == 0  # once, not on resume
