"""Benchmark: the energy-fed chain offline, simulated seconds per wall second (issue 12).

Runs, in the same process on the default config's car and road (default rate), a 600 s drive
three ways: the harvest-only car (`regen`, one-way clutch) with the phase-resolved generator
(phases and diodes in sub-steps) and with the mean-value bridge, and the energy-fed default
(inverter drive, LQR). Each is run by ``simulate`` (the compiled loop) and, as the baseline
measured in the same run, by the same blocks stepped one call at a time from Python as the
graph's nodes step them (``timing.step_blocks``). Prints real-time factors against the
targets, the speed-up over the baseline, that both give the same energy audit input, the
run's energy-balance error, and how long the first-ever compile and a warm start take.

    .venv/bin/python bench/bench_regen.py [--duration S] [--repeat N]
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from suspension_regen.config import HARVEST_ONLY_CAR, resolve
from suspension_regen.simulation import simulate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import arguments, best_of, step_blocks

HARVEST_ONLY = list(HARVEST_ONLY_CAR)
FIRST_RUN = (
    "from suspension_regen.config import resolve;"
    "from suspension_regen.simulation import simulate;"
    "simulate(resolve(None, [], 0.01))"
)


def first_run_s(cache_dir: str) -> float:
    """Wall time of a fresh process's first ``simulate`` with numba's cache in ``cache_dir``."""
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-c", FIRST_RUN],
        check=True,
        env={**os.environ, "NUMBA_CACHE_DIR": cache_dir},
    )
    return time.perf_counter() - start


def main() -> None:
    args = arguments(__doc__ or "", 600.0, 1)
    contenders = [
        (
            "regen, phase-resolved generator",
            [*HARVEST_ONLY, "linkage_generator.electrical_model=phase_resolved"],
            200.0,
        ),
        (
            "regen, mean-value bridge",
            [*HARVEST_ONLY, "linkage_generator.electrical_model=mean_value"],
            200.0,
        ),
        ("energy-fed default (inverter, LQR)", [], 300.0),
    ]
    with tempfile.TemporaryDirectory() as cache:
        compile_s = first_run_s(cache)
        warm_s = first_run_s(cache)
    for _, overrides, _ in contenders:
        simulate(resolve(None, overrides, duration_s=1.0))
    rate = resolve(None)["sim.rate_hz"]
    print(f"{args.duration:g} s drive on the default config at {rate:g} Hz, best of {args.repeat}")
    print(
        f"  a fresh process's first 0.01 s simulate: {compile_s:.1f} s with an empty numba cache"
        f" (the first-ever compile), {warm_s:.2f} s with the cache it left"
    )
    misses = 0
    for name, overrides, target in contenders:
        config = resolve(None, overrides, duration_s=args.duration)
        seconds, result = best_of(args.repeat, functools.partial(simulate, config))
        stepped_s, stepped_input_j = best_of(1, functools.partial(step_blocks, config))
        audit = result.audit
        assert audit is not None
        factor = args.duration / seconds
        verdict = "meets" if factor >= target else "MISSES"
        misses += factor < target
        print(f"  {name}")
        print(
            f"    simulate (compiled loop)   {seconds:8.2f} s wall  {factor:7.0f} x real time:"
            f" {verdict} the target of {target:g} x"
        )
        print(
            f"    blocks stepped from Python {stepped_s:8.2f} s wall"
            f"  {args.duration / stepped_s:7.0f} x real time (baseline, same run):"
            f" the compiled loop is {stepped_s / seconds:.1f} x faster"
        )
        print(
            f"    audit input {audit.mechanical_input_j:.6f} J compiled,"
            f" {stepped_input_j:.6f} J stepped;"
            f" energy balance error {result.metrics['energy_balance_error']:.3%}"
        )
    print(f"  {len(contenders) - misses} of {len(contenders)} contenders meet their target")


if __name__ == "__main__":
    main()
