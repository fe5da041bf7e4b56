"""``replay``: the recording published as recorded, each topic under its recorded QoS; an
unknown topic refused."""

import subprocess
import sys
import time
from typing import Any, cast

import pytest
from conftest import RECORDED_STEPS, cli
from rosbags.highlevel import AnyReader

pytestmark = pytest.mark.graph


def test_replay_publishes_the_recording_as_recorded(recorded, ros_node):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import BatteryState

    bag, _ = recorded
    with AnyReader([bag]) as reader:
        connection = next(c for c in reader.connections if c.topic == "/suspension/storage/state")
        recorded_voltages = [
            cast(Any, reader.deserialize(raw, c.msgtype)).voltage
            for c, _, raw in reader.messages(connections=[connection])
        ]
    node, executor = ros_node
    states: list[BatteryState] = []
    clocks: list[Any] = []
    qos = QoSProfile(
        depth=2000,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )
    node.create_subscription(BatteryState, "/suspension/storage/state", states.append, qos)
    node.create_subscription(Clock, "/clock", clocks.append, qos)
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "suspension_regen.cli",
            "replay",
            str(bag),
            "--rate",
            "2",
            "--delay",
            "5",
            "--topics",
            "/suspension/storage/state",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 120
        while process.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for _ in range(40):
            executor.spin_once(timeout_sec=0.05)
    finally:
        out, err = process.communicate(timeout=60)
    assert process.returncode == 0, err
    assert f"replayed {RECORDED_STEPS} messages" in out
    assert [s.voltage for s in states] == recorded_voltages
    stamps = [c.clock.sec + 1e-9 * c.clock.nanosec for c in clocks]
    assert len(stamps) == RECORDED_STEPS and stamps == sorted(stamps)


def test_replay_refuses_an_unknown_topic(recorded):
    bag, _ = recorded
    done = cli("replay", str(bag), "--topics", "/nowhere")
    assert done.returncode == 2 and "no topic /nowhere in the bag" in done.stderr


def test_replay_offers_each_topic_its_recorded_qos():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    from suspension_regen.recording.bag import qos_yaml
    from suspension_regen.tools.replay import recorded_qos

    step = recorded_qos(qos_yaml(reliable=True, transient_local=True, depth=1000))
    assert (step.reliability, step.durability, step.depth) == (
        ReliabilityPolicy.RELIABLE,
        DurabilityPolicy.TRANSIENT_LOCAL,
        1000,
    )
    sensor = recorded_qos("- history: 1\n  depth: 5\n  reliability: 2\n  durability: 2\n")
    assert (sensor.reliability, sensor.durability, sensor.depth) == (
        ReliabilityPolicy.BEST_EFFORT,
        DurabilityPolicy.VOLATILE,
        5,
    )
    for unknown in ("", "not: [a, list", "- reliability: sometimes\n"):
        fallback = recorded_qos(unknown)
        assert (fallback.reliability, fallback.durability, fallback.depth) == (
            ReliabilityPolicy.RELIABLE,
            DurabilityPolicy.VOLATILE,
            10,
        )
