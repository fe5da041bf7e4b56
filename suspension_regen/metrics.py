"""Run metrics computed from the time series of a run (offline, graph or recording).

Every figure is a statistic of the recorded signals, one sample per exchange step,
plus references from theory where theory exists.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from suspension_regen.blocks import quarter_car_parameters, road_segments
from suspension_regen.config import Config
from suspension_regen.model import iso8608
from suspension_regen.model.energy import EnergyAudit
from suspension_regen.model.kinds import RANDOM_PROFILES, ControllerMode, RoadProfile
from suspension_regen.model.theory import damper_power_ceiling_w


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def uniform_profile(trace: Mapping[str, np.ndarray]) -> tuple[np.ndarray, float] | None:
    """The road driven, resampled to equal distances (heights, spacing); ``None`` if the car did not
    move on.
    """
    distance, height = trace["distance_m"], trace["height_m"]
    steps = np.diff(distance)
    if steps.size == 0 or np.min(steps) <= 0.0:
        return None
    spacing = float(np.min(steps))
    uniform = np.arange(distance[0], distance[-1], spacing)
    return np.interp(uniform, distance, height), spacing


def _roughness_estimate_m3(trace: Mapping[str, np.ndarray]) -> float | None:
    """Gq(n0) of the road actually driven, from heights resampled to equal distances."""
    profile = uniform_profile(trace)
    if profile is None:
        return None
    try:
        return iso8608.estimate_roughness_m3(*profile)
    except ValueError:
        return None


def _damper_power_ceiling_w(trace: Mapping[str, np.ndarray], config: Config) -> float:
    """Time average of ``pi^2 k_t Gq(n0) n0^2 v`` over the segments driven."""
    segments = road_segments(config)
    ends = np.cumsum([segment.length_m for segment in segments[:-1]])
    index = np.searchsorted(ends, trace["distance_m"], side="right")
    roughness = np.array([segment.roughness_m3 for segment in segments])[index]
    kt = config["quarter_car.tire_stiffness_n_per_m"]
    return float(np.mean(damper_power_ceiling_w(kt, roughness, trace["speed_mps"])))


def energy_flow_metrics(trace: Mapping[str, np.ndarray], duration_s: float) -> dict[str, Any]:
    """Harvesting figures of a run with the energy chain that its published signals give."""
    rate_hz = trace["time_s"].size / duration_s
    bus_power = trace["bus_power_w"]
    harvested = float(np.sum(np.maximum(bus_power, 0.0))) / rate_hz
    actuation = float(np.sum(np.maximum(-bus_power, 0.0))) / rate_hz
    return {
        "mean_harvested_power_w": harvested / duration_s,
        "harvested_energy_j": harvested,
        "actuation_energy_j": actuation,
        "net_energy_j": harvested - actuation,
        "peak_voltage_v": float(np.max(trace["bus_voltage_v"])),
        "peak_power_w": float(np.max(bus_power)),
        "peak_actuation_power_w": float(np.max(-bus_power, initial=0.0)),
        "rms_commanded_force_n": _rms(trace["commanded_force_n"]),
        "rms_linkage_force_n": _rms(trace["linkage_force_n"]),
        "motoring_fraction": float(np.mean(bus_power < 0.0)),
    }


def audit_metrics(audit: EnergyAudit) -> dict[str, Any]:
    """The figures only the blocks' energy ledgers give: the audit, counters and final states."""
    return {
        "mechanical_energy_j": audit.mechanical_input_j,
        "peak_current_a": audit.peak_dc_current_a,
        "storage_final_voltage_v": audit.final_capacitor_voltage_v,
        "linkage_end_stop_fraction": audit.end_stop_steps / audit.steps,
        "clutch_engaged_fraction": audit.engaged_steps / audit.steps,
        "energy_balance_error": audit.relative_error,
        "energy_audit_j": {**audit.terms_j, "residual_j": audit.residual_j},
    }


def compute_metrics(
    trace: Mapping[str, np.ndarray], config: Config, audit: EnergyAudit | None = None
) -> dict[str, Any]:
    """Metrics of a run, keyed with their units; the energy chain's too when it ran (the audit's
    when its ledgers are given).
    """
    params = quarter_car_parameters(config)
    profile = config["road_profile.profile"]
    relative_velocity = trace["body_velocity_mps"] - trace["wheel_velocity_mps"]
    static_load = params.static_tire_load_n
    random_road = profile in RANDOM_PROFILES
    if profile == RoadProfile.ISO8608:
        grade: str | None = config["road_profile.grade"]
    elif profile == RoadProfile.VARIABLE:
        grade = ",".join(config["road_profile.segment_grades"])
    else:
        grade = None
    roughness = _roughness_estimate_m3(trace) if profile == RoadProfile.ISO8608 else None
    rate_hz = config["sim.rate_hz"]
    metrics = {
        "profile": profile,
        "grade": grade,
        "seed": config["road_profile.seed"] if random_road else None,
        "mode": config["active_controller.mode"],
        "rate_hz": rate_hz,
        "steps": int(trace["time_s"].size),
        "duration_s": trace["time_s"].size / rate_hz,
        "distance_m": float(trace["distance_m"][-1] + trace["speed_mps"][-1] / rate_hz),
        "speed_kmh": float(np.mean(trace["speed_mps"]) * 3.6),
        "rms_body_accel_mps2": _rms(trace["body_accel_mps2"]),
        "rms_wheel_accel_mps2": _rms(trace["wheel_accel_mps2"]),
        "rms_suspension_travel_m": _rms(trace["suspension_travel_m"]),
        "max_abs_suspension_travel_m": float(np.max(np.abs(trace["suspension_travel_m"]))),
        "rms_tire_deflection_m": _rms(trace["tire_deflection_m"]),
        "rms_dynamic_tire_load_n": _rms(trace["dynamic_tire_load_n"]),
        "rms_relative_dynamic_tire_load": _rms(trace["dynamic_tire_load_n"]) / static_load,
        "wheel_lift_off_fraction": float(np.mean(trace["dynamic_tire_load_n"] < -static_load)),
        "mean_damper_power_w": float(np.mean(params.damping_n_s_per_m * relative_velocity**2)),
        "damper_power_ceiling_w": _damper_power_ceiling_w(trace, config) if random_road else None,
        "road_roughness_estimate_m3": roughness,
        "road_grade_estimate": (
            iso8608.classify(roughness)
            if roughness is not None and math.isfinite(roughness)
            else None
        ),
    }
    if config["active_controller.mode"] != ControllerMode.PASSIVE:
        metrics.update(energy_flow_metrics(trace, metrics["duration_s"]))
    if audit is not None:
        metrics.update(audit_metrics(audit))
    return metrics
