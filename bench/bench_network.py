"""Benchmark: the graph as it would run on several hosts, where each hop between two nodes costs
what a network costs (issue 26, item 5). One process per node, with a one-way delay added to
every message.

Each drive is ``suspension-regen run --multi-process --json`` in lockstep at the default rate:
first without a delay, then with each delay of ``--delays-ms``, made by ``tc netem`` on every
loopback packet where the kernel has it (and removed whatever happens); else, said so, on every
publication of every process of the run (``bench/network_delay``: it leaves that much later, in
order, while the publisher goes on), which is what a one-way delay does to the exchange.

It prints each drive's real-time factor, its wall time per step, and the hops per step that the
delay explains, ``(step - step without delay) / delay``: the exchange's critical path, in
messages that wait for each other. Each drive runs in both exchanges, ``sim.exchange:
sequential`` (three hops a step) and ``pipelined`` (one).

The transport stays Fast DDS's shared memory with UDP beside it: under
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (the graph's rule) neither
``FASTDDS_BUILTIN_TRANSPORTS=UDPv4`` nor a profile of UDP alone stopped the nodes from making
their shared-memory ports here.

    .venv/bin/python bench/bench_network.py [--duration S] [--delays-ms 0.1,0.5,1]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

from suspension_regen.config import resolve

EMULATED_DELAY = Path(__file__).resolve().parent / "network_delay"
EXCHANGES = ("sequential", "pipelined")


def drive(duration_s: float, exchange: str, emulated_delay_s: float = 0.0) -> dict[str, float]:
    """One multi-process drive's printed metrics and facts in ``exchange`` (with
    ``emulated_delay_s``, every publication of the run that much later)."""
    environment = dict(os.environ)
    if emulated_delay_s:
        environment["SUSPENSION_REGEN_BENCH_DELAY_S"] = str(emulated_delay_s)
        environment["PYTHONPATH"] = os.pathsep.join(
            [str(EMULATED_DELAY), environment.get("PYTHONPATH", "")]
        )
    command = [sys.executable, "-m", "suspension_regen.cli", "run", "--json", "--multi-process"]
    with tempfile.TemporaryDirectory() as scratch:
        done = subprocess.run(
            [
                *command,
                "--no-record",
                "--duration",
                str(duration_s),
                "--set",
                f"sim.exchange={exchange}",
            ],
            check=False,
            capture_output=True,
            text=True,
            env=environment,
            cwd=scratch,
            timeout=1800,
        )
    if done.returncode != 0:
        raise SystemExit(f"the drive failed: {done.stderr.strip().splitlines()[-1]}")
    return dict(json.loads(done.stdout))


@contextlib.contextmanager
def loopback_delay(delay_ms: float) -> Iterator[str | None]:
    """Every loopback packet delayed by ``delay_ms`` while inside; ``None`` if it could be set,
    else why not."""
    added = subprocess.run(
        ["tc", "qdisc", "add", "dev", "lo", "root", "netem", "delay", f"{delay_ms}ms"],
        check=False,
        capture_output=True,
        text=True,
    )
    if added.returncode != 0:
        yield f"tc netem refused: {added.stderr.strip() or added.returncode}"
        return
    try:
        yield None
    finally:
        subprocess.run(["tc", "qdisc", "del", "dev", "lo", "root"], check=False)


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--duration", type=float, default=5.0, help="seconds simulated a drive")
    parser.add_argument("--delays-ms", default="0.1,0.5,1", help="one-way delays (ms)")
    args = parser.parse_args()
    rate_hz = float(resolve(None, [], 1.0)["sim.rate_hz"])
    for exchange in EXCHANGES:
        rows: list[tuple[str, float, dict[str, float]]] = [
            ("no delay", 0.0, drive(args.duration, exchange))
        ]
        for delay_ms in (float(d) for d in args.delays_ms.split(",")):
            with loopback_delay(delay_ms) as refused:
                if refused is None:
                    rows.append(
                        (f"{delay_ms:g} ms, netem", delay_ms, drive(args.duration, exchange))
                    )
                    continue
            print(f"netem with {delay_ms:g} ms: {refused}; the delay is made in the publishers")
            rows.append(
                (
                    f"{delay_ms:g} ms, publishers",
                    delay_ms,
                    drive(args.duration, exchange, delay_ms / 1000.0),
                )
            )
        print(
            f"\n{exchange}: {args.duration:g} s drives at {rate_hz:g} Hz, one process per node,"
            " lockstep"
        )
        print(f"{'one-way delay':22}{'x real time':>12}{'us a step':>11}{'vs none':>9}{'hops':>7}")
        base_us = 1e6 / (rows[0][2]["real_time_factor"] * rate_hz)
        for label, delay_ms, metrics in rows:
            step_us = 1e6 / (metrics["real_time_factor"] * rate_hz)
            hops = f"{(step_us - base_us) / (1000.0 * delay_ms):.2f}" if delay_ms else ""
            print(
                f"{label:22}{metrics['real_time_factor']:12.3f}{step_us:11.0f}"
                f"{step_us / base_us:9.2f}{hops:>7}",
                flush=True,
            )


if __name__ == "__main__":
    main()
