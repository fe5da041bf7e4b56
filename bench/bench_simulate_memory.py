"""``simulate``'s memory does not grow with the drive (issue 12): peak resident memory of a short
and a thirty-times-longer drive, without ``--out`` (metrics accumulated) and with it (the trace
streamed to ``trace.csv``), each in a fresh process, and their ratio.

    .venv/bin/python bench/bench_simulate_memory.py [--short S] [--factor N]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

PROBE = """
import resource, sys
from suspension_regen import cli
status = cli.main(sys.argv[1:])
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)
raise SystemExit(status)
"""


def peak_rss_mb(duration_s: float, out: Path | None) -> float:
    arguments = ["simulate", "--duration", str(duration_s), "--json"]
    arguments += ["--set", "active_controller.mode=passive"]
    if out is not None:
        arguments += ["--out", str(out)]
    done = subprocess.run(
        [sys.executable, "-c", PROBE, *arguments],
        check=True,
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
    )
    return int(done.stderr.strip().splitlines()[-1]) / 1024.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--short", type=float, default=60.0, help="short drive, s")
    parser.add_argument("--factor", type=int, default=30, help="long drive = factor x short")
    args = parser.parse_args()
    long_s = args.short * args.factor
    with tempfile.TemporaryDirectory() as scratch:
        for label, out in (("no --out", None), ("--out", Path(scratch))):
            short = peak_rss_mb(args.short, out / "short" if out else None)
            long = peak_rss_mb(long_s, out / "long" if out else None)
            print(
                f"simulate {label:9s}: peak RSS {short:6.1f} MB for {args.short:g} s,"
                f" {long:6.1f} MB for {long_s:g} s: ratio {long / short:.3f}"
                f" (+{long - short:.1f} MB; a kept trace would add"
                f" {(long_s - args.short) * 1000 * 15 * 8 / 1e6:.0f} MB)"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
