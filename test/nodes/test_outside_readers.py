"""Outside readers cost the graph nothing and lose it nothing (issue 24, item 3): ten subscribers
on every energy and state topic (reliable, keep_last 10), one of which never spins, leave a
lockstep run's metrics equal to ``simulate`` and raise no fault; a reader that joins late gets
what the topics' QoS promises (reliable, transient local, the last 1000 steps). What the readers
cost in speed is measured in ``bench/bench_outside_readers.py``, not here."""

import json
import subprocess
import sys
import time
from typing import Any

import pytest
from graph_runs import TIMEOUT_S, assert_metrics_equal, run_command, spin_until

from suspension_regen.config import resolve
from suspension_regen.nodes.interfaces import HISTORY_DEPTH, STEP_QOS, STEP_TOPICS
from suspension_regen.simulation import simulate

pytestmark = pytest.mark.graph

TOPICS = ("energy/power", "storage/state", "storage/bus", "quarter_car/state", "linkage/state")
READERS = """
import sys
import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from suspension_regen.nodes.interfaces import STEP_TOPICS

types = {topic.name: topic.type for topic in STEP_TOPICS}
qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
rclpy.init()
nodes = [rclpy.create_node(f"outside_reader_{index}", namespace="/outside") for index in range(10)]
for node in nodes:
    for name in sys.argv[1].split(","):
        node.create_subscription(types[name], f"/suspension/{name}", lambda message: None, qos)
executor = EventsExecutor()
for node in nodes[1:]:  # the first never spins
    executor.add_node(node)
print("ready", flush=True)
try:
    while rclpy.ok():
        executor.spin_once(timeout_sec=0.05)
except KeyboardInterrupt:
    pass
"""


def test_ten_outside_readers_one_never_spinning_change_nothing_and_raise_no_fault():
    readers = subprocess.Popen(
        [sys.executable, "-c", READERS, ",".join(TOPICS)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert readers.stdout is not None and readers.stdout.readline().strip() == "ready"
        for mode in (["--multi-process"], []):
            done = subprocess.run(
                run_command("--json", "--duration", "3", *mode),
                check=False,
                capture_output=True,
                text=True,
                timeout=TIMEOUT_S,
            )
            assert done.returncode == 0, done.stderr
            assert_metrics_equal(
                json.loads(done.stdout), simulate(resolve(None, duration_s=3.0)).metrics
            )
    finally:
        readers.terminate()
        readers.wait()


@pytest.mark.parametrize("mode", [["--multi-process"], []], ids=["multi", "single"])
def test_a_late_joining_reader_gets_the_history_the_qos_promises(ros_node, mode):
    """A reader with the topics' own QoS joins a real-time drive after it has stepped: it is
    handed every step from the first (fewer than the writers' 1000 kept), in order, and then
    the live ones. In one process the writers publish on DDS only once a reader matches, having
    kept the history meanwhile (``nodes.transport.HeldWriter``)."""
    node, executor = ros_node
    process = subprocess.Popen(
        run_command("--duration", "8", "--realtime", "--set", "sim.rate_hz=100.0", *mode),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        clock: list[object] = []
        node.create_subscription(
            next(t.type for t in STEP_TOPICS if t.name == "/clock"), "/clock", clock.append, 10
        )
        assert spin_until(executor, lambda: len(clock) > 300, 120), "the drive did not step"
        power_type = next(t.type for t in STEP_TOPICS if t.name == "energy/power")
        late: list[Any] = []
        node.create_subscription(power_type, "/suspension/energy/power", late.append, STEP_QOS)
        joined_at = len(clock)
        assert spin_until(executor, lambda: len(late) >= joined_at, 30)
        time.sleep(0.5)
        executor.spin_once(timeout_sec=0.1)
    finally:
        _, err = process.communicate(timeout=TIMEOUT_S)
    assert process.returncode == 0, err
    stamps = [m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for m in late]
    steps = [round(stamp / 1e7) for stamp in stamps]
    assert steps[0] <= 1, steps[:5]
    assert steps == list(range(steps[0], steps[0] + len(steps))), "a step was lost or repeated"
    assert len(steps) >= joined_at - 2
    assert joined_at < HISTORY_DEPTH
