"""Benchmark: a regen drive with the phase-resolved generator, simulated seconds per wall second.

Runs, in the same process on the default config's car and road (default rate), a
600 s drive four ways: the passive runner, the harvest-only car (`regen`, one-way
clutch) with the phase-resolved generator (phases and diodes in sub-steps) and with
the mean-value bridge, and the energy-fed default (inverter drive, LQR). Prints
real-time factors, ratios to the passive runner, where the regen run's time goes
(cProfile of a short run), and the run's energy-balance error.

    .venv/bin/python bench/bench_regen.py [--duration S] [--repeat N]
"""

from __future__ import annotations

import cProfile
import functools
import io
import pstats
import sys
import time
from pathlib import Path

from suspension_regen.config import HARVEST_ONLY_CAR, resolve
from suspension_regen.simulation import simulate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import arguments, best_of

TARGET_REAL_TIME_FACTOR = 50.0


HARVEST_ONLY = list(HARVEST_ONLY_CAR)


def main() -> None:
    args = arguments(__doc__ or "", 600.0, 1)

    contenders = [
        ("passive runner", ["active_controller.mode=passive"]),
        (
            "regen, phase-resolved generator",
            [*HARVEST_ONLY, "linkage_generator.electrical_model=phase_resolved"],
        ),
        (
            "regen, mean-value bridge",
            [*HARVEST_ONLY, "linkage_generator.electrical_model=mean_value"],
        ),
        ("energy-fed default (inverter, LQR)", []),
    ]
    compile_start = time.perf_counter()
    simulate(resolve(None, contenders[1][1], duration_s=1.0))
    compile_s = time.perf_counter() - compile_start
    results = []
    for name, overrides in contenders:
        config = resolve(None, overrides, duration_s=args.duration)
        seconds, result = best_of(args.repeat, functools.partial(simulate, config))
        metrics = result.metrics
        results.append((name, seconds, metrics))
    rate = resolve(None)["sim.rate_hz"]
    print(f"{args.duration:g} s drive on the default config at {rate:g} Hz, best of {args.repeat}")
    print(
        f"  (a 1 s warm-up run, which loads or compiles the numba kernels, took {compile_s:.2f} s"
        " and is not counted)"
    )
    passive_s = results[0][1]
    for name, seconds, metrics in results:
        extra = (
            f"  energy balance error {metrics['energy_balance_error']:.2%}"
            if "energy_balance_error" in metrics
            else ""
        )
        print(
            f"  {name:<36} {seconds:8.2f} s wall  {args.duration / seconds:7.1f} x real time "
            f" {seconds / passive_s:5.1f} x the passive runner's time{extra}"
        )
    factor = args.duration / results[1][1]
    verdict = "meets" if factor >= TARGET_REAL_TIME_FACTOR else "MISSES"
    print(
        f"  phase-resolved regen {verdict} the target of {TARGET_REAL_TIME_FACTOR:g} x real time"
        f" ({factor:.0f} x)"
    )

    profile = cProfile.Profile()
    profile.enable()
    simulate(resolve(None, contenders[1][1], duration_s=min(args.duration, 20.0)))
    profile.disable()
    report = io.StringIO()
    pstats.Stats(profile, stream=report).sort_stats("tottime").print_stats(8)
    print("where the phase-resolved run's time goes (cProfile, 20 s drive, own time per function):")
    for line in report.getvalue().splitlines():
        if "suspension_regen" in line or "ncalls" in line:
            print("   ", line.strip())


if __name__ == "__main__":
    main()
