"""The bridge's server: a client that stops reading fills its queue, and the bridge says so on
``/diagnostics`` (the SDK drops the oldest messages silently)."""

import asyncio
import json
import os
import time

import pytest
import websockets
from foxglove_client import MESSAGE_DATA, PROTOCOL, bridge_address, start_run
from websockets.typing import Subprotocol

pytestmark = pytest.mark.graph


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
