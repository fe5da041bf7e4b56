"""The hybrid question's reading of a study: which designs answer it, the fresh seeds' paired
comparison, and the wheel-hop mode a drive's damping gives, against drives whose damping is
known."""

import pytest

from suspension_regen.config import resolve
from suspension_regen.studies import hybrid
from suspension_regen.studies.hybrid import DAMPING_KEY
from suspension_regen.studies.optimize import parse_optimize_spec, run_optimize, starting_design


def scored(number, damping, inhibition, tire):
    return hybrid.Scored(number, {DAMPING_KEY: damping}, inhibition, tire, 1.0)


def test_the_designs_that_answer_yes_least_damped_first():
    designs = [
        scored(0, 900.0, 55.0, 0.95),
        scored(1, 300.0, 53.0, 0.99),
        scored(2, 100.0, 60.0, 1.20),  # loads the tyre more than the passive car
        scored(3, 50.0, 40.0, 0.90),  # short of the paper's inhibition
        scored(4, 600.0, 51.9, 1.00),  # both at the bar
    ]
    found = hybrid.qualifying(designs, paper_inhibition_pct=51.9)
    assert [design.number for design in found] == [1, 4, 0]
    assert hybrid.qualifying(designs, paper_inhibition_pct=70.0) == []


def test_better_on_every_seed_in_every_objective_or_not_at_all():
    reference = hybrid.Rescored((50.0, 40.0), (1.5, 1.6), (10.0, 5.0), (30.0, 20.0))
    better = hybrid.Rescored((51.0, 41.0), (1.4, 1.5), (11.0, 6.0), (31.0, 21.0))
    one_seed_worse = hybrid.Rescored((51.0, 39.0), (1.4, 1.5), (11.0, 6.0), (31.0, 21.0))
    assert hybrid.dominates_on_every_seed(better, reference)
    assert not hybrid.dominates_on_every_seed(one_seed_worse, reference)
    assert not hybrid.dominates_on_every_seed(reference, reference)


def test_a_passive_car_has_its_dampers_damping_and_mode():
    from suspension_regen.blocks import quarter_car_parameters
    from suspension_regen.model.theory import natural_modes

    config = resolve(None, ["active_controller.mode=passive"], 2.0)
    hop = hybrid.wheel_hop(config)
    assert hop.equivalent_damping_n_s_per_m == config["quarter_car.damping_n_s_per_m"]
    _, mode = natural_modes(quarter_car_parameters(config))
    assert hop.damping_ratio == mode.damping_ratio


def pure_damper(law_damping_n_s_per_m, parallel_n_s_per_m):
    """An active law that is a pure relative-velocity damper (no skyhook term), its force limit
    out of reach."""
    return resolve(
        None,
        [
            "active_controller.mode=active_skyhook",
            "active_controller.skyhook_damping_n_s_per_m=0.0",
            f"active_controller.passive_damping_n_s_per_m={law_damping_n_s_per_m}",
            "active_controller.force_limit_n=20000.0",
            f"{DAMPING_KEY}={parallel_n_s_per_m}",
        ],
        5.0,
    )


def test_a_linkage_made_to_damp_is_seen_as_that_damping():
    """A law the machine can follow is seen as its damping beside the parallel damping, give or
    take what the machine fails to track; a law it cannot follow (its current and voltage
    limits) damps less than it asks, but more than a lighter law."""
    parallel = 100.0
    light = hybrid.wheel_hop(pure_damper(200.0, parallel))
    assert light.equivalent_damping_n_s_per_m == pytest.approx(parallel + 200.0, rel=0.10)
    heavy = hybrid.wheel_hop(pure_damper(2000.0, parallel))
    assert light.equivalent_damping_n_s_per_m < heavy.equivalent_damping_n_s_per_m < 2100.0
    assert 0.0 < light.damping_ratio < heavy.damping_ratio < 1.0


def test_a_studys_trials_front_and_fresh_seeds(threaded_cluster, tmp_path):
    document = {
        "set": {"sim.duration_s": 0.5},
        "design": {DAMPING_KEY: [0.0, 2000.0]},
        "seeds": 1,
        "population": 2,
    }
    spec = parse_optimize_spec(document, "spec.yaml", tmp_path)
    front = run_optimize(spec, tmp_path / "out", 4, scheduler=threaded_cluster)
    study = hybrid.open_study(tmp_path / "out")
    assert len(study.trials) == 4
    feasible = hybrid.scored_trials(study)
    assert {design.number for design in hybrid.front_of(spec, study)} == {
        trial.number for trial in front
    }
    assert {trial.number for trial in front} <= {design.number for design in feasible}
    shipped = starting_design(spec)
    assert shipped == {DAMPING_KEY: 100.0}
    again = hybrid.rescore(spec, shipped, seeds=2)
    assert len(again.inhibition_pct) == 2 and again.inhibition_pct[0] != again.inhibition_pct[1]
    assert all(energy > 0.0 for energy in again.harvested_energy_j)
