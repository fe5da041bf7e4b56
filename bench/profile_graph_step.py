"""Benchmark: where a one-process graph's step goes (issue 26), beside the floor.

Runs a lockstep drive of the default config in one process (``run_graph`` with
``single_process``, recorded unless ``--no-record``) under ``cProfile`` and sorts every
function's own time into what it is spent on: the physics (the blocks' compiled steps), the
messages (rclpy publishing, the nodes' CDR encoding and decoding), the local bus, the recorder,
the run monitor's metrics, the executor, and the rest. Each share is printed in microseconds per
step beside the total, and beside ``simulate`` of the same drive in the same run (the physics
alone, composed without messages). The profiler's own overhead inflates every Python function
a little; the shares, not the total, are the point.

    .venv/bin/python bench/profile_graph_step.py [--duration S] [--no-record] [--top N]
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import tempfile
import time
from pathlib import Path

CATEGORIES = (
    ("physics (compiled blocks)", ("/model/",)),
    ("rclpy publish and executor", ("rclpy", "{method 'publish'", "_rclpy")),
    ("CDR encode and decode", ("/nodes/cdr.py", "/nodes/interfaces.py", "struct")),
    ("local bus", ("/nodes/transport.py",)),
    ("recorder", ("/recording/",)),
    ("run monitor and metrics", ("/graph/monitor.py", "/metrics.py", "/model/comfort.py")),
    ("block nodes", ("/nodes/",)),
    ("graph loop", ("/graph/",)),
)


def category(location: str) -> str:
    for name, marks in CATEGORIES:
        if any(mark in location for mark in marks):
            return name
    return "other"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds")
    parser.add_argument("--no-record", action="store_true", help="run without a bag")
    parser.add_argument("--top", type=int, default=15, help="functions to list by own time")
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 101))
    from suspension_regen.blocks import step_count
    from suspension_regen.config import resolve
    from suspension_regen.graph.run import run_graph
    from suspension_regen.simulation import simulate

    config = resolve(None, [], args.duration)
    steps = step_count(config)
    simulate(config)
    began = time.perf_counter()
    simulate(config)
    offline_us = (time.perf_counter() - began) / steps * 1e6
    with tempfile.TemporaryDirectory() as scratch:
        record = None if args.no_record else Path(scratch) / "bag"
        run_graph(config, single_process=True, record=None)  # compiled and warm
        profile = cProfile.Profile()
        began = time.perf_counter()
        profile.enable()
        run = run_graph(config, single_process=True, record=record)
        profile.disable()
        whole_s = time.perf_counter() - began
    stats = pstats.Stats(profile)
    shares: dict[str, float] = {}
    rows = []
    for (file, line, function), (_, calls, own_s, _, _) in stats.stats.items():  # type: ignore[attr-defined]
        where = f"{file}:{line}({function})"
        shares[category(where)] = shares.get(category(where), 0.0) + own_s
        rows.append((own_s, calls, where))
    profiled_us = sum(shares.values()) / steps * 1e6
    print(
        f"one-process lockstep graph, {args.duration:g} s at {config['sim.rate_hz']:g} Hz,"
        f" {'no bag' if record is None else 'recorded'}: {whole_s / steps * 1e6:.0f} us a step"
        f" under the profiler ({run.wall_s / steps * 1e6:.0f} us stepping);"
        f" simulate {offline_us:.2f} us a step (the physics alone, {profiled_us / offline_us:.0f}"
        " x less)"
    )
    print(f"{'where the step goes':<32} {'us/step':>8} {'share':>6}")
    for name, own_s in sorted(shares.items(), key=lambda item: -item[1]):
        us = own_s / steps * 1e6
        print(f"{name:<32} {us:>8.1f} {100 * us / profiled_us:>5.1f}%")
    print(f"\nthe {args.top} functions with the most own time:")
    for own_s, calls, where in sorted(rows, reverse=True)[: args.top]:
        print(f"  {own_s / steps * 1e6:>7.1f} us/step {calls / steps:>6.1f} calls/step  {where}")


if __name__ == "__main__":
    main()
