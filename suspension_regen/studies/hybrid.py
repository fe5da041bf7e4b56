"""The hybrid question (issue 28), answered from optimize studies whose design space holds the
parallel passive damping beside the harvester: is there a self-powered design that beats the
paper's inhibition with a dynamic tyre load no worse than the passive car's, and if so, how
little parallel damping allows it and what it costs in harvest?

A study's trials are read back from its journal (:func:`scored_trials`). A design that answers
yes in the study (:func:`qualifying`) is driven again on fresh road seeds before it counts
(:func:`rescore`), so that the search's luck with its own seeds is not taken for physics.
Where the answer is no, :func:`wheel_hop` says what stands in the way: the damping ratio of
the wheel-hop mode the design's power-equivalent viscous damping gives, beside the passive
car's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from suspension_regen.config import Config, Value
from suspension_regen.studies.optimize import (
    STUDY,
    STUDY_NAME,
    OptimizeSpec,
    constraint_of,
    pareto_front,
    suspension_problem,
)
from suspension_regen.studies.sweep import run_task

DAMPING_KEY = "quarter_car.parasitic_damping_n_s_per_m"
"""The parallel passive damping beside the harvester (the strut's viscous damping in every mode
but ``passive``)."""
FRESH_ROOT_SEED = 1000
"""The root of the road seeds a design is driven on again, apart from every study's."""


@dataclass(frozen=True)
class Scored:
    """A feasible finished design of a study: its values and its scores over the study's seeds."""

    number: int
    design: Mapping[str, Value]
    inhibition_pct: float
    tire_load_ratio: float
    net_energy_j: float

    @property
    def parallel_damping_n_s_per_m(self) -> float:
        """The design's parallel passive damping."""
        value = self.design[DAMPING_KEY]
        assert isinstance(value, float)
        return value


def open_study(out: Path) -> Any:
    """The Optuna study ``optimize --out OUT`` stored."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = JournalStorage(JournalFileBackend(str(out / STUDY)))
    return optuna.load_study(study_name=STUDY_NAME, storage=storage)


def _scored(trial: Any) -> Scored:
    inhibition, tire = trial.values
    return Scored(trial.number, dict(trial.params), inhibition, tire, -constraint_of(trial))


def scored_trials(study: Any) -> list[Scored]:
    """Every feasible finished design of ``study`` (net energy at least zero)."""
    from optuna.trial import TrialState

    return [
        _scored(trial)
        for trial in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
        if constraint_of(trial) <= 0.0
    ]


def front_of(spec: OptimizeSpec, study: Any) -> list[Scored]:
    """The study's Pareto front, best inhibition first."""
    return [_scored(trial) for trial in pareto_front(suspension_problem(spec), study)]


def qualifying(
    designs: Sequence[Scored], paper_inhibition_pct: float, tire_load_ratio: float = 1.0
) -> list[Scored]:
    """The designs that beat the paper's inhibition with a tyre load no worse than the passive
    car's, least parallel damping first."""
    return sorted(
        (
            design
            for design in designs
            if design.inhibition_pct >= paper_inhibition_pct
            and design.tire_load_ratio <= tire_load_ratio
        ),
        key=lambda design: design.parallel_damping_n_s_per_m,
    )


@dataclass(frozen=True)
class Rescored:
    """A design driven again on fresh road seeds, each seed's scores apart (the passive car on
    the same seed the reference): inhibition (%), tyre load ratio, net and harvested energy (J)."""

    inhibition_pct: tuple[float, ...]
    tire_load_ratio: tuple[float, ...]
    net_energy_j: tuple[float, ...]
    harvested_energy_j: tuple[float, ...]


def rescore(spec: OptimizeSpec, design: Mapping[str, Value], seeds: int) -> Rescored:
    """``design`` on ``seeds`` fresh road seeds (from :data:`FRESH_ROOT_SEED`), scored as the
    study scores it, seed by seed; raises ``RuntimeError`` if a drive fails."""
    harvested_key = "harvested_energy_j" if spec.vehicle is None else "vehicle.harvested_energy_j"
    scores: list[tuple[float, float, float, float]] = []
    for seed in range(seeds):
        one = replace(spec, seeds=1, root_seed=FRESH_ROOT_SEED + seed)
        problem = suspension_problem(one)
        tasks = problem.tasks(dict(design))
        outcomes = [run_task(task) for task in tasks]
        scored = problem.score(dict(design), tasks, outcomes)
        if scored is None:
            errors = "; ".join(str(outcome["error"]) for outcome in outcomes if outcome["error"])
            raise RuntimeError(f"a drive of the design failed: {errors}")
        (inhibition, tire), minus_net = scored
        scores.append((inhibition, tire, -minus_net, float(outcomes[0][harvested_key])))
    columns = [tuple(score[column] for score in scores) for column in range(4)]
    return Rescored(*columns)


def dominates_on_every_seed(candidate: Rescored, reference: Rescored) -> bool:
    """Whether ``candidate`` is better than ``reference`` in every objective (more inhibition,
    less tyre load, more net energy) on every seed: better beyond the seeds' spread, as the
    paired comparison on the same roads sees it."""
    pairs = zip(
        candidate.inhibition_pct,
        reference.inhibition_pct,
        candidate.tire_load_ratio,
        reference.tire_load_ratio,
        candidate.net_energy_j,
        reference.net_energy_j,
        strict=True,
    )
    return all(i > i0 and t < t0 and n > n0 for i, i0, t, t0, n, n0 in pairs)


@dataclass(frozen=True)
class WheelHop:
    """The wheel-hop mode a drive's damping gives its corner: the power-equivalent viscous
    damping of the strut (the parallel damping and the linkage's ``-<F v> / <v^2>`` over the
    relative velocity ``v``), and the mode's natural frequency and damping ratio with it."""

    equivalent_damping_n_s_per_m: float
    natural_frequency_hz: float
    damping_ratio: float


def wheel_hop(config: Config) -> WheelHop:
    """:class:`WheelHop` of one corner's drive (``simulate`` of ``config``, its trace kept)."""
    from suspension_regen.blocks import quarter_car_parameters
    from suspension_regen.model.theory import natural_modes
    from suspension_regen.simulation import simulate

    trace = simulate(config, keep_trace=True).trace
    relative = trace["body_velocity_mps"] - trace["wheel_velocity_mps"]
    params = quarter_car_parameters(config)
    linkage = 0.0
    if config.has_energy_chain:
        square = float(np.mean(relative * relative))
        force = trace["actuator_force_n"]
        linkage = -float(np.mean(force * relative)) / square if square > 0.0 else math.nan
    damping = params.damping_n_s_per_m + linkage
    _, mode = natural_modes(replace(params, damping_n_s_per_m=damping))
    return WheelHop(damping, mode.natural_frequency_hz, mode.damping_ratio)


__all__ = [
    "DAMPING_KEY",
    "FRESH_ROOT_SEED",
    "Rescored",
    "Scored",
    "WheelHop",
    "dominates_on_every_seed",
    "front_of",
    "open_study",
    "qualifying",
    "rescore",
    "scored_trials",
    "wheel_hop",
]
