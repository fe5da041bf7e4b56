"""A busy machine is not a dead node: lockstep runs beside two CPU-bound processes that this test
starts itself (busy for the whole run, at the same priority) finish correctly, only slower:
exit 0, the physics equal to ``simulate`` to 1e-6, no fault. The run that once failed here was a
2 s vehicle run whose final wait for the nodes' energy reports hit a 1 s wall-clock rule; a later
one lost messages because its launcher, slowed by the load, fell behind the nodes by more than
each writer keeps (the road now waits for the launcher's run monitor)."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from graph_runs import (
    TIMEOUT_S,
    assert_metrics_equal,
    run_command,
    vehicle_run,
    wait_until_stepping,
)

from suspension_regen.config import resolve
from suspension_regen.simulation import simulate
from suspension_regen.vehicle import load_vehicle, simulate_vehicle

pytestmark = [pytest.mark.graph, pytest.mark.slow]

HOG = "import time\nend = time.monotonic() + 600\nwhile time.monotonic() < end:\n    pass\n"


@pytest.fixture
def two_busy_cores():
    """Two processes spinning on the CPU until the test ends."""
    hogs = [subprocess.Popen([sys.executable, "-c", HOG]) for _ in range(2)]
    yield
    for hog in hogs:
        hog.kill()
        hog.wait()


@pytest.mark.parametrize("mode", [["--multi-process"], []], ids=["multi-process", "single"])
def test_a_lockstep_run_on_a_loaded_machine_finishes_correctly(two_busy_cores, mode):
    done = subprocess.run(
        run_command("--json", "--duration", "10", *mode),
        check=False,
        capture_output=True,
        text=True,
        timeout=10 * TIMEOUT_S,
    )
    assert done.returncode == 0, done.stderr
    assert_metrics_equal(json.loads(done.stdout), simulate(resolve(None, duration_s=10.0)).metrics)


@pytest.mark.parametrize("mode", [["--multi-process"], []], ids=["multi-process", "single"])
def test_a_vehicle_run_on_a_loaded_machine_finishes_correctly(two_busy_cores, tmp_path, mode):
    graph = vehicle_run("--duration", "2", "--record", str(tmp_path / "vehicle"), *mode)
    assert_metrics_equal(graph, simulate_vehicle(load_vehicle(None, [], 2.0)).metrics)


CPU_CGROUPS = Path("/sys/fs/cgroup/cpu")


@pytest.fixture
def cpu_quota():
    """A cgroup (v1 ``cpu``) of the test's own that holds its processes to 15 % of one core."""
    group = CPU_CGROUPS / f"suspension_regen_test_{os.getpid()}"
    try:
        group.mkdir()
        (group / "cpu.cfs_period_us").write_text("100000")
        (group / "cpu.cfs_quota_us").write_text("15000")
    except OSError as error:
        pytest.skip(f"no cpu cgroup of the test's own here ({error})")
    yield group
    for _ in range(50):
        try:
            group.rmdir()
            break
        except OSError:
            time.sleep(0.1)


def test_a_launcher_slowed_to_a_crawl_loses_nothing_and_the_graph_waits_for_it(cpu_quota, tmp_path):
    """The launcher's process (its run monitor and recorder) gets 15 % of a core once its nodes
    step, as on a loaded machine where it has far more to do than any node: the nodes, left
    free, would run thousands of steps ahead of it, past what each writer keeps, and the run
    lost messages. The road waits for the monitor instead, and the run finishes correctly."""
    process = subprocess.Popen(
        [
            *(sys.executable, "-m", "suspension_regen.cli", "run", "--multi-process", "--json"),
            *("--duration", "5", "--record", str(tmp_path / "slowed")),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        wait_until_stepping()
        (cpu_quota / "cgroup.procs").write_text(str(process.pid))
        out, err = process.communicate(timeout=TIMEOUT_S)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert process.returncode == 0, err
    assert_metrics_equal(json.loads(out), simulate(resolve(None, duration_s=5.0)).metrics)
