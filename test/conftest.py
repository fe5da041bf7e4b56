"""Test-wide isolation (DDS on loopback, a ROS domain of this run's own) and shared fixtures."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 101))


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels():
    """Every block's compiled step and ``simulate``'s loop loaded before the first test: on a fresh
    checkout they compile here, once, in one process, rather than in the first tests' node
    processes at once (each of which would wait for the others' compiles)."""
    from suspension_regen.blocks import warm_up
    from suspension_regen.config import NODE_NAMES, resolve
    from suspension_regen.simulation import simulate

    config = resolve(None, [], 0.01)
    for block in NODE_NAMES:
        warm_up(config, block)
    simulate(config)


def default_signal_dispositions() -> None:
    """``preexec_fn`` of a child a test signals: SIGINT and SIGTERM as a terminal's child has them,
    whatever this test run inherited (a background job of a shell ignores SIGINT).
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def cli(*args, cwd=None, timeout=300, env=None):
    """The ``suspension-regen`` command in a child process (``env`` adds to its environment)."""
    return subprocess.run(
        [sys.executable, "-m", "suspension_regen.cli", *args],
        check=False,
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
        env=None if env is None else {**os.environ, **env},
    )


def refused_in_one_line(capsys, *arguments):
    """The one line of the parser's refusal of ``suspension-regen ARGUMENTS`` (in this process),
    after checking it exits 2 with nothing else on stderr."""
    from suspension_regen.cli import main

    with pytest.raises(SystemExit) as leaving:
        main(list(arguments))
    assert leaving.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.fixture
def ros_node():
    """A plain rclpy node of the test's own, outside the graph, and its executor."""
    import rclpy
    import rclpy.executors

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("outside_observer", context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=context)


FAULTS = Path(__file__).parent / "faults"


def faulty_run(block, *arguments, cwd, env=None):
    """The CLI with one block's step returning NaN from step 40 on (``test/faults``, loaded at
    start-up by every Python process the command starts); ``env`` adds to its environment."""
    return subprocess.run(
        [sys.executable, "-m", "suspension_regen.cli", *arguments],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
        cwd=cwd,
        stdin=subprocess.DEVNULL,
        env={
            **os.environ,
            "PYTHONPATH": os.pathsep.join([str(FAULTS), os.environ.get("PYTHONPATH", "")]),
            "SUSPENSION_REGEN_TEST_FAULT": block,
            **(env or {}),
        },
    )


@pytest.fixture(scope="module")
def threaded_cluster():
    """A Dask cluster of two single-threaded workers in this process; its scheduler's address."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        yield cluster.scheduler_address


RECORDED_RATE_HZ = 500.0
RECORDED_DURATION_S = 1.0
RECORDED_STEPS = round(RECORDED_RATE_HZ * RECORDED_DURATION_S)
"""The recorded run's rate, length and steps (``recorded``)."""


def slow_recorded_run(bag: str) -> list[str]:
    """A minute's single-process real-time drive at 100 Hz, recorded in ``bag``: long enough to
    be cut off by the test.
    """
    return [
        *[sys.executable, "-m", "suspension_regen.cli", "run", "--single-process", "--realtime"],
        *["--duration", "60", "--set", "sim.rate_hz=100.0", "--record", bag],
    ]


@pytest.fixture(scope="session")
def recorded(tmp_path_factory):
    """One recorded single-process run (the bag) and the metrics it printed, for every test that
    reads a recording."""
    from suspension_regen.graph.monitor import RUN_FACTS

    where = tmp_path_factory.mktemp("recorded")
    done = cli(
        "run",
        "--single-process",
        "--duration",
        str(RECORDED_DURATION_S),
        "--set",
        f"sim.rate_hz={RECORDED_RATE_HZ}",
        "--record",
        "bag",
        "--json",
        cwd=where,
    )
    assert done.returncode == 0, done.stderr
    printed = json.loads(done.stdout)
    assert set(RUN_FACTS[:3]) <= printed.keys()
    return where / "bag", {key: value for key, value in printed.items() if key not in RUN_FACTS}
