"""Benchmark: the Foxglove bridge never slows the graph (issue 14, part 3).

In the same run: a lockstep drive (``run --json``, the default mode: one process) without the
bridge, then with ``--foxglove`` and a client that subscribes to every channel and then reads
nothing (its TCP buffers fill, the server's queue for it overflows); the same for a
``--realtime`` drive (late steps). Prints the real-time factors and late-step fractions side
by side.

    .venv/bin/python bench/bench_foxglove.py [--duration S] [--rate HZ]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import subprocess
import sys
import threading
import time

import websockets
from websockets.typing import Subprotocol


def stalled_client(address: str, stop: threading.Event) -> None:
    """Subscribe to every channel advertised in the first seconds, then never read again."""

    async def session() -> None:
        async with websockets.connect(
            address, subprotocols=[Subprotocol("foxglove.sdk.v1")], max_queue=1
        ) as client:
            channels: dict[str, int] = {}
            deadline = time.monotonic() + 5
            while time.monotonic() < deadline:
                try:
                    message = await asyncio.wait_for(client.recv(), 0.5)
                except TimeoutError:
                    continue
                if isinstance(message, str) and json.loads(message)["op"] == "advertise":
                    channels.update({c["topic"]: c["id"] for c in json.loads(message)["channels"]})
                if len(channels) >= 12:
                    break
            subscriptions = [{"id": n, "channelId": i} for n, i in enumerate(channels.values())]
            await client.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
            client.transport.pause_reading()  # the client stalls: it reads nothing from now on
            while not stop.is_set():
                await asyncio.sleep(0.1)

    asyncio.run(session())


def run(
    duration_s: float, rate_hz: float, realtime: bool, foxglove: bool, client: bool = True
) -> dict[str, float]:
    command = [
        sys.executable,
        "-m",
        "suspension_regen.cli",
        "run",
        "--json",
        "--no-record",
        "--duration",
        str(duration_s),
        "--set",
        f"sim.rate_hz={rate_hz}",
    ]
    command += ["--realtime"] if realtime else []
    command += ["--foxglove", "0"] if foxglove else []
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stop = threading.Event()
    reader = None
    if foxglove:
        assert process.stderr is not None
        line = process.stderr.readline()
        while not line.startswith("foxglove: "):
            line = process.stderr.readline()
        if client:
            reader = threading.Thread(
                target=stalled_client, args=(line.split()[1], stop), daemon=True
            )
            reader.start()
    out, err = process.communicate(timeout=600)
    stop.set()
    if reader is not None:
        reader.join(timeout=5)
    if process.returncode != 0:
        raise SystemExit(f"run failed: {err.strip().splitlines()[-1] if err.strip() else '?'}")
    return json.loads(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--rate", type=float, default=200.0)
    parser.add_argument("--repeats", type=int, default=3, help="lockstep runs of each kind")
    args = parser.parse_args()
    print(
        f"{args.duration:g} s drives at {args.rate:g} Hz, one process per node; lockstep: median"
        f" of {args.repeats} runs of each kind, interleaved"
    )
    factors: dict[str, list[float]] = {"plain": [], "served": [], "stalled": []}
    for _ in range(args.repeats):
        for kind, foxglove, client in (
            ("plain", False, False),
            ("served", True, False),
            ("stalled", True, True),
        ):
            done = run(args.duration, args.rate, False, foxglove, client)
            factors[kind].append(done["real_time_factor"])
    plain, served, stalled = (statistics.median(factors[kind]) for kind in factors)
    print(
        f"  lockstep: {plain:.2f} x real time without the bridge, {served:.2f} x with it and no"
        f" client ({served / plain:.2f} of it), {stalled:.2f} x with a stalled client"
        f" ({stalled / plain:.2f} of it)"
    )
    plain_rt = run(args.duration, args.rate, True, False)
    watched_rt = run(args.duration, args.rate, True, True)
    print(
        f"  --realtime: late steps {plain_rt['late_step_fraction']:.2%} without the bridge,"
        f" {watched_rt['late_step_fraction']:.2%} with it and a stalled client"
        f" (worst lateness {plain_rt['worst_lateness_ms']:.1f} /"
        f" {watched_rt['worst_lateness_ms']:.1f} ms)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
