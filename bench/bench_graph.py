"""Benchmark: the node graph as a user starts it, beside the offline runner in the same run.

Every figure comes from ``suspension-regen run ... --json`` started as a subprocess (its own
run facts: ``startup_s`` from the command to the first step, ``real_time_factor`` over the
stepping, the real-time lateness keys) and from ``simulate`` of the same drive here. The
targets are issue 26's, lockstep at 1 kHz on the default config:

1. speed, each beside ``simulate`` of the same drive (factor and ratio):
   - one process, recorded: at least 10 x real time and 1/40 of ``simulate``;
   - one process per node, ``sim.exchange=pipelined``: at least 2 x and 1/150 of ``simulate``;
   - ``run --vehicle`` (the shipped four corners), one process: at least 2 x;
   - one process unrecorded, one process per node sequential: shown, no target;
   - start-up, command to first step: at most 1 s in one process, 2 s in one per node;
2. ``--realtime`` at 1 kHz: late steps, at most 0.1 % over a 60 s drive in both modes;
3. peak RSS of a 10-minute lockstep run against a 1-minute run (target: within 30 MB), recorded;
4. start-up idle and beside two CPU-bound processes this script starts (target: loaded at
   most twice idle), with ``--foxglove`` at 100 Hz real time as well.

    .venv/bin/python bench/bench_graph.py [--duration S] [--repeat N] [--memory-minutes M]
        [--only speed,realtime,memory,startup]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from typing import NamedTuple

from suspension_regen.config import resolve
from suspension_regen.simulation import simulate
from suspension_regen.vehicle import load_vehicle, simulate_vehicle

STARTUP_TARGETS_S = {"multi": 2.0, "single": 1.0}
LATE_TARGET = 0.001
MEMORY_TARGET_MB = 30.0
LOADED_STARTUP_TARGET = 2.0
SECTIONS = ("speed", "realtime", "memory", "startup")
HOG = "import time\nend = time.monotonic() + 900\nwhile time.monotonic() < end:\n    pass\n"


def run_command(duration_s: float, *extra: str) -> tuple[dict[str, float], float]:
    """The run's printed metrics and facts, and the peak RSS (MB) of the launcher's process
    (all of the graph's in a single-process run), by ``/usr/bin/time``.
    """
    with tempfile.TemporaryDirectory() as scratch:
        command = [sys.executable, "-m", "suspension_regen.cli", "run", "--json"]
        peak_file = os.path.join(scratch, "peak_kb")
        done = subprocess.run(
            [
                "/usr/bin/time",
                "-f",
                "%M",
                "-o",
                peak_file,
                *command,
                "--duration",
                f"{duration_s}",
                *list(extra),
            ],
            capture_output=True,
            text=True,
            cwd=scratch,
            check=False,
            env={**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"},
        )
        if done.returncode != 0:
            raise SystemExit(f"run failed: {done.stderr.strip()}")
        with open(peak_file) as handle:
            peak_mb = float(handle.read().split()[-1]) / 1024.0
    return json.loads(done.stdout), peak_mb


def mode_flags(mode: str) -> list[str]:
    return ["--single-process"] if mode == "single" else ["--multi-process"]


def verdict(value: float, target: float, larger_is_better: bool) -> str:
    met = value >= target if larger_is_better else value <= target
    return f"target {target:g}: {'met' if met else 'MISSED'}"


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="lockstep drive (s)")
    parser.add_argument("--repeat", type=int, default=2, help="runs per figure, best kept")
    parser.add_argument("--realtime-duration", type=float, default=60.0, help="real-time drive")
    parser.add_argument("--memory-minutes", type=float, default=10.0, help="long drive (min)")
    parser.add_argument("--only", default=",".join(SECTIONS), help="sections to run")
    args = parser.parse_args()
    sections = set(args.only.split(","))
    if "speed" in sections:
        speed(args)
    if "realtime" in sections:
        realtime(args)
    if "memory" in sections:
        memory(args)
    if "startup" in sections:
        startup_under_load(args)


class Case(NamedTuple):
    """One line of the speed table: the run's flags and its targets (None: shown only)."""

    name: str
    mode: str
    flags: tuple[str, ...]
    factor_target: float | None
    share_target: float | None


CASES = (
    Case("one process, recorded", "single", ("--record", "bag"), 10.0, 1 / 40),
    Case("one process, unrecorded", "single", ("--no-record",), None, None),
    Case("one process per node, sequential", "multi", ("--no-record",), None, None),
    Case(
        "one process per node, pipelined",
        "multi",
        ("--no-record", "--set", "sim.exchange=pipelined"),
        2.0,
        1 / 150,
    ),
)
VEHICLE_TARGET = 2.0


def timed_simulate(duration_s: float, overrides: list[str]) -> float:
    """``simulate``'s real-time factor on the default config, its compiled steps loaded first."""
    simulate(resolve(None, overrides, 0.1))
    config = resolve(None, overrides, duration_s)
    began = time.perf_counter()
    simulate(config, keep_trace=False)
    return duration_s / (time.perf_counter() - began)


def speed(args: argparse.Namespace) -> None:
    print(f"lockstep drives of {args.duration:g} s at 1 kHz, default config, best of {args.repeat}")
    offline = {
        exchange: timed_simulate(args.duration, [f"sim.exchange={exchange}"])
        for exchange in ("sequential", "pipelined")
    }
    for exchange, factor in offline.items():
        print(f"  simulate, {exchange:<10}               {factor:8.1f} x real time")
    for case in CASES:
        runs = [
            run_command(args.duration, *mode_flags(case.mode), *case.flags)
            for _ in range(max(1, args.repeat))
        ]
        factor = max(run[0]["real_time_factor"] for run in runs)
        startup = min(run[0]["startup_s"] for run in runs)
        baseline = offline["pipelined" if "sim.exchange=pipelined" in case.flags else "sequential"]
        line = (
            f"  {case.name:<34} {factor:8.2f} x real time, 1/{baseline / factor:.0f} of"
            f" simulate ({1e3 / factor:6.0f} us a step); start-up {startup:.2f} s"
            f" ({verdict(startup, STARTUP_TARGETS_S[case.mode], False)})"
        )
        if case.factor_target is not None and case.share_target is not None:
            line += (
                f"; speed {verdict(factor, case.factor_target, True)},"
                f" share target 1/{1 / case.share_target:.0f}:"
                f" {'met' if factor / baseline >= case.share_target else 'MISSED'}"
            )
        print(line)
    vehicle = load_vehicle(None, [], args.duration)
    simulate_vehicle(load_vehicle(None, [], 0.1))
    began = time.perf_counter()
    simulate_vehicle(vehicle)
    offline_vehicle = args.duration / (time.perf_counter() - began)
    runs = [
        run_command(args.duration, "--single-process", "--no-record", "--vehicle")
        for _ in range(max(1, args.repeat))
    ]
    factor = max(run[0]["real_time_factor"] for run in runs)
    print(
        f"  simulate --vehicle                 {offline_vehicle:8.1f} x real time\n"
        f"  run --vehicle, one process         {factor:8.2f} x real time, 1/"
        f"{offline_vehicle / factor:.0f} of simulate --vehicle ({1e3 / factor:6.0f} us a step);"
        f" {verdict(factor, VEHICLE_TARGET, True)}"
    )


def realtime(args: argparse.Namespace) -> None:
    print(f"--realtime, 1 kHz, {args.realtime_duration:g} s")
    for mode in ("single", "multi"):
        facts, _ = run_command(
            args.realtime_duration, "--no-record", "--realtime", *mode_flags(mode)
        )
        print(
            f"  {mode}-process: {facts['late_steps']} late steps of"
            f" {round(args.realtime_duration * 1000)} ({100 * facts['late_step_fraction']:.3f} %,"
            f" {verdict(facts['late_step_fraction'], LATE_TARGET, False)}), worst"
            f" {facts['worst_lateness_ms']:.1f} ms,"
            f" p99 latency {facts['step_latency_p99_ms']:.2f} ms"
        )


def memory(args: argparse.Namespace) -> None:
    print("peak RSS of a recorded single-process lockstep run (everything in one process)")
    _, short_mb = run_command(60.0, "--single-process", "--record", "short")
    long_s = 60.0 * args.memory_minutes
    long, long_mb = run_command(long_s, "--single-process", "--record", "long")
    print(
        f"  1 min: {short_mb:.0f} MB; {args.memory_minutes:g} min: {long_mb:.0f} MB; growth"
        f" {long_mb - short_mb:+.0f} MB ({verdict(long_mb - short_mb, MEMORY_TARGET_MB, False)});"
        f" {long['real_time_factor']:.2f} x real time"
    )


def startup_under_load(args: argparse.Namespace) -> None:
    """Item 5: the start-up figure idle, then beside two CPU-bound processes (best of --repeat)."""
    cases = {
        "multi-process, lockstep": ["--no-record", "--multi-process"],
        "single-process, lockstep": ["--no-record", "--single-process"],
        "--foxglove, 100 Hz real time": [
            "--no-record",
            "--realtime",
            "--foxglove",
            "0",
            "--set",
            "sim.rate_hz=100.0",
        ],
    }
    print("start-up (command to first step), idle and beside two CPU-bound processes")
    for name, flags in cases.items():
        idle = min(run_command(1.0, *flags)[0]["startup_s"] for _ in range(max(1, args.repeat)))
        hogs = [subprocess.Popen([sys.executable, "-c", HOG]) for _ in range(2)]
        try:
            loaded = min(
                run_command(1.0, *flags)[0]["startup_s"] for _ in range(max(1, args.repeat))
            )
        finally:
            for hog in hogs:
                hog.kill()
                hog.wait()
        print(
            f"  {name}: idle {idle:.2f} s, loaded {loaded:.2f} s: {loaded / idle:.2f} x idle"
            f" ({verdict(loaded / idle, LOADED_STARTUP_TARGET, False)})"
        )


if __name__ == "__main__":
    main()
