"""A block node's own process (``node_main.run_node``): a bad parameter ends it with one line
naming the key and status 2; SIGINT or SIGTERM while it waits for its inputs ends it at once,
with status 0."""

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


@pytest.mark.parametrize(
    ("node", "arguments", "says"),
    [
        ("road_profile", ["-p", "grade:=Z"], "road_profile.grade: 'Z' is not allowed"),
        (
            "road_profile",
            ["-p", "speed_kmh:=50"],
            "road_profile.speed_kmh: int 50 has the wrong type",
        ),
        (
            "rectifier_supercap",
            ["-p", "initial_voltage_v:=60.0"],
            "is above rectifier_supercap.rated_voltage_v",
        ),
        ("quarter_car", ["-p", "sim.rate_hz:=nan"], "sim.rate_hz: nan is not a finite number"),
    ],
)
def test_a_node_started_with_invalid_parameters_exits_2_naming_the_key(node, arguments, says):
    done = subprocess.run(
        [sys.executable, "-m", f"suspension_regen.nodes.{node}", "--ros-args", *arguments],
        check=False,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2
    assert says in done.stderr and done.stderr.strip().count("\n") == 0, done.stderr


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
