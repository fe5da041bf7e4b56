"""The step-size convergence cases (issue 29): drives whose every physics metric at the default
rate must be within ``TOLERANCE`` of its value at 8 times the rate, because a result that changes
with ``sim.rate_hz`` is a numerical artefact, not physics. The validation suite checks them
(``test/test_convergence.py``) and ``bench/bench_convergence.py`` prints their whole table.
"""

from __future__ import annotations

import math
from typing import Any

from suspension_regen.config import resolve
from suspension_regen.simulation import simulate

METRICS = (
    "rms_body_accel_mps2",
    "rms_weighted_body_accel_mps2",
    "rms_wheel_accel_mps2",
    "rms_dynamic_tire_load_n",
    "rms_linkage_force_n",
    "rms_suspension_travel_m",
    "harvested_energy_j",
    "actuation_energy_j",
    "net_energy_j",
    "linkage_end_stop_fraction",
    "wheel_lift_off_fraction",
)
TOLERANCE = 0.02
SWEEP = ["road_profile.profile=sweep", "road_profile.sweep_start_frequency_hz=0.5"]
SWEEP += ["road_profile.sweep_end_frequency_hz=20.0"]
CASES: dict[str, tuple[list[str], float]] = {
    "sweep 10 mm, regen": (
        [*SWEEP, "road_profile.sine_amplitude_m=0.01", "active_controller.mode=regen"],
        20.0,
    ),
    "sweep 10 mm, energy-aware": ([*SWEEP, "road_profile.sine_amplitude_m=0.01"], 20.0),
    "sweep 10 mm, active skyhook": (
        [*SWEEP, "road_profile.sine_amplitude_m=0.01", "active_controller.mode=active_skyhook"],
        20.0,
    ),
    "sweep 10 mm, passive": (
        [*SWEEP, "road_profile.sine_amplitude_m=0.01", "active_controller.mode=passive"],
        20.0,
    ),
    "sweep 3 mm, regen": (
        [*SWEEP, "road_profile.sine_amplitude_m=0.003", "active_controller.mode=regen"],
        20.0,
    ),
    "sweep 2 mm, one-way clutch": (
        [
            *SWEEP,
            "road_profile.sine_amplitude_m=0.002",
            "linkage_generator.clutch=one_way",
            "active_controller.mode=semi_skyhook",
        ],
        20.0,
    ),
    "bump 80 mm at 40 km/h, energy-aware": (
        ["road_profile.profile=bump", "road_profile.event_height_m=0.08"],
        10.0,
    ),
    "grade C 60 km/h, energy-aware": (
        ["road_profile.grade=C", "road_profile.speed_kmh=60.0", "road_profile.seed=42"],
        60.0,
    ),
    "grade C 60 km/h, active skyhook": (
        [
            "road_profile.grade=C",
            "road_profile.speed_kmh=60.0",
            "road_profile.seed=42",
            "active_controller.mode=active_skyhook",
        ],
        60.0,
    ),
    "grade D 40 km/h, regen": (
        ["road_profile.grade=D", "road_profile.speed_kmh=40.0", "active_controller.mode=regen"],
        30.0,
    ),
    "grade D 40 km/h, passive": (
        ["road_profile.grade=D", "road_profile.speed_kmh=40.0", "active_controller.mode=passive"],
        30.0,
    ),
}


def deviation(value: float, reference: float) -> float:
    """``|value - reference|`` as a share of ``|reference|`` (infinite for a value that is not
    finite)."""
    scale = max(abs(reference), 1e-9)
    return abs(value - reference) / scale if math.isfinite(value) else math.inf


def case_metrics(name: str, rate_hz: float, *extra: str) -> dict[str, Any]:
    """The metrics of one case at one rate, with ``extra`` overrides."""
    overrides, duration_s = CASES[name]
    config = resolve(None, [*overrides, *extra, f"sim.rate_hz={rate_hz}"], duration_s)
    return simulate(config).metrics


def checked(fine: dict[str, Any], metric: str) -> bool:
    """Whether a metric is judged: reported, and not a zero at the fine rate (a mode's actuation
    energy without an actuator)."""
    value = fine.get(metric)
    return value is not None and abs(float(value)) >= 1e-6
