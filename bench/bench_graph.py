"""Benchmark: the lockstep node graph's real-time factor, single- and multi-process, beside the
offline runner.

On the default config (the energy-fed car), at 500 Hz and 1 kHz, runs the offline
runner and the graph (all five nodes in one executor, and one process per node) on
the same drive, in the same process run, and prints simulated seconds per wall second
of stepping (start-up, which the graph spends starting processes and matching
topics, is printed apart), the graph's ratio to the offline runner, and a cProfile of
a short single-process run (where the time goes).

    .venv/bin/python bench/bench_graph.py [--duration S] [--repeat N]
"""

from __future__ import annotations

import cProfile
import functools
import io
import math
import os
import pstats
import sys
import time
from pathlib import Path

from suspension_regen.config import resolve
from suspension_regen.nodes.launcher import run_graph
from suspension_regen.simulation import simulate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import arguments, best_of

TARGETS = {("single", 500.0): 10.0, ("multi", 500.0): 1.0}


def main() -> None:
    args = arguments(__doc__ or "", 20.0, 1)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

    print(
        f"{args.duration:g} s drives of the default config, best of {args.repeat}; factors are"
        " simulated s per wall s of stepping"
    )
    for rate in (500.0, 1000.0):
        config = resolve(None, [f"sim.rate_hz={rate}"], args.duration)
        offline_s, _ = best_of(args.repeat, functools.partial(simulate, config))
        offline = args.duration / offline_s
        print(f"  {rate:g} Hz  offline runner                  {offline:8.1f} x real time")
        for label, single in (("single", True), ("multi", False)):
            best = (math.inf, math.inf)
            for _ in range(max(1, args.repeat)):
                began = time.perf_counter()
                run = run_graph(config, single_process=single)
                total = time.perf_counter() - began
                if run.wall_s < best[0]:
                    best = (run.wall_s, total - run.wall_s)
            factor = args.duration / best[0]
            target = TARGETS.get((label, rate))
            verdict = (
                ""
                if target is None
                else f"  target {target:g} x: {'met' if factor >= target else 'MISSED'}"
            )
            print(
                f"  {rate:g} Hz  graph, {label}-process {'':<9} {factor:8.2f} x real time "
                f" {offline / factor:6.1f} x slower than offline  (start-up {best[1]:.1f}"
                f" s){verdict}"
            )

    config = resolve(None, ["sim.rate_hz=500.0"], min(args.duration, 5.0))
    profile = cProfile.Profile()
    profile.enable()
    run_graph(config, single_process=True)
    profile.disable()
    report = io.StringIO()
    pstats.Stats(profile, stream=report).sort_stats("tottime").print_stats(12)
    print("where a single-process run's time goes (cProfile, 500 Hz, own time per function):")
    for line in report.getvalue().splitlines():
        if "{" in line or "suspension_regen" in line or "ncalls" in line or "msg/" in line:
            print("   ", line.strip()[:150])


if __name__ == "__main__":
    main()
