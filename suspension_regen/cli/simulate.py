"""``simulate``: the model run offline, one corner or a whole car, and its metrics."""

from __future__ import annotations

import argparse
import csv
from typing import Any

from suspension_regen.cli.arguments import (
    VEHICLE_DEFAULT,
    add_config_arguments,
    add_json_option,
    add_vehicle_option,
    fresh_directory,
    print_metrics,
    write_run_files,
)
from suspension_regen.config import resolve
from suspension_regen.errors import ConfigError
from suspension_regen.files import new_directory
from suspension_regen.progress import Progress


def add_parsers(commands: Any) -> None:
    """The ``simulate`` command."""
    simulate = commands.add_parser("simulate", help="run the model offline and print its metrics")
    add_config_arguments(simulate, "default.yaml")
    simulate.add_argument(
        "--out",
        type=fresh_directory,
        metavar="DIR",
        help="write trace.csv, metrics.json and the resolved config.yaml to a new directory",
    )
    add_json_option(simulate, "the metrics")
    add_vehicle_option(simulate, "four corners on one two-track road")


def simulate_command(args: argparse.Namespace) -> int:
    from suspension_regen.simulation import simulate
    from suspension_regen.trace_columns import trace_columns

    if args.vehicle is not None:
        return _simulate_vehicle(args)
    config = resolve(args.config, args.overrides, args.duration)
    if args.out is None:
        with Progress(config["sim.duration_s"], "simulate") as progress:
            result = simulate(config, progress, keep_trace=False)
    else:
        with new_directory(args.out) as staging:
            with open(staging / "trace.csv", "w", newline="") as handle:
                writer = csv.writer(handle)
                writer.writerow(trace_columns(config))

                def write_block(block: dict[str, Any]) -> None:
                    writer.writerows(
                        zip(*(column.tolist() for column in block.values()), strict=True)
                    )

                with Progress(config["sim.duration_s"], "simulate") as progress:
                    result = simulate(config, progress, keep_trace=False, on_block=write_block)
            write_run_files(staging, result.metrics, config.to_params_file())
    print_metrics(result.metrics, args.json)
    return 0


def _simulate_vehicle(args: argparse.Namespace) -> int:
    from suspension_regen.vehicle import load_vehicle, simulate_vehicle

    if args.out is not None or args.config is not None:
        raise ConfigError(
            "--vehicle: the vehicle file names the corners' config; --out and --config are for"
            " one corner"
        )
    vehicle = load_vehicle(
        None if args.vehicle == VEHICLE_DEFAULT else args.vehicle, args.overrides, args.duration
    )
    print_metrics(simulate_vehicle(vehicle).metrics, args.json)
    return 0
