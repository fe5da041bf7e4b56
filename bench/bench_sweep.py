"""Benchmark: sweep throughput on Dask against a plain serial loop over ``simulate`` (issue 13).

In the same run: a serial loop over ``simulate`` of N drives of 60 s (the baseline), then the
same tasks through ``run_sweep`` on a local cluster of one and of two worker processes (started
before the clock, as a running cluster is; the cluster's own start is printed apart), in drives
per second and as ratios to the serial loop; and the per-task overhead, from tiny drives.

    .venv/bin/python bench/bench_sweep.py [--drives N] [--duration S]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from suspension_regen.config import Config
from suspension_regen.simulation import simulate
from suspension_regen.studies.spec import parse_spec
from suspension_regen.studies.sweep import local_cluster, run_sweep

TARGET_TWO_WORKERS = 1.8


def sweep_spec(drives: int, duration_s: float, directory: Path):
    return parse_spec({"set": {"sim.duration_s": duration_s}, "seeds": drives}, "bench", directory)


def on_cluster(workers: int, spec, directory: Path) -> tuple[float, float]:
    """Seconds to start a local cluster of ``workers`` processes, and to run ``spec`` on it."""
    start = time.perf_counter()
    with local_cluster(workers) as cluster:
        started = time.perf_counter() - start
        run_sweep(spec, directory / "warm", scheduler=cluster.scheduler_address)  # load kernels
        start = time.perf_counter()
        run_sweep(spec, directory / f"out{workers}", scheduler=cluster.scheduler_address)
        return started, time.perf_counter() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drives", type=int, default=100)
    parser.add_argument("--duration", type=float, default=60.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        directory = Path(folder)
        spec = sweep_spec(args.drives, args.duration, directory)
        tasks = spec.tasks()
        simulate(Config(values=dict(tasks[0].values)), keep_trace=False)
        start = time.perf_counter()
        for task in tasks:
            simulate(Config(values=dict(task.values)), keep_trace=False)
        serial_s = time.perf_counter() - start
        print(f"{args.drives} drives of {args.duration:g} s (default car, grade B, one seed each)")
        print(
            f"  serial loop over simulate: {serial_s:7.2f} s,"
            f" {args.drives / serial_s:6.2f} drives/s (baseline)"
        )
        ratios = {}
        for workers in (1, 2):
            started_s, sweep_s = on_cluster(workers, spec, directory / f"w{workers}")
            ratios[workers] = serial_s / sweep_s
            print(
                f"  sweep, {workers} worker{'s' if workers > 1 else ' '}:        {sweep_s:7.2f} s,"
                f" {args.drives / sweep_s:6.2f} drives/s, {ratios[workers]:.2f} x the serial loop"
                f" (the cluster started in {started_s:.2f} s)"
            )
        tiny = sweep_spec(200, 0.001, directory)
        start = time.perf_counter()
        for task in tiny.tasks():
            simulate(Config(values=dict(task.values)), keep_trace=False)
        tiny_serial_s = (time.perf_counter() - start) / 200
        _, tiny_sweep_s = on_cluster(1, tiny, directory / "tiny")
        overhead_ms = (tiny_sweep_s / 200 - tiny_serial_s) * 1e3
        print(
            f"  per-task overhead (200 drives of 1 ms on one worker): {overhead_ms:.1f} ms a task"
            f" (a 1 ms drive itself: {tiny_serial_s * 1e3:.1f} ms)"
        )
    verdict = "meets" if ratios[2] >= TARGET_TWO_WORKERS else "MISSES"
    print(
        f"  two workers {verdict} the target of {TARGET_TWO_WORKERS:g} x the serial loop"
        f" ({ratios[2]:.2f} x)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
