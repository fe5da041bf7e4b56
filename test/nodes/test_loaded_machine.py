"""A busy machine is not a dead node: lockstep runs beside two CPU-bound processes that this test
starts itself (busy for the whole run, at the same priority) finish correctly, only slower:
exit 0, the physics equal to ``simulate`` to 1e-6, no fault. The run that once failed here was a
2 s vehicle run whose final wait for the nodes' energy reports hit a 1 s wall-clock rule."""

import json
import subprocess
import sys

import pytest
from test_graph import TIMEOUT_S, assert_metrics_equal, run_command
from test_vehicle_graph import vehicle_run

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


@pytest.mark.parametrize("mode", [[], ["--single-process"]], ids=["multi-process", "single"])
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


def test_a_vehicle_run_on_a_loaded_machine_finishes_correctly(two_busy_cores, tmp_path):
    graph = vehicle_run("--duration", "2", "--record", str(tmp_path / "vehicle"))
    assert_metrics_equal(graph, simulate_vehicle(load_vehicle(None, [], 2.0)).metrics)
