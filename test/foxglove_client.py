"""A WebSocket client of the Foxglove bridge, speaking ``foxglove.sdk.v1``: a run started with the
bridge on any free port, the address it announces, the hosts its port listens on, and a session
that subscribes to topics and reads message frames (the Foxglove app is not available here)."""

import asyncio
import json
import os
import subprocess
import sys
import time

import websockets
from conftest import default_signal_dispositions
from websockets.typing import Subprotocol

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
