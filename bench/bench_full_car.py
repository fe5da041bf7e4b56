"""Benchmark: the full car offline at the speed of its corners (issue 28). ``simulate --vehicle``
of the full car (its body in heave, pitch and roll) beside four independent corners of the same
corner config on the same two-track road (the shipped ``vehicle.yaml``) and one quarter car of
it, in the same run, best of ``--repeats``, on the default road and on a grade C road whose end
stops and lift-off take the plant out of its free phase.

Targets: the full car at least 100 x real time, and at least 80 % of the speed of the four
independent corners.

    .venv/bin/python bench/bench_full_car.py [--duration S] [--repeats N]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

from suspension_regen.config import default_config_path, resolve
from suspension_regen.simulation import simulate
from suspension_regen.vehicle import load_vehicle, simulate_vehicle

ROADS = {
    "default road": [],
    "grade C, 60 km/h": ["road_profile.grade=C", "road_profile.speed_kmh=60.0"],
}
TARGET_FACTOR = 100.0
TARGET_SHARE = 0.8


def best_factor(run: Callable[[Any], object], drive: Any, duration_s: float, repeats: int) -> float:
    """The best real-time factor of ``repeats`` runs of ``run(drive)``."""
    best = 0.0
    for _ in range(repeats):
        began = time.perf_counter()
        run(drive)
        best = max(best, duration_s / (time.perf_counter() - began))
    return best


def simulate_corner(config: Any) -> object:
    return simulate(config, keep_trace=False)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds a run")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each, the best kept")
    args = parser.parse_args(argv)
    full_car = default_config_path("full_car.yaml")
    corners = default_config_path("vehicle.yaml")
    simulate_vehicle(load_vehicle(full_car, [], 0.1))  # the kernels loaded before timing
    print(f"simulate, x real time, {args.duration:g} s drives at 1 kHz, best of {args.repeats}")
    print(f"{'road':<18} {'quarter car':>12} {'4 corners':>10} {'full car':>9} {'share':>6}")
    for label, overrides in ROADS.items():
        quarter = resolve(None, overrides, args.duration)
        four = load_vehicle(corners, overrides, args.duration)
        car = load_vehicle(full_car, overrides, args.duration)
        factors = [
            best_factor(simulate_corner, quarter, args.duration, args.repeats),
            best_factor(simulate_vehicle, four, args.duration, args.repeats),
            best_factor(simulate_vehicle, car, args.duration, args.repeats),
        ]
        share = factors[2] / factors[1]
        print(
            f"{label:<18} {factors[0]:>11.1f}x {factors[1]:>9.1f}x {factors[2]:>8.1f}x"
            f" {share:>6.2f}"
        )
    print(f"targets: full car at least {TARGET_FACTOR:g} x, share at least {TARGET_SHARE:g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
