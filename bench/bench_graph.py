"""Benchmark: the node graph as a user starts it, beside the offline runner in the same run.

Every figure comes from ``suspension-regen run ... --json`` started as a subprocess (its own
run facts: ``startup_s`` from the command to the first step, ``real_time_factor`` over the
stepping, the real-time lateness keys) and from ``simulate`` of the same drive here:

1. start-up, multi- and single-process (targets: at most 3 s and 2 s);
2. lockstep real-time factor at 500 Hz and 1 kHz, single- and multi-process, beside
   ``simulate`` (targets at 1 kHz: 1.5 x multi-process, 5 x single-process), and the per-step
   wall budget that explains a miss;
3. ``--realtime`` at 1 kHz: late steps (target: at most 0.1 % over a 60 s multi-process drive);
4. peak RSS of a 10-minute lockstep run against a 1-minute run (target: within 30 MB), recorded;
5. start-up, command to first step, idle and beside two CPU-bound processes this script starts
   (target: loaded at most twice idle), with ``--foxglove`` at 100 Hz real time as well.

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

from suspension_regen.config import resolve
from suspension_regen.simulation import simulate

STARTUP_TARGETS_S = {"multi": 3.0, "single": 2.0}
SPEED_TARGETS = {("multi", 1000.0): 1.5, ("single", 1000.0): 5.0}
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


def speed(args: argparse.Namespace) -> None:

    print(f"lockstep drives of {args.duration:g} s on the default config, best of {args.repeat}")
    for rate in (500.0, 1000.0):
        config = resolve(None, [f"sim.rate_hz={rate}"], args.duration)
        simulate(resolve(None, [f"sim.rate_hz={rate}"], 0.1))  # compiled steps loaded first
        began = time.perf_counter()
        simulate(config, keep_trace=False)
        offline = args.duration / (time.perf_counter() - began)
        print(f"  {rate:g} Hz  simulate                {offline:8.1f} x real time")
        for mode in ("single", "multi"):
            runs = [
                run_command(
                    args.duration, "--no-record", *mode_flags(mode), "--set", f"sim.rate_hz={rate}"
                )
                for _ in range(max(1, args.repeat))
            ]
            factor = max(run[0]["real_time_factor"] for run in runs)
            startup = min(run[0]["startup_s"] for run in runs)
            target = SPEED_TARGETS.get((mode, rate))
            budget_us = 1e6 / (factor * rate)
            line = (
                f"  {rate:g} Hz  graph, {mode}-process  {factor:8.2f} x real time"
                f"  ({offline / factor:5.1f} x slower than simulate; {budget_us:6.0f} us of wall"
                f" per step)  start-up {startup:.2f} s"
                f" ({verdict(startup, STARTUP_TARGETS_S[mode], False)})"
            )
            if target is not None:
                line += f"  speed {verdict(factor, target, True)}"
            print(line)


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
