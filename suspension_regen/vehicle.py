"""A whole car offline: four energy-fed corners on one two-track road (issue 16).

A vehicle file (YAML) names the params file every corner starts from, the car's wheelbase and
track width, and each corner's own overrides (a different generator or controller at the rear):

    vehicle:
      corner_config: default.yaml      # relative to this file, or a shipped config's name
      wheelbase_m: 2.7
      track_width_m: 1.5
      corners:
        front_left: {}
        front_right: {}
        rear_left: {active_controller.mode: regen}
        rear_right: {active_controller.mode: regen}

The road is the corner config's ISO 8608 road (grade, speed, seed, cut-off) laid as a two-track
road (``model.two_track``): the left wheels on the left track, the right ones on the right, the
rear ones a wheelbase behind the front ones; the road's keys are the vehicle's, not a corner's.
Each corner is today's quarter car with its energy chain, stepped by ``simulate`` on the heights
under its wheel (``road_profile.wheel``, set here, with the vehicle's wheelbase and track). The
body that ties the corners together (heave, pitch and roll) is not modelled yet: the corners
ride independently.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from suspension_regen.config import Config, default_config_path, resolve
from suspension_regen.errors import ConfigError
from suspension_regen.metrics import flat_metrics
from suspension_regen.model.kinds import CORNERS, TRACK_WIDTH_RANGE_M, WHEELBASE_RANGE_M
from suspension_regen.simulation import RunResult, simulate

CORNER_METRICS = (
    "harvested_energy_j",
    "actuation_energy_j",
    "net_energy_j",
    "mean_harvested_power_w",
    "rms_body_accel_mps2",
    "rms_weighted_body_accel_mps2",
    "rms_suspension_travel_m",
    "rms_dynamic_tire_load_n",
    "energy_balance_error",
)
"""What the vehicle reports per corner."""
TOTALS = ("harvested_energy_j", "actuation_energy_j", "net_energy_j", "mean_harvested_power_w")
"""What the vehicle adds up over its corners."""


@dataclass(frozen=True)
class Vehicle:
    """A car: its geometry and each corner's resolved config."""

    wheelbase_m: float
    track_width_m: float
    corners: dict[str, Config]


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML that refuses a key given twice in one mapping (a corner named twice)."""


def _unique_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    seen: set[Any] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node)
        if key in seen:
            raise ConfigError(f"vehicle file: {key!r} is given twice")
        seen.add(key)
    return dict(loader.construct_pairs(node))


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _unique_mapping)


def default_vehicle_path() -> Path:
    """The shipped ``config/vehicle.yaml``."""
    return default_config_path("vehicle.yaml")


def _number(section: dict[str, Any], key: str, allowed: tuple[float, float]) -> float:
    value = section.get(key)
    low, high = allowed
    if isinstance(value, bool) or not isinstance(value, int | float) or not low <= value <= high:
        raise ConfigError(f"vehicle.{key}: {value!r}; give a number from {low:g} to {high:g} m")
    return float(value)


def load_vehicle(
    path: Path | None, overrides: list[str], duration_s: float | None = None
) -> Vehicle:
    """The vehicle of ``path`` (default: the shipped one), with ``overrides`` (``KEY=VALUE``)
    applied to every corner.

    Raises:
        ConfigError: a file or value that cannot be used (the message says what is allowed).
    """
    where = default_vehicle_path() if path is None else path
    try:
        data = yaml.load(where.read_text(), Loader=_UniqueKeyLoader)
    except OSError as error:
        raise ConfigError(f"vehicle file {str(where)!r}: {error.strerror or error}") from None
    except yaml.YAMLError as error:
        raise ConfigError(f"vehicle file {str(where)!r} is not YAML: {error}") from None
    section = data.get("vehicle") if isinstance(data, dict) else None
    if not isinstance(section, dict) or set(data) != {"vehicle"}:
        raise ConfigError(
            f"vehicle file {str(where)!r}: give one mapping `vehicle:` with corner_config,"
            " wheelbase_m, track_width_m and corners"
        )
    unknown = set(section) - {"corner_config", "wheelbase_m", "track_width_m", "corners"}
    if unknown:
        raise ConfigError(
            f"vehicle.{sorted(unknown)[0]}: unknown key; allowed: corner_config, wheelbase_m,"
            " track_width_m, corners"
        )
    wheelbase = _number(section, "wheelbase_m", WHEELBASE_RANGE_M)
    track = _number(section, "track_width_m", TRACK_WIDTH_RANGE_M)
    corners = section.get("corners")
    if not isinstance(corners, dict) or set(corners) != set(CORNERS):
        named = sorted(corners) if isinstance(corners, dict) else corners
        raise ConfigError(
            f"vehicle.corners: {named!r}; give each of {', '.join(CORNERS)} once (its"
            " overrides, or {})"
        )
    base = _corner_config_path(where, section.get("corner_config", "default.yaml"))
    resolved: dict[str, Config] = {}
    for name in CORNERS:
        own = corners[name] or {}
        if not isinstance(own, dict):
            raise ConfigError(f"vehicle.corners.{name}: give a mapping of KEY: VALUE overrides")
        road_keys = sorted(key for key in own if str(key).startswith("road_profile."))
        if road_keys:
            raise ConfigError(
                f"vehicle.corners.{name}.{road_keys[0]}: the road is the vehicle's; set it in"
                " the corner config or with --set for every corner"
            )
        corner_overrides = [f"{key}={_yaml_value(value)}" for key, value in own.items()]
        wheel = [
            f"road_profile.wheel={name}",
            f"road_profile.wheelbase_m={wheelbase!r}",
            f"road_profile.track_width_m={track!r}",
        ]
        try:
            resolved[name] = resolve(base, [*overrides, *corner_overrides, *wheel], duration_s)
        except ConfigError as error:
            raise ConfigError(f"vehicle.corners.{name}: {error}") from None
    road = resolved[CORNERS[0]]
    if road["road_profile.profile"] != "iso8608":
        raise ConfigError(
            f"road_profile.profile: {road['road_profile.profile']!r}; a vehicle drives an"
            " iso8608 road (its two tracks)"
        )
    return Vehicle(wheelbase, track, resolved)


def _yaml_value(value: Any) -> str:
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


def _corner_config_path(vehicle_file: Path, named: Any) -> Path:
    if not isinstance(named, str) or not named:
        raise ConfigError(f"vehicle.corner_config: {named!r}; give a params file's path")
    beside = vehicle_file.parent / named
    if beside.exists():
        return beside
    shipped = default_config_path(named)
    if shipped.exists():
        return shipped
    raise ConfigError(
        f"vehicle.corner_config: {named!r} is neither beside {str(vehicle_file)!r} nor a"
        " shipped config"
    )


@dataclass(frozen=True)
class VehicleResult:
    """Each corner's run and the vehicle's metrics."""

    corners: dict[str, RunResult]
    metrics: dict[str, Any]


def simulate_vehicle(vehicle: Vehicle) -> VehicleResult:
    """Every corner on its wheel's road, and the vehicle's metrics (:func:`vehicle_metrics`)."""
    runs = {name: simulate(vehicle.corners[name], keep_trace=False) for name in CORNERS}
    return VehicleResult(runs, vehicle_metrics({name: run.metrics for name, run in runs.items()}))


def vehicle_metrics(corner_metrics: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """A vehicle's metrics from its corners' (``simulate``'s, a graph's or a bag's): per corner
    (``CORNER_METRICS``, as ``front_left.harvested_energy_j``) and in total (``TOTALS``, as
    ``vehicle.harvested_energy_j``)."""
    metrics: dict[str, Any] = {}
    for name in CORNERS:
        flat = flat_metrics(corner_metrics[name])
        for key in CORNER_METRICS:
            if key in flat:
                metrics[f"{name}.{key}"] = flat[key]
    for key in TOTALS:
        values = [metrics.get(f"{name}.{key}") for name in CORNERS]
        if all(isinstance(value, float) and math.isfinite(value) for value in values):
            metrics[f"vehicle.{key}"] = float(sum(values))  # type: ignore[arg-type]
    return metrics
