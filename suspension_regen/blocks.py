"""Blocks built from a run configuration: the one place that maps keys to model objects.

The offline runner and the ROS nodes both build their blocks here, so the same
config gives the same physics in either.
"""

from __future__ import annotations

from suspension_regen.config import Config
from suspension_regen.model import iso8608
from suspension_regen.model.quarter_car import QuarterCarParameters
from suspension_regen.model.road import EventRoad, RandomRoad, Road, RoadSegment, SineRoad, SweepRoad

KMH_TO_MPS = 1.0 / 3.6


def period_s(config: Config) -> float:
    """Exchange period of the run."""
    return 1.0 / config["sim.rate_hz"]


def step_count(config: Config) -> int:
    """Number of exchange steps in ``sim.duration_s``."""
    return max(1, round(config["sim.duration_s"] * config["sim.rate_hz"]))


def road_segments(config: Config) -> list[RoadSegment]:
    """The random road's segments: one endless segment for `iso8608`, the listed ones for `variable`."""
    if config["road_profile.profile"] == "iso8608":
        roughness = iso8608.grade(config["road_profile.grade"]).nominal_m3
        return [RoadSegment(roughness, float("inf"), config["road_profile.speed_kmh"] * KMH_TO_MPS)]
    return [
        RoadSegment(iso8608.grade(letter).nominal_m3, length, speed * KMH_TO_MPS)
        for letter, length, speed in zip(
            config["road_profile.segment_grades"],
            config["road_profile.segment_lengths_m"],
            config["road_profile.segment_speeds_kmh"],
        )
    ]


def build_road(config: Config) -> Road:
    """The road block named by ``road_profile.profile``."""
    profile = config["road_profile.profile"]
    dt = period_s(config)
    speed_mps = config["road_profile.speed_kmh"] * KMH_TO_MPS
    if profile in ("iso8608", "variable"):
        return RandomRoad(road_segments(config), config["road_profile.cutoff_spatial_frequency_per_m"], config["road_profile.seed"], dt)
    if profile == "sine":
        return SineRoad(config["road_profile.sine_amplitude_m"], config["road_profile.sine_frequency_hz"], speed_mps, dt)
    if profile == "sweep":
        return SweepRoad(
            config["road_profile.sine_amplitude_m"],
            config["road_profile.sweep_start_frequency_hz"],
            config["road_profile.sweep_end_frequency_hz"],
            config["sim.duration_s"],
            speed_mps,
            dt,
        )
    sign = 1.0 if profile == "bump" else -1.0
    return EventRoad(
        sign * config["road_profile.event_height_m"],
        config["road_profile.event_length_m"],
        config["road_profile.event_position_m"],
        speed_mps,
        dt,
    )


def quarter_car_parameters(config: Config) -> QuarterCarParameters:
    """Plant parameters from the ``quarter_car.*`` keys."""
    return QuarterCarParameters(
        body_mass_kg=config["quarter_car.body_mass_kg"],
        wheel_mass_kg=config["quarter_car.wheel_mass_kg"],
        spring_stiffness_n_per_m=config["quarter_car.spring_stiffness_n_per_m"],
        damping_n_s_per_m=config["quarter_car.damping_n_s_per_m"],
        tire_stiffness_n_per_m=config["quarter_car.tire_stiffness_n_per_m"],
    )
