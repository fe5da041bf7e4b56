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

import numpy as np
import yaml

from suspension_regen.blocks import (
    build_controller,
    build_linkage_generator,
    build_rectifier_supercap,
    build_road,
    chain_arrays,
    compile_lock,
    end_stops,
    period_s,
    quarter_car_parameters,
    step_count,
)
from suspension_regen.config import Config, default_config_path, load_params_file, resolve_values
from suspension_regen.errors import ConfigError, DivergenceError
from suspension_regen.metrics import BodyRide, MetricsAccumulator, flat_metrics
from suspension_regen.model.chain import EXCHANGE_SLOTS, MECHANICAL_INPUT_J
from suspension_regen.model.energy import audit as energy_audit
from suspension_regen.model.energy import (
    linkage_generator_terms,
    rectifier_supercap_terms,
    shared_bus_audit,
)
from suspension_regen.model.full_car import BodyParameters, FullCar
from suspension_regen.model.full_car_chain import DIVERGED, run_full_car_steps
from suspension_regen.model.kinds import (
    CORNERS,
    TRACK_WIDTH_RANGE_M,
    WHEELBASE_RANGE_M,
    Exchange,
)
from suspension_regen.model.linkage_generator import OUTPUT_SLOTS
from suspension_regen.simulation import BLOCK_STEPS, RunResult, simulate
from suspension_regen.trace_columns import ENERGY_COLUMNS, PLANT_COLUMNS, trace_columns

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
    body: BodyParameters | None = None
    """The rigid body that ties the corners together; ``None``: the corners ride independently,
    each on a quarter car's body."""
    shared_bus: bool = False
    """One storage bus (the car's supercapacitor, the corner config's ``rectifier_supercap``)
    for every corner, instead of one each."""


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


def _number(
    section: dict[str, Any],
    key: str,
    allowed: tuple[float, float],
    unit: str = "m",
    where: str = "vehicle",
    default: float | None = None,
) -> float:
    value = section.get(key, default)
    low, high = allowed
    if isinstance(value, bool) or not isinstance(value, int | float) or not low <= value <= high:
        raise ConfigError(
            f"{where}.{key}: {value!r}; give a number from {low:g} to {high:g} {unit}"
        )
    return float(value)


VEHICLE_FIELDS = ("corner_config", "wheelbase_m", "track_width_m", "corners", "body", "storage_bus")
"""A vehicle file's ``vehicle:`` keys."""
STORAGE_BUSES = ("per_corner", "shared")
"""A vehicle file's ``storage_bus``: one bus per corner (the default) or one for the car."""
BODY_KEYS = {
    "mass_kg": ((200.0, 5000.0), "kg"),
    "pitch_inertia_kg_m2": ((50.0, 20000.0), "kg m^2"),
    "roll_inertia_kg_m2": ((20.0, 10000.0), "kg m^2"),
    "cg_behind_front_axle_m": (None, "m"),
    "seat_ahead_of_cg_m": (None, "m"),
    "seat_left_of_cg_m": (None, "m"),
}
"""A vehicle file's ``body:`` keys, their ranges (``None``: set by the car's geometry) and units."""


def _body(section: Any, wheelbase_m: float, track_width_m: float) -> BodyParameters:
    if not isinstance(section, dict):
        raise ConfigError(f"vehicle.body: give a mapping of {', '.join(BODY_KEYS)}")
    unknown = sorted(set(section) - set(BODY_KEYS))
    if unknown:
        raise ConfigError(
            f"vehicle.body.{unknown[0]}: unknown key; allowed: {', '.join(BODY_KEYS)}"
        )
    ranges = {
        "cg_behind_front_axle_m": (0.1 * wheelbase_m, 0.9 * wheelbase_m),
        "seat_ahead_of_cg_m": (-wheelbase_m, wheelbase_m),
        "seat_left_of_cg_m": (-0.5 * track_width_m, 0.5 * track_width_m),
    }
    values = {
        key: _number(
            section,
            key,
            allowed if allowed is not None else ranges[key],
            unit,
            "vehicle.body",
            0.0 if key.startswith("seat_") else None,
        )
        for key, (allowed, unit) in BODY_KEYS.items()
    }
    return BodyParameters(
        values["mass_kg"],
        values["pitch_inertia_kg_m2"],
        values["roll_inertia_kg_m2"],
        wheelbase_m,
        values["cg_behind_front_axle_m"],
        track_width_m,
        values["seat_ahead_of_cg_m"],
        values["seat_left_of_cg_m"],
    )


@dataclass(frozen=True)
class VehicleFile:
    """A vehicle file as read: where it is, its ``vehicle:`` section, and its corner config's
    values, read once (a study's worker builds the vehicle from these, without the files)."""

    where: str
    section: dict[str, Any]
    corner_values: dict[str, Any]
    corner_source: str


def read_vehicle_file(path: Path | None) -> VehicleFile:
    """The vehicle file at ``path`` (default: the shipped one) and its corner config, read.

    Raises:
        ConfigError: a file that cannot be read, is not YAML or is not a vehicle file.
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
    unknown = set(section) - set(VEHICLE_FIELDS)
    if unknown:
        raise ConfigError(
            f"vehicle.{sorted(unknown)[0]}: unknown key; allowed: {', '.join(VEHICLE_FIELDS)}"
        )
    base = _corner_config_path(where, section.get("corner_config", "default.yaml"))
    try:
        corner_values = load_params_file(base)
    except ConfigError as error:
        raise ConfigError(f"vehicle.corner_config: {error}") from None
    return VehicleFile(str(where), section, corner_values, str(base))


def load_vehicle(
    path: Path | None, overrides: list[str], duration_s: float | None = None
) -> Vehicle:
    """The vehicle of ``path`` (default: the shipped one), with ``overrides`` (``KEY=VALUE``)
    applied to every corner.

    Raises:
        ConfigError: a file or value that cannot be used (the message says what is allowed).
    """
    return build_vehicle(read_vehicle_file(path), overrides, duration_s)


def build_vehicle(
    document: VehicleFile, overrides: list[str], duration_s: float | None = None
) -> Vehicle:
    """The vehicle of a vehicle file read (:func:`read_vehicle_file`), with ``overrides``
    (``KEY=VALUE``) applied to every corner.

    Raises:
        ConfigError: a value that cannot be used (the message says what is allowed).
    """
    section = document.section
    wheelbase = _number(section, "wheelbase_m", WHEELBASE_RANGE_M)
    track = _number(section, "track_width_m", TRACK_WIDTH_RANGE_M)
    body = _body(section["body"], wheelbase, track) if "body" in section else None
    storage_bus = section.get("storage_bus", STORAGE_BUSES[0])
    if storage_bus not in STORAGE_BUSES:
        raise ConfigError(
            f"vehicle.storage_bus: {storage_bus!r}; allowed: {', '.join(STORAGE_BUSES)}"
        )
    shared_bus = storage_bus == "shared"
    if shared_bus and body is None:
        raise ConfigError(
            "vehicle.storage_bus: 'shared' ties the corners together through the bus; give the"
            " vehicle a body (vehicle.body) or one bus per corner"
        )
    corners = section.get("corners")
    if not isinstance(corners, dict) or set(corners) != set(CORNERS):
        named = sorted(corners) if isinstance(corners, dict) else corners
        raise ConfigError(
            f"vehicle.corners: {named!r}; give each of {', '.join(CORNERS)} once (its"
            " overrides, or {})"
        )
    resolved = {
        name: _corner(
            name,
            corners[name],
            document,
            overrides,
            duration_s,
            (wheelbase, track),
            body,
            shared_bus,
        )
        for name in CORNERS
    }
    road = resolved[CORNERS[0]]
    if road["road_profile.profile"] != "iso8608":
        raise ConfigError(
            f"road_profile.profile: {road['road_profile.profile']!r}; a vehicle drives an"
            " iso8608 road (its two tracks)"
        )
    return Vehicle(wheelbase, track, resolved, body, shared_bus)


def _corner(
    name: str,
    own: Any,
    document: VehicleFile,
    overrides: list[str],
    duration_s: float | None,
    axles_m: tuple[float, float],
    body: Any,
    shared_bus: bool,
) -> Config:
    """One corner's config: the corner config, the run's overrides, the corner's own (no road
    keys, no bus keys on a shared bus, no body mass with a body) and its wheel's place."""
    own = own or {}
    if not isinstance(own, dict):
        raise ConfigError(f"vehicle.corners.{name}: give a mapping of KEY: VALUE overrides")
    road_keys = sorted(key for key in own if str(key).startswith("road_profile."))
    if road_keys:
        raise ConfigError(
            f"vehicle.corners.{name}.{road_keys[0]}: the road is the vehicle's; set it in"
            " the corner config or with --set for every corner"
        )
    bus_keys = sorted(key for key in own if str(key).startswith("rectifier_supercap."))
    if shared_bus and bus_keys:
        raise ConfigError(
            f"vehicle.corners.{name}.{bus_keys[0]}: the shared bus is the corner config's;"
            " set it there or with --set"
        )
    if body is not None and "quarter_car.body_mass_kg" in own:
        raise ConfigError(
            f"vehicle.corners.{name}.quarter_car.body_mass_kg: with a body, each corner"
            " carries its share of vehicle.body.mass_kg; move the centre of mass"
            " (cg_behind_front_axle_m) instead"
        )
    corner_overrides = [override_text(key, value) for key, value in own.items()]
    if body is not None:
        share = float(body.static_share_kg[CORNERS.index(name)])
        corner_overrides.append(f"quarter_car.body_mass_kg={share!r}")
    wheelbase, track = axles_m
    wheel = [
        f"road_profile.wheel={name}",
        f"road_profile.wheelbase_m={wheelbase!r}",
        f"road_profile.track_width_m={track!r}",
    ]
    try:
        return resolve_values(
            document.corner_values,
            document.corner_source,
            [*overrides, *corner_overrides, *wheel],
            duration_s,
        )
    except ConfigError as error:
        raise ConfigError(f"vehicle.corners.{name}: {error}") from None


def override_text(key: str, value: Any) -> str:
    """``KEY=VALUE`` of a typed value, as ``--set`` takes it (its YAML, which gives a float back
    to the last digit)."""
    text = yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()
    return f"{key}={text}"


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
    """Every corner on its wheel's road, and the vehicle's metrics (:func:`vehicle_metrics`):
    each corner a quarter car of its own, or, with a body, the full car (:func:`simulate_full_car`).
    """
    if vehicle.body is not None:
        return simulate_full_car(vehicle)
    runs = {name: simulate(vehicle.corners[name], keep_trace=False) for name in CORNERS}
    return VehicleResult(runs, vehicle_metrics({name: run.metrics for name, run in runs.items()}))


class _FullCarRun:
    """The full car and its corners' chains as ``simulate_full_car`` steps them: the blocks,
    the tables of one block of steps per corner, and the body's accelerations."""

    def __init__(self, vehicle: Vehicle) -> None:
        assert vehicle.body is not None
        self.configs = [vehicle.corners[name] for name in CORNERS]
        first = self.configs[0]
        self.dt = period_s(first)
        self.steps = step_count(first)
        self.with_chain = np.array([config.has_energy_chain for config in self.configs])
        self.roads = [build_road(config) for config in self.configs]
        self.samples = np.array([road.step() for road in self.roads])
        self.upcoming = np.zeros_like(self.samples)
        self.plant = FullCar(
            vehicle.body,
            [quarter_car_parameters(config) for config in self.configs],
            [end_stops(config) for config in self.configs],
            self.dt,
            self.samples[:, 2].copy(),
        )
        self.shared = build_rectifier_supercap(first) if vehicle.shared_bus else None
        self.chains = [
            (
                build_controller(config),
                build_linkage_generator(config),
                build_rectifier_supercap(config) if self.shared is None else self.shared,
            )
            for config in self.configs
        ]
        self.accumulators = [MetricsAccumulator(config) for config in self.configs]
        self.ride = BodyRide(vehicle.body, float(first["sim.rate_hz"]))
        width = len(PLANT_COLUMNS) + len(ENERGY_COLUMNS)
        self.tables = np.zeros((len(CORNERS), BLOCK_STEPS, width))
        self.body_accel = np.zeros((BLOCK_STEPS, 3))
        self.records = np.zeros((len(CORNERS), 4))
        self.harvest = np.zeros(OUTPUT_SLOTS)
        self.bus = np.zeros(8)
        self.forces = np.zeros(len(CORNERS))
        self.works = np.zeros(len(CORNERS))
        self.states = np.zeros((len(CORNERS), 9))
        self.pipelined = first["sim.exchange"] == Exchange.PIPELINED and bool(self.with_chain.any())
        self.carried = np.zeros((len(CORNERS), EXCHANGE_SLOTS))
        """Each corner's row of what the pipelined exchange carries (``model.chain``'s ``X_``)."""
        self.sensitivity = np.zeros((len(CORNERS), len(CORNERS), 9))
        """Corner ``i``'s predicted state per newton of corner ``j``'s force (pipelined)."""

    def run_block(self, count: int, done: int) -> None:
        """The block's ``count`` steps (the run's ``done`` to ``done + count``) in
        ``model.full_car_chain``'s compiled loop."""
        for road in self.roads:
            road.reserve(count)
        plant = self.plant
        storage = self.shared if self.shared is not None else self.chains[0][2]
        index, ended = run_full_car_steps(
            0,
            count,
            self.samples,
            self.upcoming,
            tuple((road.state, road.kernel_arrays) for road in self.roads),
            plant.kernel_state,
            self.with_chain,
            tuple(chain_arrays(*chain) for chain in self.chains),
            self.shared is not None,
            (storage.state, storage.kernel_params),
            self.states,
            self.forces,
            self.works,
            self.harvest,
            self.bus,
            self.records,
            self.tables,
            self.body_accel,
            self.dt,
            self.pipelined,
            self.carried,
            self.sensitivity,
        )
        if ended == DIVERGED:
            corner = next(
                corner
                for corner in range(len(CORNERS))
                if not math.isfinite(float(np.sum(self.tables[corner][index])))
            )
            raise DivergenceError(
                f"step {done + index}: the {CORNERS[corner]} corner's state is no longer"
                " finite; the run diverged"
            )

    def add_block(self, count: int) -> None:
        """The first ``count`` rows of the tables into each corner's metrics and the body's."""
        for corner, config in enumerate(self.configs):
            columns = trace_columns(config)
            block = self.tables[corner][:count]
            self.accumulators[corner].add_trace(
                {name: block[:, column] for column, name in enumerate(columns)}
            )
        self.ride.add(self.body_accel[:count])

    def metrics(self) -> dict[str, Any]:
        """Each corner's metrics, the vehicle's totals, the shared bus's audit, the body's ride."""
        plant, shared, steps = self.plant, self.shared, self.steps
        corner_metrics: dict[str, dict[str, Any]] = {}
        for corner, name in enumerate(CORNERS):
            _, linkage_generator, storage = self.chains[corner]
            audit = (
                None
                if shared is not None
                else energy_audit(
                    float(self.records[corner][MECHANICAL_INPUT_J]),
                    linkage_generator.ledger,
                    storage.ledger,
                    steps,
                    storage.capacitor_voltage_v,
                    float(plant.end_stop_j[corner]),
                )
                if self.with_chain[corner]
                else None
            )
            corner_metrics[name] = self.accumulators[corner].metrics(
                audit, float(plant.air_time_s[corner]), float(plant.end_stop_time_s[corner])
            )
        metrics = vehicle_metrics(corner_metrics)
        if shared is not None:
            ledgers = [self.chains[corner][1].ledger for corner in range(len(CORNERS))]
            vehicle_audit = shared_bus_audit(
                [float(record[MECHANICAL_INPUT_J]) for record in self.records],
                [linkage_generator_terms(ledger) for ledger in ledgers],
                [float(value) for value in plant.end_stop_j],
                rectifier_supercap_terms(shared.ledger),
                steps,
                sum(ledger.engaged_steps for ledger in ledgers),
                sum(ledger.end_stop_steps for ledger in ledgers),
                max(ledger.peak_dc_current_a for ledger in ledgers),
                shared.capacitor_voltage_v,
            )
            metrics["vehicle.energy_balance_error"] = vehicle_audit.relative_error
        metrics.update(self.ride.metrics())
        return metrics


def simulate_full_car(vehicle: Vehicle) -> VehicleResult:
    """The full car (``model.full_car``) with each corner's energy chain, in the graph's exchange
    order (``simulation``): the roads' samples now and one step ahead, the plant's corners
    observed, each corner's chain (``model.chain.corner_chain_step``, the quarter car's own
    composition) turning its corner's state into its force, the plant advanced under the four
    forces. Returns each corner's metrics, as ``simulate`` computes them from the corner's signals
    and ledgers, the vehicle's totals, and the body's ride (``BODY_METRICS``)."""
    run = _FullCarRun(vehicle)
    done = 0
    with compile_lock():
        while done < run.steps:
            count = min(BLOCK_STEPS, run.steps - done)
            run.run_block(count, done)
            run.add_block(count)
            done += count
    return VehicleResult({}, run.metrics())


def vehicle_metrics(corner_metrics: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """A vehicle's metrics from its corners' (``simulate``'s, a graph's or a bag's): per corner
    (``CORNER_METRICS``, as ``front_left.harvested_energy_j``) and in total (``TOTALS``, as
    ``vehicle.harvested_energy_j``), and the whole vehicle's energy audit: the corners' residuals
    over the energy their linkages and stops took (``vehicle.energy_balance_error``)."""
    metrics: dict[str, Any] = {}
    flats = [flat_metrics(corner_metrics[name]) for name in CORNERS]
    for name, flat in zip(CORNERS, flats, strict=True):
        for key in CORNER_METRICS:
            if key in flat:
                metrics[f"{name}.{key}"] = flat[key]
    for key in TOTALS:
        values = [metrics.get(f"{name}.{key}") for name in CORNERS]
        if all(isinstance(value, float) and math.isfinite(value) for value in values):
            metrics[f"vehicle.{key}"] = float(sum(values))  # type: ignore[arg-type]
    if all("energy_audit_j.residual_j" in flat for flat in flats):
        residual = sum(abs(flat["energy_audit_j.residual_j"]) for flat in flats)
        moved = sum(abs(flat["mechanical_energy_j"]) for flat in flats)
        metrics["vehicle.energy_balance_error"] = residual / moved if moved > 0.0 else 0.0
    return metrics
