"""Benchmark: an hour's drive in real time, in the default mode, recorded (not a CI test).

Targets: at most 0.1 % late steps; the peak RSS within 30 MB of a 1-minute run's (each the
largest process of the graph's: the launcher, which records, and the largest node); a bag that
``evaluate`` turns back into the run's metrics exactly.

    .venv/bin/python bench/bench_hour.py [--minutes M] [--multi-process]
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from timing import console_json

LATE_TARGET = 0.001
MEMORY_TARGET_MB = 30.0


def drive(minutes: float, bag: Path, mode: list[str]) -> tuple[dict[str, float], float]:
    """The run's printed metrics and the peak RSS (MB) of its largest process."""
    peak = bag.parent / f"{bag.name}.peak"
    arguments = ["run", "--json", "--realtime", "--record", str(bag), "--duration"]
    metrics = console_json(
        [*arguments, f"{60.0 * minutes}", *mode], ("/usr/bin/time", "-f", "%M", "-o", str(peak))
    )
    return metrics, float(peak.read_text().split()[-1]) / 1024.0


def evaluated(bag: Path) -> dict[str, float]:
    return console_json(["evaluate", str(bag), "--json"])


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--minutes", type=float, default=60.0, help="the long drive (min)")
    parser.add_argument(
        "--multi-process", action="store_true", help="one process per node (default: one process)"
    )
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    from suspension_regen.graph.monitor import RUN_FACTS

    mode = ["--multi-process"] if args.multi_process else []
    with tempfile.TemporaryDirectory() as scratch:
        _, short_mb = drive(1.0, Path(scratch) / "minute", mode)
        long, long_mb = drive(args.minutes, Path(scratch) / "long", mode)
        again = evaluated(Path(scratch) / "long")
    physics = {key: value for key, value in long.items() if key not in RUN_FACTS}
    differing = [key for key, value in physics.items() if again.get(key) != value]
    fraction = long["late_step_fraction"]
    print(
        f"{args.minutes:g} min real time, {'one process per node' if mode else 'one process'},"
        f" scheduling {long.get('scheduling', 'normal')}"
    )
    print(
        f"  late steps {long['late_steps']} ({100 * fraction:.3f} %; target at most"
        f" {100 * LATE_TARGET:.1f} %: {'met' if fraction <= LATE_TARGET else 'MISSED'}),"
        f" worst {long['worst_lateness_ms']:.1f} ms"
    )
    print(
        f"  peak RSS {long_mb:.0f} MB against {short_mb:.0f} MB for 1 min:"
        f" {long_mb - short_mb:+.0f} MB (target within {MEMORY_TARGET_MB:g} MB:"
        f" {'met' if long_mb - short_mb <= MEMORY_TARGET_MB else 'MISSED'})"
    )
    print(
        f"  evaluate of the bag: {len(physics) - len(differing)} of {len(physics)} metrics exactly"
        f" the run's{'' if not differing else '; differing: ' + ', '.join(differing)}"
    )


if __name__ == "__main__":
    main()
