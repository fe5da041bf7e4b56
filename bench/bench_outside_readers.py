"""Benchmark: what outside readers cost a lockstep run, against the same run without them.

Another stack subscribes to the graph's energy and state topics: ten subscribers on each (reliable,
keep_last 10, typed messages as a user's node takes them), in one process of their own; nine
spin, one never does (``--spinning 0``: none spins, which leaves the publishers' own cost of
the extra readers). Each pair of runs (without, then with the readers) gives the ratio of their
real-time factors; the median over the pairs is the figure (target: the readers slow the run by
at most 10 %). Every run's physics metrics must equal the run without readers', and none may fault.
The spinning readers say what share of the messages published to them they took, so that a run
the readers matched late, or could not keep up with, is seen for what it measured.

With ``--realtime`` the runs are paced to the wall clock instead, and the figure is their late
steps beside the readers (target, as for any real-time run: at most 0.1 %).

    .venv/bin/python bench/bench_outside_readers.py [--duration S] [--pairs N] [--multi-process]
                                                   [--realtime]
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
print(received[0], flush=True)
"""


def run(duration_s: float, mode: list[str]) -> dict[str, float]:
    """A run's printed metrics (a fault ends the benchmark)."""
    return console_json(["run", "--json", "--no-record", "--duration", f"{duration_s}", *mode])


def physics(metrics: dict[str, float]) -> dict[str, float]:
    from suspension_regen.graph.monitor import RUN_FACTS

    return {key: value for key, value in metrics.items() if key not in RUN_FACTS}


def cpu_seconds(pid: int) -> float:
    """User and system CPU seconds process ``pid`` has used so far."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="lockstep drive (s)")
    parser.add_argument("--pairs", type=int, default=3, help="runs without and with readers")
    parser.add_argument(
        "--multi-process", action="store_true", help="one process per node (default: one process)"
    )
    parser.add_argument(
        "--spinning", type=int, default=READERS - 1, help="readers that spin (the rest never do)"
    )
    parser.add_argument("--realtime", action="store_true", help="runs paced to the wall clock")
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    mode = ["--multi-process"] if args.multi_process else []
    pace = ["--realtime"] if args.realtime else []
    ratios, alone, beside, readers_cpu, taken = [], [], [], [], []
    reference = None
    for _ in range(max(1, args.pairs)):
        without = run(args.duration, [*mode, *pace])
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
            cpu_before, wall_before = cpu_seconds(readers.pid), time.monotonic()
            with_readers = run(args.duration, [*mode, *pace])
            readers_cpu.append(
                (cpu_seconds(readers.pid) - cpu_before) / (time.monotonic() - wall_before)
            )
        finally:
            readers.terminate()
            received = readers.communicate(timeout=30)[0].split()
        published = len(TOPICS) * args.spinning * with_readers["steps"]
        if received and published:
            taken.append(int(received[-1]) / published)
        reference = reference or physics(without)
        if physics(without) != reference or physics(with_readers) != reference:
            raise SystemExit("outside readers changed the run's metrics")
        figure = "late_step_fraction" if args.realtime else "real_time_factor"
        alone.append(without[figure])
        beside.append(with_readers[figure])
        ratios.append(with_readers["real_time_factor"] / without["real_time_factor"])
    print(
        f"{'one process per node' if mode else 'one process'}, {args.duration:g} s"
        f" {'real time' if args.realtime else 'lockstep'}, {READERS} readers on each of"
        f" {', '.join(TOPICS)} ({args.spinning} spin)"
    )
    if args.realtime:
        late = max(beside)
        print(
            f"  late steps alone {100 * statistics.median(alone):.3f} %, beside the readers"
            f" {100 * statistics.median(beside):.3f} % (worst {100 * late:.3f} %; target at most"
            f" 0.1 %: {'met' if late <= 0.001 else 'MISSED'}); metrics unchanged, no fault"
        )
    else:
        ratio = statistics.median(ratios)
        slowdown = 1.0 - ratio
        print(
            f"  real-time factor alone {statistics.median(alone):.2f} x, beside the readers"
            f" {statistics.median(beside):.2f} x; ratio (median of {len(ratios)} pairs)"
            f" {ratio:.3f}: slowdown {100 * slowdown:.1f} % (target at most"
            f" {100 * SLOWDOWN_TARGET:.0f} %:"
            f" {'met' if slowdown <= SLOWDOWN_TARGET else 'MISSED'}); metrics unchanged, no fault"
        )
    print(
        f"  the readers' own process took {statistics.median(readers_cpu):.2f} CPU seconds a"
        f" second meanwhile (of the machine's {os.cpu_count()}), taking the graph's messages"
    )
    if taken:
        print(
            f"  the {args.spinning} spinning readers took {100 * statistics.median(taken):.1f} % of"
            " the messages the run published to them (keep_last 10: a reader that falls behind"
            " loses the oldest)"
        )


if __name__ == "__main__":
    main()
