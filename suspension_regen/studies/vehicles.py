"""A study's drives of a whole car: the spec's ``vehicle:`` field, the keys a study of a vehicle
may set or sweep, and the task that drives one vehicle.

A study of a vehicle names a vehicle file instead of a ``base`` params file. Its keys are:

- a config key (``linkage_generator.gear_ratio``): every corner's, as ``simulate --vehicle
  --set`` sets it (a corner's own override in the vehicle file still wins); the road's keys
  (``road_profile.*``) and the seed are the vehicle's, so they are set this way;
- a corner's config key (``front_left.linkage_generator.gear_ratio``): that corner's own
  override, as the vehicle file's ``corners:`` gives it;
- a vehicle key: ``vehicle.wheelbase_m``, ``vehicle.track_width_m`` or one of the body's
  (``vehicle.body.pitch_inertia_kg_m2``, ...), for a vehicle file with a body.

A task carries the vehicle file's section and its corner config's values, with the task's vehicle
and corner keys applied, and its every-corner keys beside them, so that a worker that has neither
file builds the vehicle (``vehicle.build_vehicle``): a value the vehicle refuses (a centre of mass
behind the rear axle, a key two blocks disagree on) is that task's failed row.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import asdict
from pathlib import Path
from typing import Any

from suspension_regen.config import SPECS, Value, default_config_path
from suspension_regen.errors import ConfigError
from suspension_regen.model.kinds import CORNERS, TRACK_WIDTH_RANGE_M, WHEELBASE_RANGE_M
from suspension_regen.vehicle import BODY_KEYS, VehicleFile, read_vehicle_file

GEOMETRY_KEYS = {
    "vehicle.wheelbase_m": WHEELBASE_RANGE_M,
    "vehicle.track_width_m": TRACK_WIDTH_RANGE_M,
}
"""The vehicle's own keys a study may set, with their allowed ranges (m)."""
BODY_PREFIX = "vehicle.body."
VEHICLE_KEY = "vehicle"
"""The spec field that names the vehicle file, and the task value that carries it."""


def vehicle_file_of(raw: Any, where: str, directory: Path) -> VehicleFile:
    """The vehicle file a spec's ``vehicle:`` names (relative to the spec, or a shipped one's
    name), read.

    Raises:
        ConfigError: not a path, or a file that is not a vehicle file (one line).
    """
    if not isinstance(raw, str) or not raw:
        raise ConfigError(f"{where}: vehicle: expected the path of a vehicle file")
    path = directory / raw
    if not path.is_file():
        try:
            path = default_config_path(raw)
        except ConfigError:
            raise ConfigError(
                f"{where}: vehicle: no vehicle file {str(directory / raw)!r}, nor a shipped one"
                " of that name"
            ) from None
    try:
        return read_vehicle_file(path)
    except ConfigError as error:
        raise ConfigError(f"{where}: vehicle: {error}") from None


def _corner_and_key(key: str) -> tuple[str | None, str]:
    corner, _, rest = key.partition(".")
    return (corner, rest) if corner in CORNERS else (None, key)


def is_vehicle_key(key: str) -> bool:
    """A key of the vehicle's own (its geometry, its body's), not of a corner's config."""
    return key in GEOMETRY_KEYS or key.startswith(BODY_PREFIX)


def config_key_of(key: str) -> str:
    """The config key a study's key of a corner, or of every corner, sets (its corner's prefix
    off)."""
    return _corner_and_key(key)[1]


def checked_vehicle_key(key: Any, where: str, document: VehicleFile) -> str:
    """A key of a study of a vehicle (see the module's docstring).

    Raises:
        ConfigError: a key the vehicle has not, naming what is allowed.
    """
    if isinstance(key, str) and (key in SPECS or key in GEOMETRY_KEYS):
        return key
    if isinstance(key, str) and key.startswith(BODY_PREFIX):
        if key.removeprefix(BODY_PREFIX) not in BODY_KEYS:
            raise ConfigError(
                f"{where}: unknown key {key!r}; the body's keys: {', '.join(BODY_KEYS)}"
            )
        if "body" not in document.section:
            raise ConfigError(
                f"{where}: {key}: the vehicle file {document.where!r} has no body (vehicle.body)"
            )
        return key
    corner, rest = _corner_and_key(key) if isinstance(key, str) else (None, "")
    if corner is not None and rest in SPECS:
        if rest.startswith("road_profile."):
            raise ConfigError(
                f"{where}: {key}: the road is the vehicle's; give {rest} without the corner,"
                " for every corner"
            )
        return str(key)
    raise ConfigError(
        f"{where}: unknown key {key!r}; allowed: a config key (every corner), CORNER.KEY (one"
        f" corner: {', '.join(CORNERS)}), {', '.join(GEOMETRY_KEYS)} or {BODY_PREFIX}KEY"
    )


def vehicle_key_value(key: str, raw: Any, where: str) -> float:
    """A vehicle key's value: a number, in its range for the geometry (the body's ranges depend
    on the geometry, and the vehicle itself refuses a value outside them: a failed row)."""
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        raise ConfigError(f"{where}: {key} takes a number, not {raw!r}")
    low, high = GEOMETRY_KEYS.get(key, (float("-inf"), float("inf")))
    if not low <= raw <= high:
        raise ConfigError(f"{where}: {key}: {raw!r}; give a number from {low:g} to {high:g} m")
    return float(raw)


def vehicle_task_values(document: VehicleFile, settings: Mapping[str, Value]) -> dict[str, Any]:
    """A task's values: the vehicle file with the task's vehicle and corner keys applied, and its
    keys for every corner (``set``)."""
    section = copy.deepcopy(document.section)
    every_corner: dict[str, Value] = {}
    for key, value in settings.items():
        if key in GEOMETRY_KEYS:
            section[key.removeprefix("vehicle.")] = value
        elif key.startswith(BODY_PREFIX):
            section["body"][key.removeprefix(BODY_PREFIX)] = value
        else:
            corner, rest = _corner_and_key(key)
            if corner is None:
                every_corner[key] = value
            else:
                corners = section.setdefault("corners", {})
                corners[corner] = {**(corners.get(corner) or {}), rest: value}
    carried = {**asdict(document), "section": section}
    return {VEHICLE_KEY: carried, "set": every_corner}
