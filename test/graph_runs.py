"""What the graph's tests share: the ``run`` command line and a vehicle run's metrics, a run's
physics metrics compared with the offline runner's, waiting for a graph to step (watched by an
observer that is gone again), and timing a run's end after a signal."""

import json
import math
import os
import subprocess
import sys
import time

import pytest
import rclpy
import rclpy.executors
from geometry_msgs.msg import PointStamped

from suspension_regen.graph.monitor import RUN_FACTS

TIMEOUT_S = 240


MULTI_PROCESS = "--multi-process"
"""A run with one process per node (the default is one process)."""


def run_command(*args):
    return [sys.executable, "-m", "suspension_regen.cli", "run", "--no-record", *args]


def flat(metrics, prefix=""):
    for key, value in metrics.items():
        if isinstance(value, dict):
            yield from flat(value, prefix + key + ".")
        else:
            yield prefix + key, value


def physics(metrics):
    """A run's metrics without its run facts (how long it took, how late its steps were)."""
    return {key: value for key, value in metrics.items() if key not in RUN_FACTS}


def assert_metrics_equal(graph, offline, rel=1e-6):
    """The physics metrics agree; the graph's run facts (``RUN_FACTS``) are its own."""
    graph = {key: value for key, value in flat(graph) if key not in RUN_FACTS}
    offline = dict(flat(offline))
    assert graph.keys() == offline.keys()
    for key, expected in offline.items():
        if isinstance(expected, float) and math.isfinite(expected):
            assert graph[key] == pytest.approx(expected, rel=rel, abs=1e-12), key
        else:
            assert graph[key] == expected, key


def spin_until(executor, condition, timeout_s):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not condition():
        executor.spin_once(timeout_sec=0.05)
    return condition()


def wait_for_running(executor, node, namespace="/suspension"):
    profiles: list[PointStamped] = []
    node.create_subscription(PointStamped, f"{namespace}/road/profile", profiles.append, 10)
    assert spin_until(executor, lambda: len(profiles) > 5, 120), "the graph did not start"
    return profiles


def wait_until_stepping(namespace="/suspension"):
    """Until a graph under ``namespace`` steps, watched by an observer of this test's own that is
    gone again when it returns (so no outside reader stays matched)."""
    context = rclpy.Context()
    rclpy.init(context=context)
    observer = rclpy.create_node("outside_observer", context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(observer)
    try:
        wait_for_running(executor, observer, namespace)
    finally:
        executor.shutdown()
        observer.destroy_node()
        rclpy.shutdown(context=context)


def signalled(process, pid, how):
    """Send ``how`` to process ``pid`` (a node of the run ``process``, or an outside node) and
    wait for the run to end: its stderr and how long after the signal it ended."""
    os.kill(pid, how)
    hit = time.monotonic()
    _, err = process.communicate(timeout=60)
    return err, time.monotonic() - hit


def vehicle_run(*args, vehicle=None):
    """``run --vehicle [FILE] --json ARGS``'s printed metrics."""
    chosen = [] if vehicle is None else [str(vehicle)]
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "suspension_regen.cli",
            "run",
            "--vehicle",
            *chosen,
            "--json",
            *args,
        ],
        check=False,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)
