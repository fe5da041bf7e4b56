"""``suspension-regen``: command-line entry point.

Exit status: 0 on success, 2 on bad input (one line on stderr naming what was wrong
and what is allowed; nothing is written).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any, NoReturn, Sequence

import yaml

from suspension_regen import __version__
from suspension_regen.config import ConfigError, resolve

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """Argument parser whose errors are one line and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see --help)\n")


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive, finite number of seconds")
    return value


def _fresh_directory(text: str) -> Path:
    path = Path(text)
    if path.exists() and not (path.is_dir() and not any(path.iterdir())):
        raise argparse.ArgumentTypeError(f"{text!r} already exists and is not an empty directory; choose a new one")
    return path


def build_parser() -> argparse.ArgumentParser:
    """The CLI's argument parser."""
    parser = _Parser(prog="suspension-regen", description="Energy-regenerating suspension simulator.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    simulate = commands.add_parser("simulate", help="run the model offline and print its metrics")
    simulate.add_argument("--config", type=Path, help="ROS 2 params file (default: the package's config/default.yaml)")
    simulate.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE", help="override one key, e.g. road_profile.grade=C (repeatable)")
    simulate.add_argument("--duration", type=_positive_seconds, metavar="S", help="simulated seconds (overrides sim.duration_s)")
    simulate.add_argument("--out", type=_fresh_directory, metavar="DIR", help="write trace.csv, metrics.json and the resolved config.yaml to a new directory")
    simulate.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    return parser


def _print_metrics(metrics: dict[str, Any], as_json: bool) -> None:
    if as_json:
        print(json.dumps(metrics))
        return
    width = max(len(key) for key in metrics)
    for key, value in metrics.items():
        shown = f"{value:.6g}" if isinstance(value, float) else ("-" if value is None else str(value))
        print(f"{key:<{width}}  {shown}")


def write_run_directory(out: Path, trace: dict[str, Any], metrics: dict[str, Any], params_file: dict[str, Any]) -> None:
    """Write a run's outputs into a sibling temporary directory, then move it to ``out`` whole."""
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        names = list(trace)
        with open(staging / "trace.csv", "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(names)
            writer.writerows(zip(*(trace[name].tolist() for name in names)))
        (staging / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
        (staging / "config.yaml").write_text(yaml.safe_dump(params_file, sort_keys=False))
        os.replace(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


def _simulate(args: argparse.Namespace) -> int:
    from suspension_regen.simulation import simulate

    config = resolve(args.config, args.overrides, args.duration)
    result = simulate(config)
    if args.out is not None:
        write_run_directory(args.out, result.trace, result.metrics, config.to_params_file())
    _print_metrics(result.metrics, args.json)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return {"simulate": _simulate}[args.command](args)
    except ConfigError as error:
        print(f"suspension-regen: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
