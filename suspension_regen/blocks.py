"""Blocks built from a run configuration: the one place that maps keys to model objects.

The offline runner and the ROS nodes both build their blocks here, so the same
config gives the same physics in either.
"""

from __future__ import annotations

import contextlib
import dataclasses
import itertools
import math
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

from suspension_regen.config import Config
from suspension_regen.model import iso8608
from suspension_regen.model.controller import Controller, ControllerSettings
from suspension_regen.model.kinds import (
    CORNERS,
    RANDOM_PROFILES,
    RoadProfile,
    TorsionModel,
)
from suspension_regen.model.linkage import (
    LinkageGeometry,
    LinkageInstallation,
    hollow_shaft_torsional_stiffness_n_m_per_rad,
)
from suspension_regen.model.quarter_car import EndStops, QuarterCar, QuarterCarParameters
from suspension_regen.model.rectifier_supercap import RectifierSupercap, RectifierSupercapParameters
from suspension_regen.model.road import (
    GRID_SPACING_M,
    EventRoad,
    RandomRoad,
    RecordedRoad,
    Road,
    RoadSegment,
    SineRoad,
    SweepRoad,
)

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

    from suspension_regen.model.chain import ChainArrays
    from suspension_regen.model.generator import GeneratorParameters
    from suspension_regen.model.inverter import InverterParameters
    from suspension_regen.model.linkage_generator import LinkageGenerator

KMH_TO_MPS = 1.0 / 3.6

Parameters = TypeVar("Parameters", bound="DataclassInstance")


def _from_keys(config: Config, kind: type[Parameters], prefix: str, **given: Any) -> Parameters:
    """A block's parameter dataclass: each field not ``given`` is the config key ``prefix + field``
    (the schema names its keys after the fields they fill, units included); a field with no key
    keeps its default.
    """
    keys = {field.name: prefix + field.name for field in dataclasses.fields(kind)}
    found = {name: config[key] for name, key in keys.items() if key in config.values}
    return kind(**{**found, **given})


def period_s(config: Config) -> float:
    """Exchange period of the run."""
    return 1.0 / float(config["sim.rate_hz"])


def step_count(config: Config) -> int:
    """Number of exchange steps in ``sim.duration_s``."""
    return max(1, round(float(config["sim.duration_s"]) * float(config["sim.rate_hz"])))


def road_segments(config: Config) -> list[RoadSegment]:
    """The random road's segments: one endless segment for `iso8608`, the listed ones for
    `variable`.
    """
    if config["road_profile.profile"] == RoadProfile.ISO8608:
        roughness = iso8608.grade(config["road_profile.grade"]).nominal_m3
        return [RoadSegment(roughness, float("inf"), config["road_profile.speed_kmh"] * KMH_TO_MPS)]
    return [
        RoadSegment(iso8608.grade(letter).nominal_m3, length, speed * KMH_TO_MPS)
        for letter, length, speed in zip(
            config["road_profile.segment_grades"],
            config["road_profile.segment_lengths_m"],
            config["road_profile.segment_speeds_kmh"],
            strict=True,
        )
    ]


def build_road(config: Config) -> Road:
    """The road block named by ``road_profile.profile``."""
    profile = config["road_profile.profile"]
    dt = period_s(config)
    speed_mps = config["road_profile.speed_kmh"] * KMH_TO_MPS
    if profile == RoadProfile.RECORDED:
        return recorded_road(config)
    if profile == RoadProfile.ISO8608 and config["road_profile.wheel"]:
        return wheel_road(config)
    if profile in RANDOM_PROFILES:
        return RandomRoad(
            road_segments(config),
            config["road_profile.cutoff_spatial_frequency_per_m"],
            config["road_profile.seed"],
            dt,
            config["road_profile.contact_length_m"],
        )
    if profile == RoadProfile.SINE:
        return SineRoad(
            config["road_profile.sine_amplitude_m"],
            config["road_profile.sine_frequency_hz"],
            speed_mps,
            dt,
        )
    if profile == RoadProfile.SWEEP:
        return SweepRoad(
            config["road_profile.sine_amplitude_m"],
            config["road_profile.sweep_start_frequency_hz"],
            config["road_profile.sweep_end_frequency_hz"],
            config["sim.duration_s"],
            speed_mps,
            dt,
        )
    sign = 1.0 if profile == RoadProfile.BUMP else -1.0
    return EventRoad(
        sign * config["road_profile.event_height_m"],
        config["road_profile.event_length_m"],
        config["road_profile.event_position_m"],
        speed_mps,
        dt,
    )


def wheel_road(config: Config) -> RecordedRoad:
    """The road under ``road_profile.wheel`` of a car on a two-track ``iso8608`` road: one
    sample per exchange step and the step ahead. Every wheel's node builds the whole road from
    the same keys and seed, and reads its own track at its own distance (``model.two_track``).
    """
    from suspension_regen.model.two_track import corner_heights_m, two_track_road

    speed_mps = config["road_profile.speed_kmh"] * KMH_TO_MPS
    dt = period_s(config)
    wheelbase_m = config["road_profile.wheelbase_m"]
    distance_m = speed_mps * dt * np.arange(step_count(config) + 2)
    road = two_track_road(
        iso8608.grade(config["road_profile.grade"]).nominal_m3,
        config["road_profile.cutoff_spatial_frequency_per_m"],
        config["road_profile.track_width_m"],
        max(float(distance_m[-1]), GRID_SPACING_M) + GRID_SPACING_M,
        config["road_profile.seed"],
        spacing_m=GRID_SPACING_M,
        behind_m=wheelbase_m + GRID_SPACING_M,
        contact_length_m=config["road_profile.contact_length_m"],
    )
    wheel = CORNERS.index(config["road_profile.wheel"])
    heights = corner_heights_m(road, distance_m, wheelbase_m)[wheel]
    return RecordedRoad(distance_m.tolist(), heights.tolist(), dt)


def recorded_road(config: Config) -> RecordedRoad:
    """The road of ``road_profile.recorded_bag``, checked to fit this run's rate and length."""
    from pathlib import Path

    from suspension_regen.errors import BagError, ConfigError
    from suspension_regen.recording.road import read_recorded_road

    where = Path(config["road_profile.recorded_bag"])
    try:
        distances, heights, stamps = read_recorded_road(where)
    except BagError as error:
        raise ConfigError(f"road_profile.recorded_bag: {error}") from None
    needed = step_count(config) + 1
    if not all(map(math.isfinite, distances + heights)):
        raise ConfigError(
            f"road_profile.recorded_bag: {str(where)!r}: the recorded road holds heights or"
            " distances that are not finite numbers (the recording is damaged)"
        )
    if len(heights) < 2:
        raise ConfigError(
            f"road_profile.recorded_bag: {str(where)!r} has no road/profile to replay"
        )
    steps_ns = [later - earlier for earlier, later in itertools.pairwise(stamps)]
    typical_ns = sorted(steps_ns)[len(steps_ns) // 2]
    if typical_ns <= 0 or any(abs(step - typical_ns) > 1e-6 * typical_ns for step in steps_ns):
        raise ConfigError(
            f"road_profile.recorded_bag: {str(where)!r}: the road's time stamps are not evenly"
            " spaced, one sample per step (the recording is damaged); it cannot be replayed"
        )
    recorded_rate = 1.0e9 / typical_ns
    if abs(recorded_rate / config["sim.rate_hz"] - 1.0) > 1e-6:
        raise ConfigError(
            f"road_profile.recorded_bag: the road was recorded at {recorded_rate:g} Hz; set"
            f" sim.rate_hz to it (now {config['sim.rate_hz']:g})"
        )
    if len(heights) < needed:
        raise ConfigError(
            "road_profile.recorded_bag: the recorded road covers"
            f" {(len(heights) - 1) / recorded_rate:g} s; sim.duration_s"
            f" {config['sim.duration_s']:g} s is longer"
        )
    return RecordedRoad(distances, heights, period_s(config))


def quarter_car_parameters(config: Config) -> QuarterCarParameters:
    """Plant parameters from the ``quarter_car.*`` keys.

    The strut's viscous damping is the conventional damper in `passive` mode and
    the parasitic damping left beside the linkage in every other mode.
    """
    damping_key = (
        "quarter_car.damping_n_s_per_m"
        if not config.has_energy_chain
        else "quarter_car.parasitic_damping_n_s_per_m"
    )
    return _from_keys(
        config, QuarterCarParameters, "quarter_car.", damping_n_s_per_m=config[damping_key]
    )


def linkage_installation(config: Config) -> LinkageInstallation:
    """The three-bar linkage and how it sits in the suspension."""
    return _from_keys(
        config,
        LinkageInstallation,
        "linkage_generator.",
        geometry=_from_keys(config, LinkageGeometry, "linkage_generator."),
        operating_angle_rad=math.radians(config["linkage_generator.operating_angle_deg"]),
        min_angle_rad=math.radians(config["linkage_generator.min_angle_deg"]),
        max_angle_rad=math.radians(config["linkage_generator.max_angle_deg"]),
    )


END_STOP_KEYS: tuple[str, ...] = tuple(
    "linkage_generator." + name
    for name in (
        "rod_length_m",
        "anchor_radius_m",
        "rod_diameter_m",
        "operating_angle_deg",
        "min_angle_deg",
        "max_angle_deg",
        "stroke_ratio",
        "end_stop_stiffness_n_per_m",
        "end_stop_damping_n_s_per_m",
    )
)
"""The linkage's keys that place its end stops and their bump stops (the plant needs them)."""


def end_stops(config: Config) -> EndStops | None:
    """The bump stops beyond the linkage's end stops, which the plant integrates; none on the
    passive car, which has no linkage.
    """
    if not config.has_energy_chain:
        return None
    compression, extension = linkage_installation(config).travel_range_m
    return EndStops(
        compression,
        extension,
        config["linkage_generator.end_stop_stiffness_n_per_m"],
        config["linkage_generator.end_stop_damping_n_s_per_m"],
    )


def build_quarter_car(config: Config, initial_road_height_m: float) -> QuarterCar:
    """The quarter car with its end stops, at rest on the first road height."""
    return QuarterCar(
        quarter_car_parameters(config), period_s(config), initial_road_height_m, end_stops(config)
    )


def generator_parameters(config: Config) -> GeneratorParameters:
    """The PM machine, bridge diodes and electrical model."""
    from suspension_regen.model.generator import GeneratorParameters

    return _from_keys(
        config,
        GeneratorParameters,
        "linkage_generator.",
        firing_angle_rad=math.radians(config["linkage_generator.firing_angle_deg"]),
    )


def strut_mass_kg(config: Config) -> float:
    """Effective mass of the suspension's relative motion, ``m_b m_w / (m_b + m_w)``."""
    body = float(config["quarter_car.body_mass_kg"])
    wheel = float(config["quarter_car.wheel_mass_kg"])
    return body * wheel / (body + wheel)


def torsional_stiffness_n_m_per_rad(config: Config) -> float:
    """The linkage's torsional stiffness: infinite when rigid, else the paper's ``G I_p / l``."""
    if config["linkage_generator.torsion_model"] == TorsionModel.RIGID:
        return math.inf
    return hollow_shaft_torsional_stiffness_n_m_per_rad(
        config["linkage_generator.youngs_modulus_pa"],
        config["linkage_generator.poisson_ratio"],
        config["linkage_generator.torsion_outer_diameter_m"],
        config["linkage_generator.torsion_inner_diameter_m"],
        config["linkage_generator.rod_length_m"],
    )


def build_linkage_generator(config: Config, strut_mass: float | None = None) -> LinkageGenerator:
    """The linkage-generator block, driving a strut of ``strut_mass`` (the car's by default;
    ``inf``, a velocity source).

    The energy chain's compiled kernels load here, so only a process that runs it pays for them.
    """
    from suspension_regen.model.linkage_generator import DrivetrainParameters, LinkageGenerator

    drivetrain = _from_keys(
        config,
        DrivetrainParameters,
        "linkage_generator.",
        torsional_stiffness_n_m_per_rad=torsional_stiffness_n_m_per_rad(config),
        slip_torque_n_m=config["linkage_generator.slip_torque_n_m"] or math.inf,
    )
    mass = strut_mass_kg(config) if strut_mass is None else strut_mass
    return LinkageGenerator(
        linkage_installation(config),
        drivetrain,
        generator_parameters(config),
        period_s(config),
        mass,
        inverter_parameters(config),
    )


@contextlib.contextmanager
def compile_lock(*blocks: str) -> Iterator[None]:
    """One process at a time loads or compiles the kernels of each of ``blocks`` (node names;
    none: every block's, as ``simulate``'s loop links them all).

    numba's on-disk cache races when several processes write it at once (the node processes of
    graphs started together, a sweep's workers); the others wait here, then load what the first
    wrote. The blocks' kernels are disjoint, so the five nodes of a graph load theirs side by
    side. The locks are files in the temporary directory, which every user can write whatever
    the install (numba itself falls back to a cache directory under the user's home when the
    package's own directory is read-only); several are always taken in the same order.
    """
    import fcntl
    import os
    import tempfile
    from pathlib import Path

    from suspension_regen.config import NODE_NAMES

    names = sorted(blocks or NODE_NAMES)
    with contextlib.ExitStack() as held:
        for name in names:
            path = (
                Path(tempfile.gettempdir()) / f"suspension_regen-kernels-{name}-{os.getuid()}.lock"
            )
            handle = held.enter_context(open(path, "a"))
            fcntl.flock(handle, fcntl.LOCK_EX)
            held.callback(fcntl.flock, handle, fcntl.LOCK_UN)
        yield


def warm_up(config: Config, block: str) -> None:
    """Step a throwaway copy of ``block`` (a node name) once, so that its compiled step is loaded
    (from numba's cache, or compiled, one process at a time) before a run starts rather than in
    its first steps: numba compiles a step, and everything it calls, at its first call.
    """
    from suspension_regen.model.kinds import Drive
    from suspension_regen.model.quarter_car import QuarterCarState

    with compile_lock(block):
        if block == "road_profile":
            SineRoad(0.0, 1.0, 1.0, period_s(config)).step()  # every road has the same step
        elif block == "quarter_car":
            plant = build_quarter_car(config, 0.0)
            plant.observe(0.0)
            plant.advance(0.0, 0.0, 0.0)
        elif block == "active_controller":
            build_controller(config).step(
                QuarterCarState(*[0.0] * len(QuarterCarState._fields)), 0.0
            )
        elif block == "linkage_generator":
            build_linkage_generator(config).step(0.0, 0.05, 0.0, 40.0, 0.05, 0.0, Drive.OFF)
        elif block == "rectifier_supercap":
            build_rectifier_supercap(config).step(0.0, 0.0)
        elif block != "full_car":  # plain numpy: nothing to compile
            raise ValueError(f"no block {block!r}")


def inverter_parameters(config: Config) -> InverterParameters:
    """The inverter drive of the machine (idle, a diode bridge, unless a mode commands it)."""
    from suspension_regen.model.inverter import InverterParameters

    return _from_keys(config, InverterParameters, "linkage_generator.inverter_")


def controller_settings(config: Config) -> ControllerSettings:
    """Mode, gains and limits from the ``active_controller.*`` keys."""
    return _from_keys(config, ControllerSettings, "active_controller.")


def build_controller(config: Config) -> Controller:
    """The controller, its LQR designed on the plant this config builds."""
    return Controller(controller_settings(config), quarter_car_parameters(config), period_s(config))


def chain_arrays(
    controller: Controller, linkage_generator: LinkageGenerator, storage: RectifierSupercap
) -> ChainArrays:
    """A corner's energy chain as the compiled steps take it: the controller's state and
    parameters, the linkage-generator's (with its machine's currents, tally and parameters), the
    bus's; read afresh where a block may have replaced an array."""
    return (
        controller.state,
        controller.kernel_params,
        linkage_generator.state,
        linkage_generator.kernel_params,
        linkage_generator.generator.current_state,
        linkage_generator.ledger.electrical.values,
        linkage_generator.generator.kernel_params,
        storage.state,
        storage.kernel_params,
    )


def build_rectifier_supercap(config: Config) -> RectifierSupercap:
    """The rectifier-supercapacitor block's DC bus."""
    return RectifierSupercap(
        _from_keys(config, RectifierSupercapParameters, "rectifier_supercap."), period_s(config)
    )
