"""What every command's parser shares: its one-line errors, the config options, the validators
of argument values (each refusing with what is allowed), and the printing of metrics.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

import yaml

EXIT_BAD_INPUT = 2
EXIT_FAILED = 1
VEHICLE_DEFAULT = Path("<the shipped config/vehicle.yaml>")
"""What `simulate --vehicle` with no file stands for."""


class Parser(argparse.ArgumentParser):
    """Argument parser whose errors are one line and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see --help)\n")


def number(text: str, accepts: Callable[[float], bool], not_a: str, must_be: str) -> float:
    """``text`` as a finite float that ``accepts`` takes; else an argument error naming what is
    allowed.
    """
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} {not_a}") from None
    if not (math.isfinite(value) and accepts(value)):
        raise argparse.ArgumentTypeError(f"{text!r}{must_be}")
    return value


def numbers(text: str, accepts: Callable[[float], bool], not_a: str, must_be: str) -> list[float]:
    """A comma-separated list of finite floats that ``accepts`` takes, refused as a whole."""
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} {not_a}") from None
    if not all(math.isfinite(v) and accepts(v) for v in values):
        raise argparse.ArgumentTypeError(f"{text!r}{must_be}")
    return values


def positive_seconds(text: str) -> float:
    return number(
        text,
        lambda v: v > 0.0,
        "is not a number of seconds",
        " must be a positive, finite number of seconds",
    )


def external_node(text: str) -> str:
    """A block for an outside node to stand in for: ``BLOCK`` (a run of one corner),
    ``CORNER/BLOCK`` or ``*/BLOCK`` (a vehicle's corner, or every corner)."""
    from suspension_regen.config import NODE_NAMES
    from suspension_regen.model.kinds import CORNERS

    corner, _, block = text.rpartition("/")
    if block not in NODE_NAMES or (corner and corner not in ("*", *CORNERS)):
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a block: give one of {', '.join(NODE_NAMES)}, or for a vehicle"
            f" CORNER/BLOCK or '*/BLOCK' (CORNER: {', '.join(CORNERS)})"
        )
    return text


def fresh_directory(text: str) -> Path:
    path = Path(text)
    if path.exists() and not (path.is_dir() and not any(path.iterdir())):
        raise argparse.ArgumentTypeError(
            f"{text!r} already exists and is not an empty directory; choose a new one"
        )
    return path


def add_config_arguments(
    parser: argparse.ArgumentParser, default_file: str, duration: str | None = "simulated seconds"
) -> None:
    """``--config`` and ``--set``, and ``--duration`` (its help: ``duration``) unless ``None``."""
    parser.add_argument(
        "--config",
        type=Path,
        help=f"ROS 2 params file (default: the package's config/{default_file})",
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one key, e.g. road_profile.grade=C (repeatable)",
    )
    if duration is not None:
        parser.add_argument(
            "--duration",
            type=positive_seconds,
            metavar="S",
            help=f"{duration} (overrides sim.duration_s)",
        )


def whole(text: str, low: int, high: int, what: str) -> int:
    """``text`` as an integer in ``[low, high]``; else an argument error naming what is allowed."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not {what}") from None
    if not low <= value <= high:
        raise argparse.ArgumentTypeError(f"{text!r}: give {what} from {low} to {high}")
    return value


def port(text: str) -> int:
    return whole(text, 0, 65535, "a port number")


def count(text: str) -> int:
    return whole(text, 1, 1_000_000, "a whole number")


def frequencies(text: str) -> list[float]:
    return numbers(
        text,
        lambda v: 0.0 < v <= 100.0,
        "is not a comma-separated list of frequencies in Hz",
        ": every frequency must be a finite number in (0, 100] Hz",
    )


def speed(text: str) -> float:
    return number(
        text,
        lambda v: 0.0 < v <= 250.0,
        "is not a speed in km/h",
        ": a speed must be a finite number in (0, 250] km/h",
    )


def speeds(text: str) -> list[float]:
    return [speed(part) for part in text.split(",")]


def gains(text: str) -> list[float]:
    return numbers(
        text,
        lambda v: 0.0 <= v <= 1.0e6,
        "is not a comma-separated list of gains in N s/m",
        ": every gain must be a finite number in [0, 1e6] N s/m",
    )


def new_png(text: str) -> Path:
    if not text.lower().endswith(".png"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a .png file name")
    return new_file_path(text)


def fresh_bag(text: str) -> Path:
    path = Path(text)
    if path.exists():
        raise argparse.ArgumentTypeError(
            f"{text!r} already exists; a recording never overwrites, choose a new bag path"
        )
    return path


def rate(text: str) -> float:
    return number(
        text,
        lambda v: 0.0 < v <= 1000.0,
        "is not a playback rate",
        ": the playback rate must be a finite number in (0, 1000]",
    )


def namespace(text: str) -> str:
    name = text if text.startswith("/") else "/" + text
    parts = name.strip("/").split("/")
    if not all(
        part
        and (part[0].isalpha() or part[0] == "_")
        and all(c.isalnum() or c == "_" for c in part)
        for part in parts
    ):
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a ROS namespace: letters, digits and underscores, parts separated by"
            " /, not starting with a digit"
        )
    return "/" + "/".join(parts)


def key_list(text: str) -> list[str]:
    return [part.strip() for part in text.split(",") if part.strip()]


def new_file_path(text: str) -> Path:
    path = Path(text)
    if path.exists():
        raise argparse.ArgumentTypeError(f"{text!r} already exists; choose a new file")
    return path


def add_json_option(parser: argparse.ArgumentParser, what: str) -> None:
    """``--json``: print ``what`` (``the metrics``) as one JSON object instead of a table."""
    parser.add_argument("--json", action="store_true", help=f"print {what} as one JSON object")


def add_vehicle_option(parser: argparse.ArgumentParser, whole_car: str) -> None:
    """``--vehicle [FILE]``: a whole car (``whole_car`` says how the command runs one) instead of
    one corner."""
    parser.add_argument(
        "--vehicle",
        type=Path,
        nargs="?",
        const=VEHICLE_DEFAULT,
        metavar="FILE",
        help=f"a whole car: {whole_car} (FILE: a vehicle file; default the shipped"
        " config/vehicle.yaml)",
    )


def add_foxglove_option(parser: argparse.ArgumentParser, served: str) -> None:
    """``--foxglove [PORT]``: serve ``served`` (``the graph's topics``) to Foxglove on loopback."""
    parser.add_argument(
        "--foxglove",
        type=port,
        nargs="?",
        const=8765,
        metavar="PORT",
        help=f"serve {served} to Foxglove on ws://127.0.0.1:PORT (default 8765; 0: any free port)",
    )


def add_cluster_options(parser: argparse.ArgumentParser) -> None:
    """Where a study runs: ``--workers N`` of a local cluster, or a running ``--scheduler``."""
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=count,
        metavar="N",
        help="worker processes of the local cluster (default: one per core)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler, e.g. tcp://127.0.0.1:8786 (default: a local cluster,"
        " or Dask's scheduler-address setting)",
    )


def print_metrics(metrics: dict[str, Any], as_json: bool) -> None:
    if as_json:
        print(json.dumps(metrics))
        return
    from suspension_regen.metrics import flat_metrics

    flat = flat_metrics(metrics)
    width = max(len(key) for key in flat)
    for key, value in flat.items():
        shown = (
            f"{value:.6g}" if isinstance(value, float) else ("-" if value is None else str(value))
        )
        print(f"{key:<{width}}  {shown}")


def write_run_files(directory: Path, metrics: dict[str, Any], params_file: dict[str, Any]) -> None:
    """A run's ``metrics.json`` and resolved ``config.yaml`` beside its ``trace.csv``."""
    (directory / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    (directory / "config.yaml").write_text(yaml.safe_dump(params_file, sort_keys=False))
