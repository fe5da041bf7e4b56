"""Benchmark: does every physics metric converge as the step shrinks? (issue 29)

Each case is one ``simulate`` drive, run at the default rate times 1, 2, 4, 8 and 16; the table
prints every checked metric at each rate and its deviation at the default rate from its value at
8 times the rate (the validation suite's 2 % rule). A result that changes with ``sim.rate_hz`` is
a numerical artefact, not physics.

    .venv/bin/python bench/bench_convergence.py [--factors 1,2,4,8,16] [--cases "NAME;..."]
        [--set KEY=VALUE ...]   (every case with these keys too, e.g. a torque limiter)
        [--base-rate-hz HZ]     (the 1x rate, to judge another default; the config's otherwise)
"""

from __future__ import annotations

import argparse
import math
import time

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
    scale = max(abs(reference), 1e-9)
    return abs(value - reference) / scale if math.isfinite(value) else math.inf


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--factors", default="1,2,4,8,16", help="multiples of the default rate")
    parser.add_argument("--cases", default=";".join(CASES), help="cases to run, by name (;)")
    parser.add_argument("--set", action="append", default=[], help="KEY=VALUE for every case")
    parser.add_argument(
        "--base-rate-hz", type=float, default=None, help="the 1x rate (default: the config's)"
    )
    args = parser.parse_args()
    factors = [float(f) for f in args.factors.split(",")]
    base_rate = args.base_rate_hz or float(resolve(None, [], 1.0)["sim.rate_hz"])
    worst: list[tuple[float, str, str]] = []
    for name in args.cases.split(";"):
        overrides, duration_s = CASES[name]
        began = time.perf_counter()
        rows = {}
        for factor in factors:
            chosen = [*overrides, *args.set, f"sim.rate_hz={base_rate * factor}"]
            config = resolve(None, chosen, duration_s)
            rows[factor] = simulate(config).metrics
        print(f"\n{name} ({duration_s:g} s; {time.perf_counter() - began:.0f} s to run)")
        header = "".join(f"{f'{f:g}x':>12}" for f in factors)
        print(f"  {'metric':34}{header}  1x vs 8x")
        for metric in METRICS:
            values = [rows[factor].get(metric) for factor in factors]
            if values[0] is None:
                continue
            cells = "".join(f"{float(v or 0.0):12.5g}" for v in values)
            if 1.0 in rows and 8.0 in rows:
                off = deviation(float(rows[1.0][metric]), float(rows[8.0][metric]))
                small = abs(float(rows[8.0][metric])) < 1e-6
                verdict = "-" if small else f"{100 * off:6.2f} %{'' if off <= TOLERANCE else ' !'}"
                if not small:
                    worst.append((off, name, metric))
            else:
                verdict = ""
            print(f"  {metric:34}{cells}  {verdict}")
    if worst:
        off, name, metric = max(worst)
        failing = sum(1 for value, _, _ in worst if value > TOLERANCE)
        print(
            f"\nworst 1x-vs-8x deviation {100 * off:.2f} % ({name}: {metric}); {failing} of"
            f" {len(worst)} checked figures beyond {100 * TOLERANCE:g} %"
        )


if __name__ == "__main__":
    main()
