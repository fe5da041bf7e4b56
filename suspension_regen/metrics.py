"""Run metrics computed from the time series of a run (offline, graph or recording).

Every figure is a statistic of the recorded signals, one sample per exchange step,
plus references from theory where theory exists.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from suspension_regen.blocks import quarter_car_parameters, road_segments, step_count
from suspension_regen.config import Config
from suspension_regen.model import iso8608
from suspension_regen.model.arrays import FloatArray
from suspension_regen.model.comfort import WeightedRms
from suspension_regen.model.energy import EnergyAudit
from suspension_regen.model.full_car import BodyParameters
from suspension_regen.model.kinds import RANDOM_PROFILES, RoadProfile
from suspension_regen.model.theory import damper_power_ceiling_w


@dataclass(slots=True)
class Moments:
    """Count, sum, sum of squares and extremes of one signal, fed arrays of its values."""

    count: int = 0
    total: float = 0.0
    squares: float = 0.0
    largest: float = -math.inf
    smallest: float = math.inf

    def add_array(self, values: np.ndarray) -> None:
        if values.size == 0:
            return
        self.count += int(values.size)
        self.total += float(np.sum(values))
        self.squares += float(np.sum(np.square(values)))
        self.largest = max(self.largest, float(np.max(values)))
        self.smallest = min(self.smallest, float(np.min(values)))

    @property
    def mean(self) -> float:
        return self.total / self.count if self.count else math.nan

    @property
    def rms(self) -> float:
        return math.sqrt(self.squares / self.count) if self.count else math.nan


def uniform_profile(trace: Mapping[str, np.ndarray]) -> tuple[np.ndarray, float] | None:
    """The road driven, resampled to equal distances (heights, spacing); ``None`` if the car did not
    move on (for plots of a whole trace).
    """
    distance, height = trace["distance_m"], trace["height_m"]
    steps = np.diff(distance)
    if steps.size == 0 or np.min(steps) <= 0.0:
        return None
    spacing = float(np.min(steps))
    uniform = np.arange(distance[0], distance[-1], spacing)
    return np.interp(uniform, distance, height), spacing


class ProfileEstimate:
    """Gq(n0) of the road driven, its heights resampled on the fly to equal distances.

    The spacing is the first step's travel; Welch's segment is planned for the run's expected
    number of samples (``iso8608.welch_plan``). A road that stops, or is too short to resolve
    the band around n0, has no estimate.
    """

    def __init__(self, expected_samples: int) -> None:
        self.expected_samples = expected_samples
        self.welch: iso8608.StreamingWelch | None = None
        self.spacing_m = 0.0
        self.next_m = 0.0
        self.previous: tuple[float, float] | None = None
        self.usable = True
        self._grid: list[float] = []

    def add_arrays(self, distances_m: np.ndarray, heights_m: np.ndarray) -> None:
        """The road at consecutive steps: each point of the equal-distance grid (``spacing_m``
        apart, by repeated addition) that they pass is the straight line between the two samples
        around it.
        """
        if not self.usable or distances_m.size == 0:
            return
        if self.previous is None:
            self.previous = (float(distances_m[0]), float(heights_m[0]))
            self.next_m = self.previous[0]
            distances_m, heights_m = distances_m[1:], heights_m[1:]
            if distances_m.size == 0:
                return
        d0, h0 = self.previous
        if self.welch is None:
            self.spacing_m = float(distances_m[0]) - d0
            try:
                plan = iso8608.welch_plan(self.spacing_m, self.expected_samples)
            except ValueError:
                self.usable = False
                return
            self.welch = iso8608.StreamingWelch(plan)
        starts = np.concatenate(([d0], distances_m[:-1]))
        if not np.all(distances_m > starts):
            self.usable = False
            return
        last = float(distances_m[-1])
        count = max(0, math.ceil((last - self.next_m) / self.spacing_m)) + 2
        steps = np.full(count, self.spacing_m)
        steps[0] = self.next_m
        grid_m = np.cumsum(steps)
        passed = int(np.searchsorted(grid_m, last, side="left"))
        points = grid_m[:passed]
        after = np.searchsorted(distances_m, points, side="right")
        start_m = np.concatenate(([d0], distances_m))[after]
        start_h = np.concatenate(([h0], heights_m))[after]
        end_m, end_h = distances_m[after], heights_m[after]
        self._grid.extend(
            (start_h + (end_h - start_h) * (points - start_m) / (end_m - start_m)).tolist()
        )
        self.next_m = float(grid_m[passed])
        if len(self._grid) >= 4096:
            self.welch.feed(self._grid)
            self._grid.clear()
        self.previous = (last, float(heights_m[-1]))

    def roughness_m3(self) -> float | None:
        if not self.usable or self.welch is None:
            return None
        self.welch.feed(self._grid)
        self._grid.clear()
        try:
            return self.welch.roughness_m3()
        except ValueError:
            return None


class MetricsAccumulator:
    """The run metrics of a config, accumulated step by step in memory that does not grow.

    ``simulate`` feeds it whole arrays, the graph's monitor and ``evaluate`` one message at a time;
    both give the same metrics (to rounding).
    """

    def __init__(self, config: Config) -> None:
        self.config = config
        self.params = quarter_car_parameters(config)
        self.rate_hz = float(config["sim.rate_hz"])
        self.profile = config["road_profile.profile"]
        self.random_road = self.profile in RANDOM_PROFILES
        self.roughness_estimate = (
            ProfileEstimate(step_count(config)) if self.profile == RoadProfile.ISO8608 else None
        )
        if self.random_road:
            segments = road_segments(config)
            self._segment_ends = np.cumsum([segment.length_m for segment in segments[:-1]])
            self._segment_roughness = np.array([segment.roughness_m3 for segment in segments])
        self.steps = 0
        self.speed = Moments()
        self.ceiling_sum = 0.0
        self.last_distance_m = math.nan
        self.last_speed_mps = math.nan
        self.body_accel, self.wheel_accel = Moments(), Moments()
        self.weighted_body_accel = WeightedRms("W_k", self.rate_hz)
        self._last_velocities = np.empty((0, 2))
        self.travel, self.tire_deflection, self.tire_load = Moments(), Moments(), Moments()
        self.lift_off_steps = 0
        self.damper_power = Moments()
        self.bus_power, self.bus_voltage = Moments(), Moments()
        self.harvested_sum = self.actuation_sum = 0.0
        self.motoring_steps = 0
        self.commanded_force, self.linkage_force = Moments(), Moments()

    def _ceiling_weights(self, distances_m: np.ndarray) -> np.ndarray:
        index = np.searchsorted(self._segment_ends, distances_m, side="right")
        return np.asarray(self._segment_roughness[index])

    def add_road_arrays(
        self, distances_m: np.ndarray, heights_m: np.ndarray, speeds_mps: np.ndarray
    ) -> None:
        """The road at consecutive steps."""
        if distances_m.size == 0:
            return
        self.steps += int(distances_m.size)
        self.speed.add_array(speeds_mps)
        if self.random_road:
            self.ceiling_sum += float(np.sum(self._ceiling_weights(distances_m) * speeds_mps))
        if self.roughness_estimate is not None:
            self.roughness_estimate.add_arrays(distances_m, heights_m)
        self.last_distance_m = float(distances_m[-1])
        self.last_speed_mps = float(speeds_mps[-1])

    def add_plant(
        self,
        body_velocity_mps: np.ndarray,
        wheel_velocity_mps: np.ndarray,
        travel_m: np.ndarray,
        tire_deflection_m: np.ndarray,
        tire_load_n: np.ndarray,
    ) -> None:
        """The plant's outputs at consecutive steps.

        The accelerations judged are each step's mean, ``(v[k+1] - v[k]) f_s``, from the
        velocities at the steps' starts: the acceleration at a step's start is the one the
        last step's held force gives, half a step old, and with the rotor's inertia in that
        force its RMS was first order in the step (issue 29: the default car's RMS body
        acceleration on grade B at 40 km/h 0.2432, 0.2407 and 0.2387 m/s^2 at 1, 2 and 8 kHz;
        the step means' 0.2380, 0.2381 and 0.2381). A run of ``n`` steps gives ``n - 1``.
        """
        velocities = np.concatenate(
            (self._last_velocities, np.column_stack((body_velocity_mps, wheel_velocity_mps)))
        )
        self._last_velocities = velocities[-1:]
        means = np.diff(velocities, axis=0) * self.rate_hz
        body_accel_mps2 = np.ascontiguousarray(means[:, 0])
        self.body_accel.add_array(body_accel_mps2)
        self.weighted_body_accel.add_array(body_accel_mps2)
        self.wheel_accel.add_array(means[:, 1])
        relative_velocity_mps = body_velocity_mps - wheel_velocity_mps
        self.travel.add_array(travel_m)
        self.tire_deflection.add_array(tire_deflection_m)
        self.tire_load.add_array(tire_load_n)
        airborne = tire_load_n <= -self.params.static_tire_load_n * (1.0 - 1e-12)
        self.lift_off_steps += int(np.sum(airborne))
        self.damper_power.add_array(self.params.damping_n_s_per_m * relative_velocity_mps**2)

    def add_energy(
        self,
        bus_power_w: np.ndarray | None = None,
        bus_voltage_v: np.ndarray | None = None,
        commanded_force_n: np.ndarray | None = None,
        linkage_force_n: np.ndarray | None = None,
    ) -> None:
        """Any of the energy chain's signals at consecutive steps (each from its own topic)."""
        if bus_power_w is not None:
            self.bus_power.add_array(bus_power_w)
            self.harvested_sum += float(np.sum(np.maximum(bus_power_w, 0.0)))
            self.actuation_sum += float(np.sum(np.maximum(-bus_power_w, 0.0)))
            self.motoring_steps += int(np.sum(bus_power_w < 0.0))
        if bus_voltage_v is not None:
            self.bus_voltage.add_array(bus_voltage_v)
        if commanded_force_n is not None:
            self.commanded_force.add_array(commanded_force_n)
        if linkage_force_n is not None:
            self.linkage_force.add_array(linkage_force_n)

    def add_trace(self, trace: Mapping[str, np.ndarray]) -> None:
        """Every step of a whole trace (``simulate``'s columns)."""
        self.add_road_arrays(trace["distance_m"], trace["height_m"], trace["speed_mps"])
        self.add_plant(
            trace["body_velocity_mps"],
            trace["wheel_velocity_mps"],
            trace["suspension_travel_m"],
            trace["tire_deflection_m"],
            trace["dynamic_tire_load_n"],
        )
        if self.config.has_energy_chain:
            self.add_energy(
                trace["bus_power_w"],
                trace["bus_voltage_v"],
                trace["commanded_force_n"],
                trace["linkage_force_n"],
            )

    def energy_flow_metrics(self) -> dict[str, Any]:
        """Harvesting figures of a run with the energy chain that its published signals give."""
        duration_s = self.steps / self.rate_hz
        harvested = self.harvested_sum / self.rate_hz
        actuation = self.actuation_sum / self.rate_hz
        power = self.bus_power
        return {
            "mean_harvested_power_w": harvested / duration_s,
            "harvested_energy_j": harvested,
            "actuation_energy_j": actuation,
            "net_energy_j": harvested - actuation,
            "peak_voltage_v": self.bus_voltage.largest,
            "peak_power_w": power.largest,
            "peak_actuation_power_w": max(-power.smallest, 0.0),
            "rms_commanded_force_n": self.commanded_force.rms,
            "rms_linkage_force_n": self.linkage_force.rms,
            "motoring_fraction": self.motoring_steps / power.count if power.count else math.nan,
        }

    def metrics(
        self,
        audit: EnergyAudit | None = None,
        air_time_s: float | None = None,
        end_stop_time_s: float | None = None,
    ) -> dict[str, Any]:
        """Metrics of the run so far, keyed with their units; the energy chain's too when it ran
        (the audit's when its ledgers are given).

        With the audit, the RMS linkage force is the exact one, within each step too (a step that
        reaches or leaves an end stop holds two forces), and the harvested and actuation energies
        are the bus energies each current-loop period delivered and drew: the drive's own clock,
        not the exchange's, splits a power that changes sign inside a step. Without it (a
        recording whose nodes did not report) they are the published steps' figures.

        ``air_time_s``, ``end_stop_time_s``: the plant's exact time with the wheel in the air and
        the travel beyond an end stop; without them the fractions are those of the steps that
        began so.
        """
        config, params = self.config, self.params
        if self.profile == RoadProfile.ISO8608:
            grade: str | None = config["road_profile.grade"]
        elif self.profile == RoadProfile.VARIABLE:
            grade = ",".join(config["road_profile.segment_grades"])
        else:
            grade = None
        roughness = (
            self.roughness_estimate.roughness_m3() if self.roughness_estimate is not None else None
        )
        kt = config["quarter_car.tire_stiffness_n_per_m"]
        ceiling = (
            float(damper_power_ceiling_w(kt, 1.0, 1.0)) * self.ceiling_sum / self.steps
            if self.random_road
            else None
        )
        static_load = params.static_tire_load_n
        metrics: dict[str, Any] = {
            "profile": self.profile,
            "grade": grade,
            "seed": config["road_profile.seed"] if self.random_road else None,
            "mode": config["active_controller.mode"],
            "rate_hz": self.rate_hz,
            "steps": self.steps,
            "duration_s": self.steps / self.rate_hz,
            "distance_m": self.last_distance_m + self.last_speed_mps / self.rate_hz,
            "speed_kmh": self.speed.mean * 3.6,
            "rms_body_accel_mps2": self.body_accel.rms,
            "rms_weighted_body_accel_mps2": self.weighted_body_accel.rms,
            "rms_wheel_accel_mps2": self.wheel_accel.rms,
            "rms_suspension_travel_m": self.travel.rms,
            "max_abs_suspension_travel_m": max(self.travel.largest, -self.travel.smallest),
            "rms_tire_deflection_m": self.tire_deflection.rms,
            "rms_dynamic_tire_load_n": self.tire_load.rms,
            "rms_relative_dynamic_tire_load": self.tire_load.rms / static_load,
            "wheel_lift_off_fraction": (
                self.lift_off_steps / self.steps
                if air_time_s is None
                else air_time_s / (self.steps / self.rate_hz)
            ),
            "mean_damper_power_w": self.damper_power.mean,
            "damper_power_ceiling_w": ceiling,
            "road_roughness_estimate_m3": roughness,
            "road_grade_estimate": (
                iso8608.classify(roughness)
                if roughness is not None and math.isfinite(roughness)
                else None
            ),
        }
        if config.has_energy_chain:
            metrics.update(self.energy_flow_metrics())
        if audit is not None:
            metrics.update(audit_metrics(audit))
            metrics.update(_exact_figures(audit, self.steps / self.rate_hz, end_stop_time_s))
        return metrics


def _exact_figures(
    audit: EnergyAudit, duration_s: float, end_stop_time_s: float | None
) -> dict[str, float]:
    """The figures the ledgers give exactly where the steps' own only approximate them: the RMS
    linkage force within each step, the bus energies of each current-loop period, the time at
    the end stops (each where the ledgers hold it)."""
    figures: dict[str, float] = {}
    if math.isfinite(audit.linkage_force_square_n2_s):
        figures["rms_linkage_force_n"] = math.sqrt(audit.linkage_force_square_n2_s / duration_s)
    if math.isfinite(audit.bus_delivered_j) and math.isfinite(audit.bus_drawn_j):
        figures["harvested_energy_j"] = audit.bus_delivered_j
        figures["actuation_energy_j"] = audit.bus_drawn_j
        figures["net_energy_j"] = audit.bus_delivered_j - audit.bus_drawn_j
        figures["mean_harvested_power_w"] = audit.bus_delivered_j / duration_s
    if end_stop_time_s is not None:
        figures["linkage_end_stop_fraction"] = end_stop_time_s / duration_s
    return figures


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


def flat_metrics(metrics: Mapping[str, Any]) -> dict[str, Any]:
    """Metrics with nested tables (``energy_audit_j``) as ``outer.inner`` keys, as the CLI prints
    them and a sweep's results name their columns."""
    flat: dict[str, Any] = {}
    for key, value in metrics.items():
        if isinstance(value, Mapping):
            flat.update({f"{key}.{inner}": item for inner, item in value.items()})
        else:
            flat[key] = value
    return flat


BODY_METRICS = (
    "rms_heave_accel_mps2",
    "rms_pitch_accel_radps2",
    "rms_roll_accel_radps2",
    "rms_seat_accel_mps2",
    "rms_weighted_seat_accel_mps2",
    "rms_weighted_pitch_accel_radps2",
    "rms_weighted_roll_accel_radps2",
)
"""What a full car adds to a vehicle's metrics (as ``vehicle.rms_heave_accel_mps2``): the body's
RMS heave, pitch and roll accelerations, the vertical acceleration at the driver's seat plain and
ISO 2631-1 ``W_k``-weighted, and the pitch and roll accelerations ``W_e``-weighted."""


class BodyRide:
    """The body's accelerations accumulated step by step into ``BODY_METRICS``."""

    def __init__(self, body: BodyParameters, rate_hz: float) -> None:
        self.seat = np.array([1.0, body.seat_ahead_of_cg_m, body.seat_left_of_cg_m])
        self.squares = np.zeros(4)
        self.steps = 0
        self.weighted = (
            WeightedRms("W_k", rate_hz),
            WeightedRms("W_e", rate_hz),
            WeightedRms("W_e", rate_hz),
        )

    def add(self, accelerations: FloatArray) -> None:
        """A block of steps' ``[z'', theta'', phi'']`` (rows)."""
        seat = accelerations @ self.seat
        self.squares[:3] += np.sum(accelerations * accelerations, axis=0)
        self.squares[3] += float(seat @ seat)
        self.steps += accelerations.shape[0]
        for filtered, values in zip(
            self.weighted, (seat, accelerations[:, 1], accelerations[:, 2]), strict=True
        ):
            filtered.add_array(np.ascontiguousarray(values))

    def metrics(self) -> dict[str, float]:
        plain = np.sqrt(self.squares / max(self.steps, 1))
        values = [*plain.tolist(), *(filtered.rms for filtered in self.weighted)]
        return {
            f"vehicle.{key}": float(value) for key, value in zip(BODY_METRICS, values, strict=True)
        }
