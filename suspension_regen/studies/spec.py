"""Sweep specs: the file format, its validation, and the tasks it expands to.

A spec is YAML::

    base: my_car.yaml            # params file, relative to the spec (default: the package's)
    # vehicle: full_car.yaml     # or a whole car: a vehicle file (``studies.vehicles``)
    set:                         # fixed overrides
      sim.duration_s: 60.0
    grid:                        # Cartesian product of the axes
      road_profile.speed_kmh: [40.0, 60.0, 80.0]
      linkage_generator.gear_ratio: {from: 5.0, to: 15.0, count: 5}
    zip:                         # equal-length lists, taken together
      road_profile.grade: [B, C]
      vehicle_label: ...         # (every key must be a config key)
    seeds: 4                     # road seeds per point (Monte Carlo)
    root_seed: 0

Every grid point runs with the same ``seeds`` road seeds, derived from ``root_seed`` by
``numpy.random.SeedSequence.spawn`` (common random numbers: points differ by their design, not
their roads). Each task is one fully resolved config, identified by a hash of its values and the
package version.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from suspension_regen import __version__
from suspension_regen.config import (
    SPECS,
    Value,
    check_value,
    default_config_path,
    load_params_file,
)
from suspension_regen.errors import ConfigError
from suspension_regen.studies.vehicles import (
    checked_vehicle_key,
    config_key_of,
    is_vehicle_key,
    vehicle_file_of,
    vehicle_key_value,
    vehicle_task_values,
)
from suspension_regen.vehicle import VehicleFile

SEED_KEY = "road_profile.seed"
SPEC_FIELDS = ("base", "vehicle", "set", "grid", "zip", "seeds", "root_seed")
MAX_TASKS = 1_000_000


@dataclass(frozen=True)
class Task:
    """One drive of a sweep: its hash, its grid point's swept values, its seed, its config."""

    task_id: str
    point: tuple[tuple[str, Value], ...]
    seed: int
    values: Mapping[str, Any]
    """The config's values; of a vehicle's drive, ``studies.vehicles.vehicle_task_values``."""


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, validated sweep spec."""

    source: str
    base_values: Mapping[str, Value]
    fixed: Mapping[str, Value]
    grid: Mapping[str, list[Value]]
    zipped: Mapping[str, list[Value]]
    seeds: int
    root_seed: int
    vehicle: VehicleFile | None = None
    """The vehicle file of a study of a whole car (``base_values`` are then its corner
    config's)."""

    @property
    def swept_keys(self) -> tuple[str, ...]:
        """The keys that vary between grid points, grid axes first."""
        return (*self.grid, *self.zipped)

    def points(self) -> list[tuple[tuple[str, Value], ...]]:
        """Every grid point: the grid's product, each with every row of the zipped lists."""
        axes = [[(key, value) for value in values] for key, values in self.grid.items()]
        rows: list[tuple[tuple[str, Value], ...]] = [()]
        if self.zipped:
            length = len(next(iter(self.zipped.values())))
            rows = [
                tuple((key, values[index]) for key, values in self.zipped.items())
                for index in range(length)
            ]
        return [(*combination, *row) for combination in itertools.product(*axes) for row in rows]

    def road_seeds(self) -> list[int]:
        """The road seeds every point runs with, derived from ``root_seed``."""
        return road_seeds(self.root_seed, self.seeds)

    def tasks(self) -> list[Task]:
        """Every task of the sweep, point by point, seed by seed."""
        seeds = self.road_seeds() if SEED_KEY not in self.swept_keys else [None]
        found = []
        for point in self.points():
            for seed in seeds:
                settings = {**self.fixed, **dict(point)}
                if seed is not None:
                    settings[SEED_KEY] = seed
                values = drive_values(self.base_values, self.vehicle, settings)
                seed_value = settings.get(SEED_KEY, self.base_values[SEED_KEY])
                found.append(Task(task_hash(values), point, int(seed_value), values))  # type: ignore[arg-type]
        return found


def drive_values(
    base_values: Mapping[str, Value], vehicle: VehicleFile | None, settings: Mapping[str, Value]
) -> dict[str, Any]:
    """A drive's task values: the base config with ``settings``, or the vehicle's with them."""
    if vehicle is not None:
        return vehicle_task_values(vehicle, settings)
    return {**base_values, **settings}


def task_hash(values: Mapping[str, Any]) -> str:
    """The task's identity: a hash of its fully resolved config and the package version."""
    text = json.dumps({"version": __version__, "config": dict(values)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def refuse(where: str, message: str) -> ConfigError:
    return ConfigError(f"{where}: {message}")


def checked_value(key: str, raw: Any, where: str) -> Value:
    """A value checked against the key's schema (integers widened where a float is declared)."""
    spec = SPECS[key]
    if spec.kind is float and type(raw) is int:
        raw = float(raw)
    if spec.kind is float and isinstance(raw, list):
        raw = [float(v) if type(v) is int else v for v in raw]
    try:
        return check_value(spec, raw)
    except ConfigError as error:
        raise refuse(where, str(error)) from None


def study_key(key: Any, where: str, vehicle: VehicleFile | None) -> str:
    """A key a study may set: a config key, or of a study of a vehicle its keys
    (``studies.vehicles``)."""
    if vehicle is not None:
        return checked_vehicle_key(key, where, vehicle)
    return checked_key(key, where)


def study_value(key: str, raw: Any, where: str, vehicle: VehicleFile | None) -> Value:
    """A value of a study's key (:func:`study_key`), checked."""
    if vehicle is not None and is_vehicle_key(key):
        return vehicle_key_value(key, raw, where)
    return checked_value(config_key_of(key) if vehicle is not None else key, raw, where)


def checked_key(key: Any, where: str) -> str:
    if not isinstance(key, str) or key not in SPECS:
        raise refuse(
            where,
            f"unknown key {key!r}; allowed: the config keys of `simulate --help` (for example"
            " road_profile.speed_kmh)",
        )
    return key


def axis_values(key: str, raw: Any, where: str, vehicle: VehicleFile | None = None) -> list[Value]:
    """An axis's values: a list, or a range ``{from, to, count}`` / ``{from, to, step}``."""
    if isinstance(raw, Mapping):
        if set(raw) not in ({"from", "to", "count"}, {"from", "to", "step"}):
            raise refuse(
                where,
                "a range is {from: LOW, to: HIGH, count: N} or {from: LOW, to: HIGH, step: S};"
                f" got the fields {sorted(map(str, raw))}",
            )
        low, high = raw["from"], raw["to"]
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (low, high)):
            raise refuse(where, "a range's from and to must be numbers")
        if "count" in raw:
            count = raw["count"]
            if not isinstance(count, int) or isinstance(count, bool) or count < 1:
                raise refuse(where, f"count must be a positive integer, not {count!r}")
            numbers = np.linspace(float(low), float(high), count).tolist()
        else:
            step = raw["step"]
            if not isinstance(step, (int, float)) or isinstance(step, bool) or not step > 0:
                raise refuse(where, f"step must be a positive number, not {step!r}")
            count = int(np.floor((float(high) - float(low)) / float(step) + 1e-9)) + 1
            if count < 1:
                raise refuse(where, "the range is empty: `to` is below `from`")
            numbers = [float(low) + index * float(step) for index in range(count)]
        whole = (vehicle is None or not is_vehicle_key(key)) and SPECS[
            config_key_of(key)
        ].kind is int
        if whole:
            numbers = [round(number) for number in numbers]
        raw = numbers
    if not isinstance(raw, list):
        raise refuse(where, f"an axis is a list of values or a range, not {type(raw).__name__}")
    if not raw:
        raise refuse(where, "the axis is empty; give it at least one value")
    return [study_value(key, item, f"{where}[{index}]", vehicle) for index, item in enumerate(raw)]


def section_of(document: Mapping[str, Any], name: str, where: str) -> Mapping[Any, Any]:
    section = document.get(name)
    if section is None:
        return {}
    if not isinstance(section, Mapping):
        raise refuse(
            f"{where}: {name}", f"expected a mapping of config keys, not {type(section).__name__}"
        )
    return section


def count_field(document: Mapping[str, Any], name: str, default: int, low: int, where: str) -> int:
    value = document.get(name, default)
    if not isinstance(value, int) or isinstance(value, bool) or value < low:
        raise refuse(f"{where}: {name}", f"expected an integer of at least {low}, not {value!r}")
    return value


def study_vehicle(document: Mapping[str, Any], where: str, directory: Path) -> VehicleFile | None:
    """The vehicle file a study spec names (``vehicle:``), read; ``None`` for a quarter car's."""
    if "vehicle" not in document:
        return None
    if "base" in document:
        raise refuse(
            where,
            "give base (a params file) or vehicle (a vehicle file, which names its corners'"
            " params file), not both",
        )
    return vehicle_file_of(document["vehicle"], where, directory)


def base_and_fixed(
    document: Mapping[str, Any], where: str, directory: Path, vehicle: VehicleFile | None = None
) -> tuple[dict[str, Value], dict[str, Value]]:
    """A study spec's ``base`` params file (every key, defaults filled in; of a vehicle, its
    corner config) and ``set`` overrides."""
    base_values: dict[str, Value] = {spec.key: spec.default for spec in SPECS.values()}
    if vehicle is not None:
        base_values.update(vehicle.corner_values)
    else:
        base = document.get("base")
        if base is not None and not isinstance(base, str):
            raise refuse(f"{where}: base", "expected the path of a params file")
        base_path = default_config_path() if base is None else (directory / base)
        if not base_path.is_file():
            raise refuse(f"{where}: base", f"no params file {str(base_path)!r}")
        base_values.update(load_params_file(base_path))
    fixed: dict[str, Value] = {}
    for key, raw in section_of(document, "set", where).items():
        checked = study_key(key, f"{where}: set", vehicle)
        fixed[checked] = study_value(checked, raw, f"{where}: set.{key}", vehicle)
    return base_values, fixed


def road_seeds(root_seed: int, count: int) -> list[int]:
    """``count`` road seeds derived from ``root_seed`` (``SeedSequence.spawn``), each in the
    range of ``road_profile.seed``."""
    children = np.random.SeedSequence(root_seed).spawn(count)
    return [int(child.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1)) for child in children]


def read_document(path: Path) -> Any:
    """A spec file's parsed YAML.

    Raises:
        ConfigError: unreadable or not YAML (one line).
    """
    where = str(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as error:
        raise refuse(
            where, f"cannot read the spec ({error.__class__.__name__}); give a YAML file"
        ) from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        raise refuse(where, f"not valid YAML{at}; a spec is a YAML mapping") from None


def parse_spec(document: Any, where: str, directory: Path) -> SweepSpec:
    """A spec from its parsed YAML; ``directory`` resolves a relative ``base``.

    Raises:
        ConfigError: one line naming the field or key and what is allowed.
    """
    if not isinstance(document, Mapping):
        raise refuse(where, f"a sweep spec is a mapping with the fields {', '.join(SPEC_FIELDS)}")
    unknown = [str(name) for name in document if name not in SPEC_FIELDS]
    if unknown:
        raise refuse(where, f"unknown field {unknown[0]!r}; allowed: {', '.join(SPEC_FIELDS)}")
    vehicle = study_vehicle(document, where, directory)
    base_values, fixed = base_and_fixed(document, where, directory, vehicle)
    grid = {
        study_key(key, f"{where}: grid", vehicle): axis_values(
            key, raw, f"{where}: grid.{key}", vehicle
        )
        for key, raw in section_of(document, "grid", where).items()
    }
    zipped = {
        study_key(key, f"{where}: zip", vehicle): axis_values(
            key, raw, f"{where}: zip.{key}", vehicle
        )
        for key, raw in section_of(document, "zip", where).items()
    }
    lengths = {len(values) for values in zipped.values()}
    if len(lengths) > 1:
        raise refuse(
            f"{where}: zip",
            f"the zipped lists differ in length ({sorted(lengths)}); give them equal lengths",
        )
    twice = set(grid) & set(zipped) or (set(grid) | set(zipped)) & set(fixed)
    if twice:
        raise refuse(
            where, f"key {sorted(twice)[0]} is given twice (in set, grid or zip); give it once"
        )
    spec = SweepSpec(
        source=where,
        base_values=base_values,
        fixed=fixed,
        grid=grid,
        zipped=zipped,
        seeds=count_field(document, "seeds", 1, 1, where),
        root_seed=count_field(document, "root_seed", 0, 0, where),
        vehicle=vehicle,
    )
    total = len(spec.points()) * (1 if SEED_KEY in spec.swept_keys else spec.seeds)
    if total > MAX_TASKS:
        raise refuse(where, f"the sweep has {total} tasks; at most {MAX_TASKS} are allowed")
    return spec


def load_spec(path: Path) -> SweepSpec:
    """Read and validate a sweep spec file.

    Raises:
        ConfigError: unreadable, not YAML, or not a valid spec (one line, naming what).
    """
    return parse_spec(read_document(path), str(path), path.parent)
