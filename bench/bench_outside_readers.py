"""Benchmark: what outside readers cost a lockstep run, against the same run without them.

Another stack subscribes to the graph's energy and state topics: ten subscribers on each (reliable,
keep_last 10, typed messages as a user's node takes them), in one process of their own; nine
spin, one never does (``--spinning 0``: none spins, which leaves the publishers' own cost of
the extra readers). Each pair of runs (without, then with the readers) gives the ratio of their
real-time factors; the median over the pairs is the figure (target: the readers slow the run by
at most 10 %). Every run's physics metrics must equal the run without readers', and none may fault.

    .venv/bin/python bench/bench_outside_readers.py [--duration S] [--pairs N] [--multi-process]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

from timing import console_json

SLOWDOWN_TARGET = 0.10
TOPICS = ("energy/power", "storage/state", "storage/bus", "quarter_car/state", "linkage/state")
READERS = 10

READERS_SCRIPT = """
import sys, time
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy
from suspension_regen.nodes.interfaces import STEP_TOPICS

names = sys.argv[1].split(",")
types = {topic.name: topic.type for topic in STEP_TOPICS}
qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
rclpy.init()
received = [0]
def count(_message):
    received[0] += 1
nodes = []
for index in range(int(sys.argv[2])):
    node = rclpy.create_node(f"outside_reader_{index}", namespace="/outside")
    for name in names:
        node.create_subscription(types[name], f"/suspension/{name}", count, qos)
    nodes.append(node)
executor = EventsExecutor()
for node in nodes[len(nodes) - int(sys.argv[3]):]:  # the others never spin
    executor.add_node(node)
print("ready", flush=True)
try:
    while rclpy.ok():
        executor.spin_once(timeout_sec=0.05)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
"""


def run(duration_s: float, mode: list[str]) -> dict[str, float]:
    """A lockstep run's printed metrics (a fault ends the benchmark)."""
    return console_json(["run", "--json", "--no-record", "--duration", f"{duration_s}", *mode])


def physics(metrics: dict[str, float]) -> dict[str, float]:
    from suspension_regen.graph.monitor import RUN_FACTS

    return {key: value for key, value in metrics.items() if key not in RUN_FACTS}


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="lockstep drive (s)")
    parser.add_argument("--pairs", type=int, default=3, help="runs without and with readers")
    parser.add_argument(
        "--multi-process", action="store_true", help="one process per node (default: one process)"
    )
    parser.add_argument(
        "--spinning", type=int, default=READERS - 1, help="readers that spin (the rest never do)"
    )
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    mode = ["--multi-process"] if args.multi_process else []
    ratios, alone, beside = [], [], []
    reference = None
    for _ in range(max(1, args.pairs)):
        without = run(args.duration, mode)
        readers = subprocess.Popen(
            [
                sys.executable,
                "-c",
                READERS_SCRIPT,
                ",".join(TOPICS),
                str(READERS),
                str(args.spinning),
            ],
            stdout=subprocess.PIPE,
            text=True,
        )
        try:
            assert readers.stdout is not None and readers.stdout.readline().strip() == "ready"
            time.sleep(1.0)  # discovery
            with_readers = run(args.duration, mode)
        finally:
            readers.terminate()
            readers.wait()
        reference = reference or physics(without)
        if physics(without) != reference or physics(with_readers) != reference:
            raise SystemExit("outside readers changed the run's metrics")
        alone.append(without["real_time_factor"])
        beside.append(with_readers["real_time_factor"])
        ratios.append(with_readers["real_time_factor"] / without["real_time_factor"])
    ratio = statistics.median(ratios)
    slowdown = 1.0 - ratio
    print(
        f"{'one process' if mode else 'one process per node'}, {args.duration:g} s lockstep,"
        f" {READERS} readers on each of {', '.join(TOPICS)} ({args.spinning} spin)"
    )
    print(
        f"  real-time factor alone {statistics.median(alone):.2f} x, beside the readers"
        f" {statistics.median(beside):.2f} x; ratio (median of {len(ratios)} pairs) {ratio:.3f}:"
        f" slowdown {100 * slowdown:.1f} % (target at most {100 * SLOWDOWN_TARGET:.0f} %:"
        f" {'met' if slowdown <= SLOWDOWN_TARGET else 'MISSED'}); metrics unchanged, no fault"
    )


if __name__ == "__main__":
    main()
