"""The Foxglove bridge at the protocol level: a WebSocket client speaking ``foxglove.sdk.v1``
against ``run --foxglove`` (the Foxglove app itself is not available here)."""

import asyncio
import json
import os
import struct
import subprocess
import sys
import time

import pytest
import websockets
from conftest import default_signal_dispositions
from websockets.typing import Subprotocol

from suspension_regen.recording.bag import full_definition

pytestmark = pytest.mark.graph
PROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA, TIME = 1, 2


def start_run(namespace, *args):
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "suspension_regen.cli",
            "run",
            "--no-record",
            "--namespace",
            namespace,
            "--foxglove",
            "0",
            *args,
        ],
        preexec_fn=default_signal_dispositions,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def bridge_address(process):
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        line = process.stderr.readline()
        if line.startswith("foxglove: ws://"):
            return line.split(" ", 1)[1].strip()
        if not line and process.poll() is not None:
            break
    raise AssertionError("the bridge never announced its address")


def listening_hosts(port):
    """Local addresses of the TCP sockets listening on ``port`` (from /proc/net/tcp)."""
    hosts = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        with open(table) as handle:
            for line in list(handle)[1:]:
                local, state = line.split()[1], line.split()[3]
                address, local_port = local.split(":")
                if state == "0A" and int(local_port, 16) == port:
                    hosts.append(address)
    return hosts


async def session(address, topics, frames_wanted, advertised=()):
    """Wait until ``topics`` and ``advertised`` are advertised (the bridge discovers the graph's
    topics one by one), subscribe to ``topics`` and read ``frames_wanted`` message frames."""
    async with websockets.connect(address, subprotocols=[Subprotocol(PROTOCOL)]) as client:
        info = json.loads(await client.recv())
        channels: dict[str, dict] = {}
        deadline = time.monotonic() + 30
        while not {*topics, *advertised} <= set(channels) and time.monotonic() < deadline:
            message = json.loads(await asyncio.wait_for(client.recv(), 30))
            if message["op"] == "advertise":
                channels.update({c["topic"]: c for c in message["channels"]})
        await client.send(
            json.dumps(
                {
                    "op": "subscribe",
                    "subscriptions": [
                        {"id": index, "channelId": channels[topic]["id"]}
                        for index, topic in enumerate(topics)
                    ],
                }
            )
        )
        frames: list[tuple[int, bytes]] = []
        while len([f for f in frames if f[0] == MESSAGE_DATA]) < frames_wanted:
            frame = await asyncio.wait_for(client.recv(), 30)
            if isinstance(frame, bytes):
                frames.append((frame[0], frame))
        return info, channels, frames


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


async def parameter_session(address, namespace):
    speed = f"{namespace}/road_profile.speed_kmh"
    async with websockets.connect(address, subprotocols=[Subprotocol(PROTOCOL)]) as client:
        info = json.loads(await client.recv())

        async def reply(op, request_id):
            while True:
                message = await asyncio.wait_for(client.recv(), 30)
                if isinstance(message, str):
                    parsed = json.loads(message)
                    if parsed["op"] == op and parsed.get("id", request_id) == request_id:
                        return parsed

        async def get(names, request_id):
            await client.send(
                json.dumps({"op": "getParameters", "parameterNames": names, "id": request_id})
            )
            found = await reply("parameterValues", request_id)
            return {p["name"]: p.get("value") for p in found["parameters"]}

        from suspension_regen.config import NODE_NAMES

        nodes = {f"{namespace}/{name}" for name in NODE_NAMES}
        everything: dict = {}
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:  # until every node's services are discovered
            everything = await get([], f"all-{time.monotonic()}")
            if {name.split(".", 1)[0] for name in everything} >= nodes:
                break
            await asyncio.sleep(0.5)
        before = await get([speed], "one")
        await client.send(
            json.dumps(
                {"op": "setParameters", "parameters": [{"name": speed, "value": 60.0}], "id": "s"}
            )
        )
        set_reply = await reply("parameterValues", "s")
        after = await get([speed], "two")
        await client.send(
            json.dumps(
                {"op": "setParameters", "parameters": [{"name": speed, "value": 900.0}], "id": "x"}
            )
        )
        status = await reply("status", None)
        refused = await get([speed], "three")
        return info, everything, before, set_reply, after, status, refused


def test_the_parameter_panel_lists_and_sets_the_nodes_parameters():
    namespace = f"/foxp_{os.getpid()}"
    process = start_run(namespace, "--duration", "30", "--realtime", "--set", "sim.rate_hz=100.0")
    try:
        address = bridge_address(process)
        info, everything, before, set_reply, after, status, refused = asyncio.run(
            parameter_session(address, namespace)
        )
    finally:
        process.send_signal(2)
        process.communicate(timeout=60)
    speed = f"{namespace}/road_profile.speed_kmh"
    assert "parameters" in info["capabilities"]
    assert {speed, f"{namespace}/active_controller.skyhook_damping_n_s_per_m"} <= set(everything)
    assert before == {speed: 40.0}
    assert {p["name"]: p["value"] for p in set_reply["parameters"]} == {speed: 60.0}
    assert after == {speed: 60.0}
    assert status["level"] == 2 and "speed_kmh" in status["message"]
    assert refused == {speed: 60.0}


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


async def stalled_and_watching(address, namespace):
    """A client that subscribes to every step topic and stops reading, and a second one that
    reads the bridge's status until it names the first one's full outbox."""
    protocol = [Subprotocol(PROTOCOL)]
    async with (
        websockets.connect(address, subprotocols=protocol, max_queue=1) as stalled,
        websockets.connect(address, subprotocols=protocol) as watcher,
    ):
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.serialization import deserialize_message

        channels: dict[str, int] = {}
        deadline = time.monotonic() + 60
        while len([t for t in channels if t.startswith(namespace)]) < 9:
            message = json.loads(await asyncio.wait_for(stalled.recv(), 60))
            if message["op"] == "advertise":
                channels.update({c["topic"]: c["id"] for c in message["channels"]})
        subscriptions = [{"id": n, "channelId": i} for n, i in enumerate(channels.values())]
        await stalled.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
        stalled.transport.pause_reading()
        diagnostics = None
        while diagnostics is None:
            message = json.loads(await asyncio.wait_for(watcher.recv(), 60))
            if message["op"] == "advertise":
                found = [c["id"] for c in message["channels"] if c["topic"] == "/diagnostics"]
                diagnostics = found[0] if found else None
        await watcher.send(
            json.dumps({"op": "subscribe", "subscriptions": [{"id": 0, "channelId": diagnostics}]})
        )
        while time.monotonic() < deadline:
            frame = await asyncio.wait_for(watcher.recv(), 60)
            if not isinstance(frame, bytes) or frame[0] != MESSAGE_DATA:
                continue
            for status in deserialize_message(frame[13:], DiagnosticArray).status:
                if status.name != f"{namespace}/foxglove_bridge":
                    continue
                full = {kv.key: kv.value for kv in status.values if kv.key.startswith("outbox")}
                if full:
                    return status.level, full
        return None, {}


def test_a_client_that_stops_reading_is_reported_on_diagnostics():
    namespace = f"/foxs_{os.getpid()}"
    process = start_run(namespace, "--duration", "60", "--set", "sim.rate_hz=200.0")
    try:
        level, full = asyncio.run(stalled_and_watching(bridge_address(process), namespace))
    finally:
        process.send_signal(2)
        process.communicate(timeout=60)
    assert level == b"\x01" or level == 1
    assert len(full) == 1 and "oldest messages dropped" in next(iter(full.values()))
