"""``recover``: a bag whose recorder was killed turned into a readable one, losing under a
second."""

import subprocess
import time
from typing import Any

import pytest
from conftest import cli, slow_recorded_run
from rosbags.highlevel import AnyReader

pytestmark = pytest.mark.graph


def test_recover_after_sigkill_loses_under_a_second(tmp_path, ros_node):
    from rosgraph_msgs.msg import Clock

    node, executor = ros_node
    clocks: list[float] = []

    def on_clock(message: Any) -> None:
        clocks.append(message.clock.sec + 1e-9 * message.clock.nanosec)

    node.create_subscription(Clock, "/clock", on_clock, 10)
    process = subprocess.Popen(
        slow_recorded_run("killed"),
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and (not clocks or clocks[-1] < 4.0):
            executor.spin_once(timeout_sec=0.02)
    finally:
        process.kill()
        process.wait(timeout=30)
    live_s = clocks[-1]
    done = cli("recover", str(tmp_path / "killed"), "-o", str(tmp_path / "saved"))
    assert done.returncode == 3, done.stderr
    with AnyReader([tmp_path / "saved"]) as reader:
        clock = next(c for c in reader.connections if c.topic == "/clock")
        last_s = max(timestamp for _, timestamp, _ in reader.messages(connections=[clock])) / 1e9
    assert live_s - 1.0 <= last_s <= live_s + 0.5
    complete = cli("recover", str(tmp_path / "saved"), "-o", str(tmp_path / "again"))
    assert complete.returncode == 0
    nothing = tmp_path / "junk.mcap"
    nothing.write_text("junk\n")
    assert cli("recover", str(nothing), "-o", str(tmp_path / "none")).returncode == 1
    assert not (tmp_path / "none").exists()
