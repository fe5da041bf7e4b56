"""Benchmark: offline passive drive, simulated seconds per wall second.

Runs the offline runner (road, quarter car, passive controller, trace and metrics,
all stepped one exchange period at a time) on a 600 s drive at 1 kHz, and beside it,
in the same run, scipy.signal.lsim on the same plant and road: with a zero-order hold
and with linear interpolation (the runner's road hold). Prints real-time factors, the
runner's speed relative to lsim, and how closely the two agree.

    .venv/bin/python bench/bench_offline.py [--duration S] [--repeat N]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy import signal

from suspension_regen.blocks import quarter_car_parameters
from suspension_regen.config import resolve
from suspension_regen.model.quarter_car import continuous_matrices
from suspension_regen.simulation import simulate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import arguments, best_of

TARGET_LSIM_RATIO = 2.0
"""The runner is to be at least this many times as fast as scipy's lsim with a zero-order hold."""


def main() -> None:
    args = arguments(__doc__ or "", 600.0, 3)

    config = resolve(
        None, ["sim.rate_hz=1000.0", "active_controller.mode=passive"], duration_s=args.duration
    )
    simulate(resolve(None, ["active_controller.mode=passive"], duration_s=1.0))
    runner_s, result = best_of(args.repeat, lambda: simulate(config))

    a, b = continuous_matrices(quarter_car_parameters(config))
    system = signal.StateSpace(a, b[:, :1], np.array([[0.0, 0.0, 1.0, -1.0]]), np.zeros((1, 1)))
    t = result.trace["time_s"]
    road = result.trace["height_m"]
    x0 = np.array([0.0, 0.0, road[0], road[0]])
    zoh_s, (_, zoh_travel, _) = best_of(
        args.repeat, lambda: signal.lsim(system, road, t, X0=x0, interp=False)
    )
    foh_s, (_, foh_travel, _) = best_of(
        args.repeat, lambda: signal.lsim(system, road, t, X0=x0, interp=True)
    )

    travel = result.trace["suspension_travel_m"]
    scale = float(np.max(np.abs(travel)))
    rows = [
        ("offline runner (compiled loop)", runner_s),
        ("scipy.signal.lsim, zero-order hold", zoh_s),
        ("scipy.signal.lsim, linear interpolation", foh_s),
    ]
    print(
        f"passive drive: {args.duration:g} s simulated at {config['sim.rate_hz']:g} Hz ({t.size}"
        f" steps), best of {args.repeat}"
    )
    for name, seconds in rows:
        print(f"  {name:<42} {seconds:8.3f} s wall  {args.duration / seconds:9.1f} x real time")
    print(
        f"  runner / lsim(zoh) speed ratio: {zoh_s / runner_s:.3f}   runner / lsim(linear) speed"
        f" ratio: {foh_s / runner_s:.3f}"
    )
    print(
        "  max |runner - lsim(linear)| suspension travel:"
        f" {np.max(np.abs(travel - foh_travel)) / scale:.2e} of its peak"
    )
    print(
        "  max |runner - lsim(zoh)|    suspension travel:"
        f" {np.max(np.abs(travel - zoh_travel)) / scale:.2e} of its peak"
    )
    ratio = zoh_s / runner_s
    verdict = "meets" if ratio >= TARGET_LSIM_RATIO else "MISSES"
    print(
        f"  runner {verdict} the target of {TARGET_LSIM_RATIO:g} x the speed of lsim(zoh)"
        f" ({ratio:.2f} x)"
    )


if __name__ == "__main__":
    main()
