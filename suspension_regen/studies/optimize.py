"""``suspension-regen optimize``: multi-objective design search on the same Dask client as a
sweep.

Optuna's NSGA-II, ask and tell: each design it asks for becomes one task per road seed (each a
``simulate``), the designs in flight as many as the cluster has workers, and each design's
scores are told back as its drives finish. The suspension's problem (:func:`suspension_problem`)
maximises the body-acceleration inhibition against the passive car on the same roads and
minimises the RMS dynamic tyre load against the passive car's, both averaged over the seeds,
subject to a net energy of at least zero over the drive (a constraint: a design that spends
more than it harvests is infeasible, not penalised). The study is stored in ``DIR/study.log``
(Optuna's journal), so ``--resume`` continues it.

A spec is YAML::

    base: my_car.yaml                               # optional, as for a sweep
    set: {road_profile.speed_kmh: 40.0, sim.duration_s: 60.0}
    design:
      active_controller.skyhook_damping_n_s_per_m: [200.0, 6000.0]   # bounds
      linkage_generator.gear_ratio: [5.0, 20.0]
      linkage_generator.clutch: [one_way, locked]                     # choices
    seeds: 3
    trials: 200
    population: 20                                  # NSGA-II population (default 20)
    root_seed: 0
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from suspension_regen.config import SPECS, Config, Value
from suspension_regen.errors import ConfigError
from suspension_regen.model.kinds import CORNERS
from suspension_regen.studies.results import OK
from suspension_regen.studies.spec import (
    SEED_KEY,
    base_and_fixed,
    count_field,
    drive_values,
    read_document,
    refuse,
    road_seeds,
    section_of,
    study_key,
    study_value,
    study_vehicle,
)
from suspension_regen.studies.vehicles import (
    VEHICLE_KEY,
    config_key_of,
    is_vehicle_key,
    vehicle_task_values,
)
from suspension_regen.vehicle import VehicleFile

OPTIMIZE_FIELDS = (
    "base",
    "vehicle",
    "set",
    "design",
    "seeds",
    "trials",
    "population",
    "root_seed",
)
STUDY = "study.log"
STUDY_NAME = "optimize"


@dataclass(frozen=True)
class Dimension:
    """One design key: numeric bounds (``low``, ``high``) or a list of ``choices``."""

    key: str
    low: float | None = None
    high: float | None = None
    choices: tuple[Value, ...] = ()
    whole: bool = False
    """Whether the bounds are integers (an integer key)."""
    log: bool = False
    """Whether the key is searched on a log scale (``[low, high, log]``): weights and gains
    that matter by their order of magnitude."""

    def holds(self, value: Value) -> bool:
        """Whether ``value`` is one of this key's choices or inside its bounds."""
        if self.choices:
            return value in self.choices
        assert self.low is not None and self.high is not None
        return isinstance(value, (int, float)) and self.low <= value <= self.high

    def suggest(self, trial: Any) -> Value:
        """This key's value for an Optuna trial."""
        if self.choices:
            chosen: Value = trial.suggest_categorical(self.key, list(self.choices))
            return chosen
        assert self.low is not None and self.high is not None
        if self.whole:
            return int(trial.suggest_int(self.key, int(self.low), int(self.high), log=self.log))
        return float(trial.suggest_float(self.key, self.low, self.high, log=self.log))


@dataclass(frozen=True)
class Problem:
    """What is searched: objectives (names and directions, ``maximize`` or ``minimize``), the
    design space, the drives of a design (``tasks``, each run by ``run`` on a worker) and its
    scores from those tasks and their outcomes (``score``: objective values and a constraint
    that is at most zero when the design is feasible, or ``None`` if the design failed)."""

    names: tuple[str, ...]
    directions: tuple[str, ...]
    space: tuple[Dimension, ...]
    tasks: Callable[[dict[str, Value]], list[Any]]
    run: Callable[[Any], dict[str, Any]]
    score: Callable[
        [dict[str, Value], list[Any], list[dict[str, Any]]], tuple[list[float], float] | None
    ]
    constraint_name: str = "constraint"
    describe: Callable[[dict[str, Value], str], Mapping[str, Mapping[str, Any]]] = field(
        default=lambda design, name: {}
    )
    """A design's files, named from ``name`` (``design_01``): file name to YAML document."""
    start: Mapping[str, Value] = field(default_factory=dict)
    """The design a new study tries first (its keys inside the space; the others sampled)."""


@dataclass(frozen=True)
class OptimizeSpec:
    """A parsed, validated optimize spec."""

    base_values: Mapping[str, Value]
    fixed: Mapping[str, Value]
    space: tuple[Dimension, ...]
    seeds: int
    trials: int
    population: int
    root_seed: int
    vehicle: VehicleFile | None = None
    """The vehicle file of a study of a whole car (``base_values`` are then its corner
    config's)."""


def _dimension(key: str, raw: Any, where: str, vehicle: VehicleFile | None = None) -> Dimension:
    own = vehicle is not None and is_vehicle_key(key)
    spec = None if own else SPECS[config_key_of(key)]
    if not isinstance(raw, list) or not raw:
        raise refuse(where, "a design key takes [low, high] bounds or a list of choices")
    numeric = spec is None or (spec.kind in (int, float) and spec.choices is None)
    log = numeric and len(raw) == 3 and raw[2] == "log"
    bounds = raw[:2] if log else raw
    if (
        numeric
        and len(bounds) == 2
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in bounds)
    ):
        low, high = (
            study_value(key, value, f"{where}[{index}]", vehicle)
            for index, value in enumerate(bounds)
        )
        assert isinstance(low, (int, float)) and isinstance(high, (int, float))
        if not low < high:
            raise refuse(where, f"the bounds must be increasing, not [{low}, {high}]")
        if log and not low > 0:
            raise refuse(where, f"a log scale needs bounds above zero, not [{low}, {high}]")
        whole = spec is not None and spec.kind is int
        return Dimension(key, float(low), float(high), whole=whole, log=log)
    if numeric:
        allowed = "its range" if spec is None else spec.allowed()
        raise refuse(
            where, f"a numeric key takes [low, high] or [low, high, log] bounds within {allowed}"
        )
    choices = tuple(
        study_value(key, value, f"{where}[{index}]", vehicle) for index, value in enumerate(raw)
    )
    return Dimension(key, choices=choices)


def parse_optimize_spec(document: Any, where: str, directory: Path) -> OptimizeSpec:
    """An optimize spec from its parsed YAML.

    Raises:
        ConfigError: one line naming the field or key and what is allowed.
    """
    if not isinstance(document, Mapping):
        raise refuse(
            where, f"an optimize spec is a mapping with the fields {', '.join(OPTIMIZE_FIELDS)}"
        )
    unknown = [str(name) for name in document if name not in OPTIMIZE_FIELDS]
    if unknown:
        raise refuse(where, f"unknown field {unknown[0]!r}; allowed: {', '.join(OPTIMIZE_FIELDS)}")
    vehicle = study_vehicle(document, where, directory)
    base_values, fixed = base_and_fixed(document, where, directory, vehicle)
    space = tuple(
        _dimension(
            study_key(key, f"{where}: design", vehicle), raw, f"{where}: design.{key}", vehicle
        )
        for key, raw in section_of(document, "design", where).items()
    )
    if not space:
        raise refuse(f"{where}: design", "name at least one design key with its bounds or choices")
    twice = {dimension.key for dimension in space} & set(fixed)
    if twice:
        raise refuse(where, f"key {sorted(twice)[0]} is both set and designed; give it once")
    return OptimizeSpec(
        base_values=base_values,
        fixed=fixed,
        space=space,
        seeds=count_field(document, "seeds", 1, 1, where),
        trials=count_field(document, "trials", 50, 1, where),
        population=count_field(document, "population", 20, 2, where),
        root_seed=count_field(document, "root_seed", 0, 0, where),
        vehicle=vehicle,
    )


def load_optimize_spec(path: Path) -> OptimizeSpec:
    """Read and validate an optimize spec file."""
    return parse_optimize_spec(read_document(path), str(path), path.parent)


def design_values(spec: OptimizeSpec, design: Mapping[str, Value]) -> dict[str, Value]:
    """The full config of a design (its road seed left at the base's)."""
    return {**spec.base_values, **spec.fixed, **design}


PASSIVE = {"active_controller.mode": "passive"}
"""The reference every design is scored against: the same car with passive dampers."""


def _passive(vehicle: VehicleFile | None) -> dict[str, Value]:
    """:data:`PASSIVE`, of a vehicle on every corner (over a corner's own mode too)."""
    if vehicle is None:
        return dict(PASSIVE)
    return {**PASSIVE, **{f"{corner}.active_controller.mode": "passive" for corner in CORNERS}}


def _ride_scores(
    vehicle: VehicleFile | None,
) -> tuple[
    Callable[[Mapping[str, Any]], float],
    Callable[[Mapping[str, Any], Mapping[str, Any]], float],
    str,
]:
    """What a drive is scored by: its body's RMS acceleration; its tyre load against the passive
    drive's; the name of its net energy. A quarter car's are its own. A vehicle's are the
    acceleration at the driver's seat (with a body; without one, the corners' mean), the worst
    corner's tyre load ratio (the car holds the road no better than its worst wheel) and the
    car's net energy."""
    if vehicle is None:
        return (
            lambda drive: float(drive["rms_body_accel_mps2"]),
            lambda drive, passive: float(
                drive["rms_dynamic_tire_load_n"] / passive["rms_dynamic_tire_load_n"]
            ),
            "net_energy_j",
        )

    def body(drive: Mapping[str, Any]) -> float:
        if "vehicle.rms_seat_accel_mps2" in drive:
            return float(drive["vehicle.rms_seat_accel_mps2"])
        return sum(float(drive[f"{c}.rms_body_accel_mps2"]) for c in CORNERS) / len(CORNERS)

    def tire(drive: Mapping[str, Any], passive: Mapping[str, Any]) -> float:
        key = "rms_dynamic_tire_load_n"
        return max(float(drive[f"{c}.{key}"] / passive[f"{c}.{key}"]) for c in CORNERS)

    return body, tire, "vehicle.net_energy_j"


def describe_design(
    spec: OptimizeSpec, design: Mapping[str, Value], name: str
) -> dict[str, Mapping[str, Any]]:
    """A design's files: its params file; of a vehicle, its vehicle file (the design's vehicle and
    corner keys applied) and the params file its corners start from (the corner config with the
    design's every-corner keys), so that ``simulate --vehicle DESIGN.yaml`` drives it."""
    if spec.vehicle is None:
        return {
            f"{name}.yaml": Config(
                values=design_values(spec, design), source="optimize"
            ).to_params_file()
        }
    carried = vehicle_task_values(spec.vehicle, {**spec.fixed, **design})
    corners = {
        **spec.base_values,
        **{key: value for key, value in carried["set"].items() if key != SEED_KEY},
    }
    section = {**carried[VEHICLE_KEY]["section"], "corner_config": f"{name}.corners.yaml"}
    return {
        f"{name}.yaml": {"vehicle": section},
        f"{name}.corners.yaml": Config(values=corners, source="optimize").to_params_file(),
    }


def starting_design(spec: OptimizeSpec) -> dict[str, Value]:
    """The car the spec starts from (its base config with its ``set``), as far as the design
    space holds its values: the first design a new study tries, so that the front is measured
    against the car as it is."""
    values = {**spec.base_values, **spec.fixed}
    return {
        dimension.key: values[dimension.key]
        for dimension in spec.space
        if dimension.key in values and dimension.holds(values[dimension.key])
    }


def suspension_problem(spec: OptimizeSpec) -> Problem:
    """Inhibition up, tyre load ratio down, net energy at least zero, over the spec's seeds (of a
    vehicle: :func:`_ride_scores`); a new study starts from :func:`starting_design`."""
    from suspension_regen.studies.sweep import run_task

    seeds = road_seeds(spec.root_seed, spec.seeds)
    passive: dict[int, dict[str, Any]] = {}
    body, tire_ratio, net_key = _ride_scores(spec.vehicle)

    def drive(settings: Mapping[str, Value], seed: int) -> dict[str, Any]:
        return drive_values(spec.base_values, spec.vehicle, {**settings, SEED_KEY: seed})

    def seed_of(task: Mapping[str, Any]) -> Any:
        return (task["set"] if spec.vehicle is not None else task)[SEED_KEY]

    def tasks(design: dict[str, Value]) -> list[Any]:
        settings = {**spec.fixed, **design}
        drives = [drive(settings, seed) for seed in seeds]
        return drives + [
            drive({**settings, **_passive(spec.vehicle)}, seed)
            for seed in seeds
            if seed not in passive
        ]

    def score(
        design: dict[str, Value], drives_run: list[Any], outcomes: list[dict[str, Any]]
    ) -> tuple[list[float], float] | None:
        drives = outcomes[: len(seeds)]
        passive.update(
            {
                seed_of(task): outcome
                for task, outcome in zip(
                    drives_run[len(seeds) :], outcomes[len(seeds) :], strict=True
                )
                if outcome["status"] == OK
            }
        )
        if any(outcome["status"] != OK for outcome in drives) or len(passive) < len(seeds):
            return None
        inhibition = [
            1.0 - body(drive) / body(passive[seed])
            for seed, drive in zip(seeds, drives, strict=True)
        ]
        tire = [tire_ratio(drive, passive[seed]) for seed, drive in zip(seeds, drives, strict=True)]
        net = [drive[net_key] for drive in drives]
        return [100.0 * sum(inhibition) / len(seeds), sum(tire) / len(seeds)], -sum(net) / len(
            seeds
        )

    return Problem(
        names=("inhibition_pct", "tire_load_ratio"),
        directions=("maximize", "minimize"),
        space=spec.space,
        tasks=tasks,
        run=run_task,
        score=score,
        constraint_name="minus_net_energy_j",
        describe=lambda design, name: describe_design(spec, design, name),
        start=starting_design(spec),
    )


def _open_study(problem: Problem, path: Path, population: int, seed: int, resume: bool) -> Any:
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend
    from optuna.trial import TrialState

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = optuna.samplers.NSGAIISampler(population_size=population, seed=seed)
    study = optuna.create_study(
        storage=JournalStorage(JournalFileBackend(str(path))),
        study_name=STUDY_NAME,
        directions=[optuna.study.StudyDirection[d.upper()] for d in problem.directions],
        sampler=sampler,
        load_if_exists=resume,
    )
    for stale in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.tell(stale.number, state=TrialState.FAIL)  # in flight when the last run was killed
    if not study.trials and problem.start:
        study.enqueue_trial(dict(problem.start))
    return study


def search(
    problem: Problem,
    client: Any,
    study_path: Path,
    trials: int,
    population: int = 20,
    seed: int = 0,
    resume: bool = False,
    on_progress: Callable[[int, int, int], None] | None = None,
) -> Any:
    """Run the study to ``trials`` finished trials (counting those stored before, on resume),
    as many designs in flight as the client has workers; returns the Optuna study."""
    from distributed import wait
    from optuna.trial import TrialState

    from suspension_regen.studies.sweep import worker_count

    study = _open_study(problem, study_path, population, seed, resume)
    finished = len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.FAIL)))
    parallel = worker_count(client)
    in_flight: list[tuple[Any, dict[str, Value], list[Any], list[Any]]] = []
    failed = 0
    while finished < trials:
        while len(in_flight) < parallel and finished + len(in_flight) < trials:
            trial = study.ask()
            design = {dimension.key: dimension.suggest(trial) for dimension in problem.space}
            tasks = problem.tasks(design)
            futures = [client.submit(problem.run, task, pure=False) for task in tasks]
            in_flight.append((trial, design, tasks, futures))
        wait(
            [future for *_, futures in in_flight for future in futures],
            return_when="FIRST_COMPLETED",
        )
        still: list[tuple[Any, dict[str, Value], list[Any], list[Any]]] = []
        for trial, design, tasks, futures in in_flight:
            if not all(future.done() for future in futures):
                still.append((trial, design, tasks, futures))
                continue
            outcomes = []
            for future in futures:
                try:
                    outcomes.append(future.result())
                except Exception as error:  # noqa: BLE001 (a drive whose workers kept dying)
                    outcomes.append(
                        {"status": "failed", "error": f"{error.__class__.__name__}: {error}"}
                    )
            scored = problem.score(design, tasks, outcomes)
            if scored is None:
                study.tell(trial, state=TrialState.FAIL)
                failed += 1
            else:
                values, constraint = scored
                trial.set_constraint(problem.constraint_name, constraint)
                study.tell(trial, values)
            finished += 1
            if on_progress is not None:
                on_progress(finished, failed, trials)
        in_flight = still
    return study


def constraint_of(trial: Any) -> float:
    """A finished trial's constraint (at most zero: feasible)."""
    return float(max(trial.constraints.values(), default=math.inf))


def pareto_front(problem: Problem, study: Any) -> list[Any]:
    """The feasible finished trials that no other feasible one dominates, best first objective
    first; of designs with equal scores (keys the design does not use), the first tried."""
    from optuna.trial import TrialState

    signs = [1.0 if direction == "minimize" else -1.0 for direction in problem.directions]
    feasible = [
        trial
        for trial in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
        if constraint_of(trial) <= 0.0
    ]

    def key(trial: Any) -> list[float]:
        return [sign * value for sign, value in zip(signs, trial.values, strict=True)]

    def dominates(a: list[float], b: list[float]) -> bool:
        return all(x <= y for x, y in zip(a, b, strict=True)) and a != b

    front: dict[tuple[float, ...], Any] = {}
    for trial in sorted(feasible, key=lambda trial: trial.number):
        if not any(dominates(key(other), key(trial)) for other in feasible):
            front.setdefault(tuple(trial.values), trial)  # equal scores: the first design
    return sorted(front.values(), key=key)


def write_front(problem: Problem, study: Any, out: Path) -> list[Any]:
    """``pareto.csv``, ``pareto.png`` and ``designs/NAME.yaml`` per front design, each written
    whole; returns the front."""
    import csv
    import os

    import yaml

    from suspension_regen.plots import pareto_plot

    front = pareto_front(problem, study)
    keys = [dimension.key for dimension in problem.space]
    designs = out / "designs"
    designs.mkdir(exist_ok=True)
    rows = []
    for rank, trial in enumerate(front, start=1):
        name = f"design_{rank:02d}"
        rows.append(
            [
                name,
                trial.number,
                *(trial.params[key] for key in keys),
                *trial.values,
                constraint_of(trial),
            ]
        )
        for file_name, document in problem.describe(dict(trial.params), name).items():
            staging = designs / f".{file_name}.partial"
            staging.write_text(yaml.safe_dump(dict(document), sort_keys=False))
            os.replace(staging, designs / file_name)
    staging = out / ".pareto.csv.partial"
    with open(staging, "w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["design", "trial", *keys, *problem.names, problem.constraint_name])
        writer.writerows(rows)
    os.replace(staging, out / "pareto.csv")
    pareto_plot(study, front, problem.names, problem.constraint_name, out / "pareto.png")
    return front


def run_optimize(
    spec: OptimizeSpec,
    out: Path,
    trials: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    on_progress: Callable[[int, int, int], None] | None = None,
    problem: Problem | None = None,
) -> list[Any]:
    """The whole command: the study on a cluster, then its front's files; returns the front."""
    from suspension_regen.studies.sweep import connected

    study_path = out / STUDY
    if resume and not study_path.is_file():
        raise ConfigError(f"{out}: no {STUDY} to resume; run without --resume first")
    if not resume and out.exists() and not (out.is_dir() and not any(out.iterdir())):
        raise ConfigError(
            f"{out} already exists; choose a new directory (or pass --resume to continue its study)"
        )
    out.mkdir(parents=True, exist_ok=True)
    problem = problem or suspension_problem(spec)
    with connected(workers, scheduler) as client:
        study = search(
            problem,
            client,
            study_path,
            trials or spec.trials,
            spec.population,
            spec.root_seed,
            resume,
            on_progress,
        )
    return write_front(problem, study, out)


def front_table(problem: Problem, front: Sequence[Any]) -> list[str]:
    """Printable lines of a front."""
    keys = [dimension.key for dimension in problem.space]
    lines = []
    for rank, trial in enumerate(front, start=1):
        design = ", ".join(
            f"{key.split('.')[-1]}={trial.params[key]:.4g}"
            if isinstance(trial.params[key], float)
            else f"{key.split('.')[-1]}={trial.params[key]}"
            for key in keys
        )
        scores = ", ".join(
            f"{name} {value:.4g}" for name, value in zip(problem.names, trial.values, strict=True)
        )
        lines.append(f"design_{rank:02d}: {scores}; {design}")
    return lines
