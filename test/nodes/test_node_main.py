"""A block node's own process (``node_main.run_node``): a bad parameter ends it with one line and
status 2; SIGINT or SIGTERM while it waits for its inputs ends it at once with status 0, its
participant's shared memory released."""

import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import default_signal_dispositions


def node_process(*parameters):
    return subprocess.Popen(
        [sys.executable, "-m", "suspension_regen.nodes.quarter_car", "--ros-args"]
        + [argument for parameter in parameters for argument in ("-p", parameter)],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"},
        preexec_fn=default_signal_dispositions,
    )


def test_a_bad_parameter_ends_the_node_with_one_line_and_status_2():
    child = node_process("body_mass_kg:=-5.0")
    _, stderr = child.communicate(timeout=60)
    assert child.returncode == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("quarter_car: error:") and "body_mass_kg" in lines[0]


@pytest.mark.parametrize("signal_number", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_ends_a_waiting_node_at_once(signal_number):
    child = node_process()
    time.sleep(4.0)  # up, configured (its kernels loaded), waiting for the road
    assert child.poll() is None, child.communicate()
    sent = time.monotonic()
    child.send_signal(signal_number)
    child.communicate(timeout=10)
    assert time.monotonic() - sent < 2.0
    assert child.returncode == 0
