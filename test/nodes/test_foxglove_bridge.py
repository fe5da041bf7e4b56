"""The Foxglove bridge at the protocol level: a WebSocket client speaking ``foxglove.sdk.v1``
against ``run --foxglove`` (the Foxglove app itself is not available here)."""

import asyncio
import os
import struct
import subprocess
import sys

import pytest
from conftest import default_signal_dispositions
from foxglove_client import MESSAGE_DATA, TIME, bridge_address, listening_hosts, session, start_run

from suspension_regen.recording.bag import full_definition

pytestmark = pytest.mark.graph


def test_the_bridge_relays_the_graphs_messages_unchanged_with_their_time(tmp_path):
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    namespace = f"/fox_{os.getpid()}"
    process = start_run(namespace, "--duration", "30", "--realtime", "--set", "sim.rate_hz=100.0")
    try:
        address = bridge_address(process)
        port = int(address.rsplit(":", 1)[1])
        assert listening_hosts(port) and set(listening_hosts(port)) == {"0100007F"}
        state = f"{namespace}/quarter_car/state"
        info, channels, frames = asyncio.run(
            session(
                address,
                [state, "/clock", "/diagnostics"],
                400,
                advertised=[f"{namespace}/linkage/force", f"{namespace}/storage/state"],
            )
        )
    finally:
        process.send_signal(2)
        process.communicate(timeout=60)
    assert info["op"] == "serverInfo" and "time" in info["capabilities"]
    assert {f"{namespace}/linkage/force", f"{namespace}/storage/state", "/diagnostics"} <= set(
        channels
    )
    for channel in channels.values():
        assert channel["encoding"] == "cdr" and channel["schemaEncoding"] == "ros2msg"
        assert channel["schema"] == full_definition(channel["schemaName"])
    assert channels[state]["schemaName"] == "sensor_msgs/msg/JointState"
    data = [frame for kind, frame in frames if kind == MESSAGE_DATA]
    subscription_of = {0: JointState}
    stamps = []
    for frame in data:
        subscription, log_time = struct.unpack_from("<IQ", frame, 1)
        payload = frame[13:]
        if subscription in subscription_of:
            message = deserialize_message(payload, JointState)
            stamp = message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec
            assert log_time == stamp
            assert message.name and len(message.position) == len(message.name)
            stamps.append(stamp)
    assert stamps == sorted(stamps) and len(stamps) >= 10
    from diagnostic_msgs.msg import DiagnosticArray

    bridge_status = [
        status
        for frame in data
        if struct.unpack_from("<I", frame, 1)[0] == 2
        for status in deserialize_message(frame[13:], DiagnosticArray).status
        if status.name == f"{namespace}/foxglove_bridge"
    ]
    assert bridge_status, "the bridge reports on /diagnostics"
    reports = [{kv.key: kv.value for kv in status.values} for status in bridge_status]
    assert all(report["errors"] == "0" for report in reports)
    assert max(int(report.get(f"relayed {state}", "0")) for report in reports) > 0
    times = [struct.unpack_from("<Q", frame, 1)[0] for kind, frame in frames if kind == TIME]
    assert times and times == sorted(times)
    assert process.returncode in (0, 130)
    leftover = subprocess.run(
        ["pgrep", "-f", "suspension_regen.nodes.foxglove_bridge"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert leftover.stdout == ""


def test_a_replay_is_relayed_with_the_bags_own_bytes(tmp_path):
    from suspension_regen.tools.replay import load_messages

    recorded = subprocess.run(
        [
            *[sys.executable, "-m", "suspension_regen.cli", "run", "--single-process"],
            *["--duration", "2", "--set", "sim.rate_hz=100.0", "--record", "bag"],
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert recorded.returncode == 0, recorded.stderr
    state = "/suspension/quarter_car/state"
    _, messages = load_messages(tmp_path / "bag", [state])
    in_bag = {data: log_time for _, log_time, data in messages}
    process = subprocess.Popen(
        [
            *[sys.executable, "-m", "suspension_regen.cli", "replay", str(tmp_path / "bag")],
            *["--loop", "--foxglove", "0"],
        ],
        preexec_fn=default_signal_dispositions,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        address = bridge_address(process)
        _, channels, frames = asyncio.run(session(address, [state], 50))
    finally:
        process.send_signal(2)
        process.communicate(timeout=60)
    assert channels[state]["schema"] == full_definition("sensor_msgs/msg/JointState")
    relayed = [frame for kind, frame in frames if kind == MESSAGE_DATA]
    assert len(relayed) >= 50
    for frame in relayed:
        log_time = struct.unpack_from("<Q", frame, 5)[0]
        assert frame[13:] in in_bag
        stamp_s, stamp_ns = struct.unpack_from("<iI", frame, 13 + 4)
        assert log_time == stamp_s * 1_000_000_000 + stamp_ns
    assert process.returncode in (0, 130)
