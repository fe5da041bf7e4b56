"""``suspension-regen``: command-line entry point.

Exit status: 0 on success, 2 on bad input (one line on stderr naming what was wrong
and what is allowed; nothing is written).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn, TypeVar

import yaml

from suspension_regen import __version__
from suspension_regen.config import default_config_path, resolve
from suspension_regen.errors import BagError, ConfigError, DivergenceError
from suspension_regen.files import new_directory, new_file
from suspension_regen.interrupts import EXIT_INTERRUPTED, SIGNALLED, interruptible
from suspension_regen.progress import Progress

EXIT_BAD_INPUT = 2
EXIT_FAILED = 1
VEHICLE_DEFAULT = Path("<the shipped config/vehicle.yaml>")
"""What `simulate --vehicle` with no file stands for."""


class _Parser(argparse.ArgumentParser):
    """Argument parser whose errors are one line and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see --help)\n")


def _number(text: str, accepts: Callable[[float], bool], not_a: str, must_be: str) -> float:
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


def _numbers(text: str, accepts: Callable[[float], bool], not_a: str, must_be: str) -> list[float]:
    """A comma-separated list of finite floats that ``accepts`` takes, refused as a whole."""
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} {not_a}") from None
    if not all(math.isfinite(v) and accepts(v) for v in values):
        raise argparse.ArgumentTypeError(f"{text!r}{must_be}")
    return values


def _positive_seconds(text: str) -> float:
    return _number(
        text,
        lambda v: v > 0.0,
        "is not a number of seconds",
        " must be a positive, finite number of seconds",
    )


def _fresh_directory(text: str) -> Path:
    path = Path(text)
    if path.exists() and not (path.is_dir() and not any(path.iterdir())):
        raise argparse.ArgumentTypeError(
            f"{text!r} already exists and is not an empty directory; choose a new one"
        )
    return path


def _add_config_arguments(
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
            type=_positive_seconds,
            metavar="S",
            help=f"{duration} (overrides sim.duration_s)",
        )


def build_parser() -> argparse.ArgumentParser:
    """The CLI's argument parser."""
    parser = _Parser(
        prog="suspension-regen", description="Energy-regenerating suspension simulator."
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    simulate = commands.add_parser("simulate", help="run the model offline and print its metrics")
    _add_config_arguments(simulate, "default.yaml")
    simulate.add_argument(
        "--out",
        type=_fresh_directory,
        metavar="DIR",
        help="write trace.csv, metrics.json and the resolved config.yaml to a new directory",
    )
    simulate.add_argument(
        "--json", action="store_true", help="print the metrics as one JSON object"
    )
    simulate.add_argument(
        "--vehicle",
        type=Path,
        nargs="?",
        const=VEHICLE_DEFAULT,
        metavar="FILE",
        help="a whole car: four corners on one two-track road (FILE: a vehicle file; default"
        " the shipped config/vehicle.yaml)",
    )

    run = commands.add_parser(
        "run", help="run the node graph (one process per node) and print its metrics"
    )
    _add_config_arguments(run, "default.yaml")
    run.add_argument(
        "--realtime",
        action="store_true",
        help="pace the graph to the wall clock (default: lockstep, as fast as it goes)",
    )
    run.add_argument(
        "--namespace",
        type=_namespace,
        default="/suspension",
        metavar="NS",
        help="namespace of the graph's nodes and topics (default /suspension)",
    )
    run.add_argument(
        "--single-process",
        action="store_true",
        help="compose the five nodes in one executor in this process",
    )
    run.add_argument(
        "--road-from",
        type=Path,
        metavar="BAG",
        help="drive the road of a recording (same rate; sets road_profile.profile=recorded)",
    )
    recording = run.add_mutually_exclusive_group()
    recording.add_argument(
        "--record",
        type=_fresh_bag,
        metavar="PATH",
        help="bag directory to record the run in (default: bags/run-<date>-<time>)",
    )
    recording.add_argument("--no-record", action="store_true", help="do not record the run")
    run.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    run.add_argument(
        "--foxglove",
        type=_port,
        nargs="?",
        const=8765,
        metavar="PORT",
        help="serve the graph's topics to Foxglove on ws://127.0.0.1:PORT (default 8765; 0: any"
        " free port) while it runs",
    )
    run.add_argument(
        "--vehicle",
        type=Path,
        nargs="?",
        const=VEHICLE_DEFAULT,
        metavar="FILE",
        help="a whole car: four corners under /front_left ... /rear_right on one two-track road,"
        " one /clock, one bag (FILE: a vehicle file; default the shipped config/vehicle.yaml)",
    )

    evaluate = commands.add_parser(
        "evaluate",
        help="the metrics of a recorded run (its bag), the same keys as simulate and run",
    )
    evaluate.add_argument(
        "bag", type=Path, metavar="BAG", help="rosbag2 directory (MCAP) or .mcap file"
    )
    evaluate.add_argument(
        "--config",
        type=Path,
        help="params file of the run, for a bag that does not carry its config",
    )
    evaluate.add_argument(
        "--baseline",
        type=Path,
        metavar="BAG",
        help="a second recording to compare with: inhibition ratios and energy deltas",
    )
    evaluate.add_argument(
        "--plots",
        type=_fresh_directory,
        metavar="DIR",
        help="write PNG plots (accelerations, current, storage, road PSD) to a new directory",
    )
    evaluate.add_argument(
        "--json", action="store_true", help="print the metrics as one JSON object"
    )

    replay = commands.add_parser(
        "replay", help="publish a recording with its recorded timing and /clock, as if live"
    )
    replay.add_argument("bag", type=Path, metavar="BAG", help="rosbag2 directory or .mcap file")
    replay.add_argument(
        "--rate",
        type=_rate,
        default=1.0,
        metavar="X",
        help="playback speed, 1 is as recorded (default 1)",
    )
    replay.add_argument(
        "--topics", nargs="+", metavar="TOPIC", help="replay only these topics (full names)"
    )
    replay.add_argument("--loop", action="store_true", help="start over at the end, until Ctrl-C")
    replay.add_argument(
        "--delay",
        type=_positive_seconds,
        default=1.0,
        metavar="S",
        help=(
            "wait before the first message and after the last, for subscribers to match (default 1)"
        ),
    )
    replay.add_argument(
        "--foxglove",
        type=_port,
        nargs="?",
        const=8765,
        metavar="PORT",
        help="serve the replayed topics to Foxglove on ws://127.0.0.1:PORT (default 8765)",
    )

    recover = commands.add_parser(
        "recover",
        help=(
            "rebuild a valid bag from what a killed recorder left (exit 0: nothing lost, 3: tail"
            " lost, 1: nothing recovered)"
        ),
    )
    recover.add_argument("bag", type=Path, metavar="BAG", help="rosbag2 directory or .mcap file")
    recover.add_argument(
        "-o",
        "--out",
        type=_fresh_bag,
        metavar="OUT",
        help="new bag directory (default: BAG-recovered)",
    )

    bench = commands.add_parser(
        "bench", help="the paper's bench test (Table 2): sine stroke on the linkage, 50 ohm load"
    )
    _add_config_arguments(bench, "prototype.yaml", duration=None)
    bench.add_argument(
        "--frequencies",
        type=_frequencies,
        metavar="LIST",
        help="comma-separated excitation frequencies in Hz (default: Table 2's)",
    )
    bench.add_argument("--json", action="store_true", help="print the results as one JSON object")

    ride = commands.add_parser(
        "ride", help="passive against energy-fed on a grade B road at the paper's Table 3 speeds"
    )
    _add_config_arguments(ride, "default.yaml", "simulated seconds per run")
    ride.add_argument(
        "--speeds",
        type=_speeds,
        metavar="LIST",
        help="comma-separated speeds in km/h (default: 10,30,40,60)",
    )
    ride.add_argument("--json", action="store_true", help="print the rows as one JSON object")

    trade = commands.add_parser(
        "tradeoff",
        help="comfort against net energy over a sweep of the skyhook gain, per clutch (PNG)",
    )
    _add_config_arguments(trade, "default.yaml", "simulated seconds per run")
    trade.add_argument(
        "--out", type=_new_png, required=True, metavar="PNG", help="new PNG file for the plot"
    )
    trade.add_argument(
        "--speed",
        type=_speed,
        default=40.0,
        metavar="KMH",
        help="vehicle speed on the grade B road (default 40)",
    )
    trade.add_argument(
        "--gains",
        type=_gains,
        metavar="LIST",
        help="comma-separated skyhook gains in N s/m (default: 500,1000,2000,3000,5000,8000)",
    )
    trade.add_argument("--json", action="store_true", help="print the points as one JSON object")

    fit = commands.add_parser(
        "identify", help="fit the prototype's unknown parameters to Table 2 by least squares"
    )
    _add_config_arguments(fit, "prototype.yaml", duration=None)
    fit.add_argument(
        "--fit",
        type=_key_list,
        metavar="KEYS",
        help="comma-separated keys to fit (default: EMF constant and phase inductance)",
    )
    fit.add_argument(
        "--out",
        type=_new_file,
        metavar="FILE",
        help="write the starting config with the fitted values to a new params file",
    )
    fit.add_argument("--json", action="store_true", help="print the fit as one JSON object")

    commands.add_parser(
        "foxglove",
        help="relay the graph's topics to Foxglove over WebSocket (suspension-regen foxglove"
        " --help)",
        add_help=False,
    )
    sweep = commands.add_parser(
        "sweep", help="run a sweep spec (grid, zipped lists, seeds) on Dask, one simulate a task"
    )
    sweep.add_argument("spec", type=Path, metavar="SPEC.yaml", help="the sweep spec")
    sweep.add_argument(
        "--out", type=Path, required=True, metavar="DIR", help="new directory for the results"
    )
    where = sweep.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=_count,
        metavar="N",
        help="worker processes of the local cluster (default: one per core)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler, e.g. tcp://127.0.0.1:8786 (default: a local cluster,"
        " or Dask's scheduler-address setting)",
    )
    sweep.add_argument(
        "--resume", action="store_true", help="skip the tasks already in DIR's results"
    )

    search = commands.add_parser(
        "optimize",
        help="multi-objective design search (NSGA-II) on Dask: the Pareto front of inhibition"
        " against tyre load, self-powered",
    )
    search.add_argument("spec", type=Path, metavar="SPEC.yaml", help="the optimize spec")
    search.add_argument(
        "--out", type=Path, required=True, metavar="DIR", help="new directory for the study"
    )
    search.add_argument(
        "--trials", type=_count, metavar="N", help="designs to try in all (default: the spec's)"
    )
    where = search.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=_count, metavar="N", help="worker processes of the local cluster"
    )
    where.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler")
    search.add_argument(
        "--resume", action="store_true", help="continue the study stored in DIR/study.log"
    )
    return parser


def _whole(text: str, low: int, high: int, what: str) -> int:
    """``text`` as an integer in ``[low, high]``; else an argument error naming what is allowed."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not {what}") from None
    if not low <= value <= high:
        raise argparse.ArgumentTypeError(f"{text!r}: give {what} from {low} to {high}")
    return value


def _port(text: str) -> int:
    return _whole(text, 0, 65535, "a port number")


def _count(text: str) -> int:
    return _whole(text, 1, 1_000_000, "a whole number")


def _frequencies(text: str) -> list[float]:
    return _numbers(
        text,
        lambda v: 0.0 < v <= 100.0,
        "is not a comma-separated list of frequencies in Hz",
        ": every frequency must be a finite number in (0, 100] Hz",
    )


def _speed(text: str) -> float:
    return _number(
        text,
        lambda v: 0.0 < v <= 250.0,
        "is not a speed in km/h",
        ": a speed must be a finite number in (0, 250] km/h",
    )


def _speeds(text: str) -> list[float]:
    return [_speed(part) for part in text.split(",")]


def _gains(text: str) -> list[float]:
    return _numbers(
        text,
        lambda v: 0.0 <= v <= 1.0e6,
        "is not a comma-separated list of gains in N s/m",
        ": every gain must be a finite number in [0, 1e6] N s/m",
    )


def _new_png(text: str) -> Path:
    if not text.lower().endswith(".png"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a .png file name")
    return _new_file(text)


def _fresh_bag(text: str) -> Path:
    path = Path(text)
    if path.exists():
        raise argparse.ArgumentTypeError(
            f"{text!r} already exists; a recording never overwrites, choose a new bag path"
        )
    return path


def _rate(text: str) -> float:
    return _number(
        text,
        lambda v: 0.0 < v <= 1000.0,
        "is not a playback rate",
        ": the playback rate must be a finite number in (0, 1000]",
    )


def _namespace(text: str) -> str:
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


def _key_list(text: str) -> list[str]:
    return [part.strip() for part in text.split(",") if part.strip()]


def _new_file(text: str) -> Path:
    path = Path(text)
    if path.exists():
        raise argparse.ArgumentTypeError(f"{text!r} already exists; choose a new file")
    return path


def _print_metrics(metrics: dict[str, Any], as_json: bool) -> None:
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


def _simulate(args: argparse.Namespace) -> int:
    from suspension_regen.simulation import simulate, trace_columns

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
    _print_metrics(result.metrics, args.json)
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
    _print_metrics(simulate_vehicle(vehicle).metrics, args.json)
    return 0


def _prototype_config(path: Path | None) -> Path:
    return path if path is not None else default_config_path("prototype.yaml")


def _bench(args: argparse.Namespace) -> int:
    from suspension_regen.bench_rig import paper_table2, run_bench_point

    config = resolve(_prototype_config(args.config), args.overrides)
    paper = {row["excitation_hz"]: row for row in paper_table2()}
    frequencies = args.frequencies or list(paper)
    rows = []
    for frequency in frequencies:
        point = run_bench_point(config, frequency)
        row: dict[str, Any] = {
            "excitation_hz": frequency,
            "max_current_a": point.max_current_a,
            "max_voltage_v": point.max_voltage_v,
            "max_power_w": point.max_power_w,
            "mean_power_w": point.mean_power_w,
            "mechanical_power_w": point.mechanical_power_w,
        }
        reference = paper.get(frequency)
        if reference is not None:
            for key in ("max_current_a", "max_voltage_v", "max_power_w"):
                row[f"paper_{key}"] = reference[key]
                row[f"error_{key}"] = row[key] / reference[key] - 1.0
        rows.append(row)
    if args.json:
        print(
            json.dumps(
                {"load_ohm": config["rectifier_supercap.load_resistance_ohm"], "points": rows}
            )
        )
        return 0
    print(
        f"bench: sine stroke {config['road_profile.sine_amplitude_m'] * 1000:g} mm on the linkage,"
        f" {config['rectifier_supercap.load_resistance_ohm']:g} ohm load"
    )
    print(
        f"{'f (Hz)':>7} {'I max (A)':>10} {'paper':>7} {'err':>7} {'U max (V)':>10} {'paper':>7}"
        f" {'err':>7} {'P max (W)':>10} {'paper':>7} {'err':>7} {'P mean (W)':>11}"
    )
    for row in rows:
        cells = [f"{row['excitation_hz']:>7.2f}"]
        for key in ("max_current_a", "max_voltage_v", "max_power_w"):
            cells.append(f"{row[key]:>10.3f}")
            if f"paper_{key}" in row:
                cells.append(f"{row[f'paper_{key}']:>7.2f} {100 * row[f'error_{key}']:>+6.1f}%")
            else:
                cells.append(f"{'-':>7} {'-':>7}")
        cells.append(f"{row['mean_power_w']:>11.3f}")
        print(" ".join(cells))
    return 0


def _identify(args: argparse.Namespace) -> int:
    from suspension_regen.identify import DEFAULT_FIT, check_fit_keys, identify, with_values

    keys = check_fit_keys(args.fit if args.fit is not None else list(DEFAULT_FIT))
    config = resolve(_prototype_config(args.config), args.overrides)
    result = identify(config, keys)
    report = {
        "values": result.values,
        "standard_errors": result.standard_errors,
        "correlation": result.correlation,
        "frequencies_hz": result.frequencies_hz,
        "relative_errors": result.relative_errors,
        "rms_relative_error": result.rms_relative_error,
        "evaluations": result.evaluations,
    }
    if args.out is not None:
        fitted = with_values(config, result.values)
        with new_file(args.out) as staging:
            staging.write_text(yaml.safe_dump(fitted.to_params_file(), sort_keys=False))
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"least-squares fit of peak load voltage to Table 2 ({result.evaluations} bench runs)")
    for key, value in result.values.items():
        print(f"  {key} = {value:.6g} +- {result.standard_errors[key]:.2g}")
    for frequency, error in zip(result.frequencies_hz, result.relative_errors, strict=True):
        print(f"  {frequency:.2f} Hz: peak voltage {100 * error:+.2f} % against the paper")
    print(
        f"  rms relative error {100 * result.rms_relative_error:.2f} %; correlation"
        f" {result.correlation}"
    )
    return 0


def _new_bag_path(args: argparse.Namespace) -> Path | None:
    """Where the run records (``--record``, else a dated bag under ``bags/``), refused if taken."""
    record = (
        None
        if args.no_record
        else (args.record or Path("bags") / time.strftime("run-%Y%m%d-%H%M%S"))
    )
    if record is not None and record.exists():
        raise ConfigError(f"--record: {str(record)!r} already exists; choose a new bag path")
    if record is not None:
        from suspension_regen.recording.bag import check_bag_path

        check_bag_path(record)
    return record


Outcome = TypeVar("Outcome")


def _reported(duration_s: float, start: Callable[[Progress], Outcome]) -> Outcome | int:
    """A graph run under a progress bar: its outcome, or the exit status of a fault (one line
    naming it) or an interrupt."""
    from suspension_regen.errors import GraphFault

    try:
        with Progress(duration_s, "run") as progress:
            return start(progress)
    except GraphFault as fault:
        print(f"suspension-regen: run failed: {fault}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("suspension-regen: run interrupted; every node stopped", file=sys.stderr)
        return EXIT_INTERRUPTED


def _run(args: argparse.Namespace) -> int:
    from suspension_regen.nodes.launcher import run_graph

    if args.vehicle is not None:
        return _run_vehicle(args)
    road = (
        ["road_profile.profile=recorded", f"road_profile.recorded_bag={args.road_from.resolve()}"]
        if args.road_from is not None
        else []
    )
    config = resolve(args.config, [*args.overrides, *road], args.duration)
    if args.road_from is not None:
        from suspension_regen.blocks import build_road

        build_road(config)
    record = _new_bag_path(args)
    outcome = _reported(
        config["sim.duration_s"],
        lambda progress: run_graph(
            config,
            namespace=args.namespace,
            realtime=args.realtime,
            single_process=args.single_process,
            record=record,
            progress=progress,
            foxglove_port=args.foxglove,
        ),
    )
    if isinstance(outcome, int):
        return outcome
    _print_metrics({**outcome.metrics, **outcome.facts}, args.json)
    if record is not None:
        print(f"recorded {record}", file=sys.stderr)
    return 0


def _run_vehicle(args: argparse.Namespace) -> int:
    from suspension_regen.nodes.launcher import run_vehicle_graph
    from suspension_regen.vehicle import load_vehicle, vehicle_metrics

    given = [
        option
        for option, value in (
            ("--config", args.config),
            ("--road-from", args.road_from),
            ("--foxglove", args.foxglove),
            ("--namespace", None if args.namespace == "/suspension" else args.namespace),
        )
        if value is not None
    ]
    if given:
        raise ConfigError(
            f"--vehicle: {given[0]} is for one corner; a vehicle's corners take their config from"
            " the vehicle file and run under /front_left ... /rear_right"
        )
    vehicle = load_vehicle(
        None if args.vehicle == VEHICLE_DEFAULT else args.vehicle, args.overrides, args.duration
    )
    record = _new_bag_path(args)
    run = _reported(
        next(iter(vehicle.corners.values()))["sim.duration_s"],
        lambda progress: run_vehicle_graph(
            vehicle.corners,
            vehicle.body,
            realtime=args.realtime,
            single_process=args.single_process,
            record=record,
            progress=progress,
            shared_bus=vehicle.shared_bus,
        ),
    )
    if isinstance(run, int):
        return run
    facts = next(iter(run.corners.values())).facts
    metrics = vehicle_metrics({name: corner.metrics for name, corner in run.corners.items()})
    _print_metrics({**metrics, **run.vehicle_metrics, **facts}, args.json)
    if record is not None:
        print(f"recorded {record}", file=sys.stderr)
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from suspension_regen.plots import write_run_plots
    from suspension_regen.recording.evaluate import compare, evaluate_bag

    metrics, trace = evaluate_bag(args.bag, args.config, keep_trace=args.plots is not None)
    baseline = evaluate_bag(args.baseline, None)[0] if args.baseline is not None else None
    if args.plots is not None:
        from suspension_regen.recording.evaluate import config_of_bag

        write_run_plots(trace, config_of_bag(args.bag, args.config), args.plots)
    report = (
        metrics
        if baseline is None
        else {"metrics": metrics, "baseline": baseline, **compare(metrics, baseline)}
    )
    _print_metrics(report, args.json)
    return 0


def _replay(args: argparse.Namespace) -> int:
    from suspension_regen.recording.replay import replay

    try:
        with contextlib.ExitStack() as beside:
            if args.foxglove is not None:
                from suspension_regen.nodes.foxglove_bridge import bridge_process

                beside.enter_context(bridge_process(args.foxglove, "/suspension", every=True))
            sent = replay(args.bag, args.rate, args.topics, args.loop, args.delay)
    except KeyboardInterrupt:
        print("suspension-regen: replay interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(f"replayed {sent} messages from {args.bag}")
    return 0


def _recover(args: argparse.Namespace) -> int:
    from suspension_regen.recording.recover import recover_bag

    recovery = recover_bag(args.bag, args.out)
    if recovery.messages == 0:
        print(f"suspension-regen: nothing could be recovered from {args.bag}", file=sys.stderr)
    else:
        state = (
            "complete, nothing lost"
            if recovery.complete
            else "cut off: the tail after the last whole chunk is lost"
        )
        print(f"recovered {recovery.messages} messages into {recovery.out} ({state})")
    return recovery.exit_status


def _ride(args: argparse.Namespace) -> int:
    from suspension_regen.ride import TABLE3_SPEEDS_KMH, ride_comparison, row_dict

    config = resolve(args.config, args.overrides, args.duration)
    speeds = args.speeds or TABLE3_SPEEDS_KMH
    with Progress(2 * len(speeds) * config["sim.duration_s"], "ride") as progress:
        rows = ride_comparison(config, speeds, progress=progress)
    if args.json:
        print(
            json.dumps(
                {
                    "mode": config["active_controller.mode"],
                    "duration_s": config["sim.duration_s"],
                    "rows": [row_dict(row) for row in rows],
                }
            )
        )
        return 0
    print(
        f"ride: passive against {config['active_controller.mode']}"
        f" ({config['linkage_generator.clutch']} clutch), ISO 8608 grade B,"
        f" {config['sim.duration_s']:g} s per run, seed {config['road_profile.seed']}"
    )
    print(
        f"{'v (km/h)':>8} {'passive':>8} {'fed':>7} {'inhib.':>7} | {'paper':>6} {'paper':>6}"
        f" {'paper':>7} | {'harvest':>8} {'spent':>8} {'net':>8} {'self':>5} | {'tyre load':>9}"
    )
    print(
        f"{'':>8} {'(m/s^2)':>8} {'(m/s^2)':>7} {'(%)':>7} | {'pass.':>6} {'fed':>6} {'inh.(%)':>7}"
        f" | {'(J)':>8} {'(J)':>8} {'(J)':>8} {'pow.':>5} | {'fed/pass':>9}"
    )
    for row in rows:
        paper = (
            f"{row.paper_passive_rms_body_accel_mps2:>6.3f}"
            f" {row.paper_energy_fed_rms_body_accel_mps2:>6.3f}"
            f" {row.paper_inhibition_ratio_pct:>7.2f}"
            if row.paper_inhibition_ratio_pct is not None
            else f"{'-':>6} {'-':>6} {'-':>7}"
        )
        print(
            f"{row.speed_kmh:>8g} {row.passive_rms_body_accel_mps2:>8.3f}"
            f" {row.energy_fed_rms_body_accel_mps2:>7.3f} {row.inhibition_ratio_pct:>7.2f} |"
            f" {paper} | {row.harvested_energy_j:>8.1f} {row.actuation_energy_j:>8.1f}"
            f" {row.net_energy_j:>8.1f} {'yes' if row.self_powered else 'no':>5} |"
            f" {row.energy_fed_rms_dynamic_tire_load_n / row.passive_rms_dynamic_tire_load_n:>9.2f}"
        )
    return 0


def _tradeoff(args: argparse.Namespace) -> int:
    from dataclasses import asdict

    from suspension_regen.ride import (
        DEFAULT_GAINS,
        DEFAULT_VARIANTS,
        SWEEP_KEY,
        plot_tradeoff,
        tradeoff,
    )

    config = resolve(args.config, args.overrides, args.duration)
    gains = args.gains or DEFAULT_GAINS
    runs = 1 + len(gains) * len(DEFAULT_VARIANTS)
    with Progress(runs * config["sim.duration_s"], "tradeoff") as progress:
        points = tradeoff(config, gains, speed_kmh=args.speed, progress=progress)
    title = (
        f"grade B, {args.speed:g} km/h, {config['sim.duration_s']:g} s per run; labels:"
        f" {SWEEP_KEY.split('.')[-1]}"
    )
    with new_file(args.out, suffix=".png") as staging:
        plot_tradeoff(points, staging, title)
    if args.json:
        print(
            json.dumps(
                {
                    "plot": str(args.out),
                    "sweep_key": SWEEP_KEY,
                    "points": [asdict(point) for point in points],
                }
            )
        )
        return 0
    print(f"wrote {args.out}")
    print(f"{'clutch':>8} {'mode':>15} {'gain':>8} {'inhib. (%)':>10} {'net (W)':>8}")
    for point in points:
        print(
            f"{point.clutch:>8} {point.mode:>15} {point.gain:>8g}"
            f" {point.inhibition_ratio_pct:>10.2f} {point.net_energy_j / point.duration_s:>8.3f}"
        )
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from suspension_regen.studies.spec import load_spec
    from suspension_regen.studies.sweep import progress_bar, run_sweep

    spec = load_spec(args.spec)
    update, close = progress_bar()
    try:
        done, failed, skipped = run_sweep(
            spec, args.out, args.workers, args.scheduler, args.resume, update
        )
    finally:
        close()
    print(
        f"{done} tasks run ({failed} failed), {skipped} already done; results in"
        f" {args.out / 'results.csv'}, per point in {args.out / 'summary.csv'}"
    )
    return 0


def _optimize(args: argparse.Namespace) -> int:
    from suspension_regen.studies.optimize import (
        front_table,
        load_optimize_spec,
        run_optimize,
        suspension_problem,
    )
    from suspension_regen.studies.sweep import progress_bar

    spec = load_optimize_spec(args.spec)
    problem = suspension_problem(spec)
    update, close = progress_bar()
    try:
        front = run_optimize(
            spec, args.out, args.trials, args.workers, args.scheduler, args.resume, update, problem
        )
    finally:
        close()
    print(f"Pareto front ({len(front)} designs; {args.out / 'pareto.csv'}, pareto.png, designs/):")
    for line in front_table(problem, front):
        print(f"  {line}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status.

    SIGINT and SIGTERM interrupt any command the same way, whatever this process inherited (a
    background job of a shell ignores SIGINT): exit status 130 and one line on stderr.
    """
    SIGNALLED.clear()
    try:
        with interruptible():
            status = _command(argv)
            if SIGNALLED.is_set():  # the exception was lost where the signal landed
                raise KeyboardInterrupt
            return status
    except KeyboardInterrupt:
        print("suspension-regen: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except ImportError:
        if not SIGNALLED.is_set():
            raise
        print("suspension-regen: interrupted", file=sys.stderr)  # while a C extension loaded
        return EXIT_INTERRUPTED


def console_main() -> None:
    """Console entry point ``suspension-regen``: :func:`main`'s status as the process's.

    An interrupted command leaves at once with 130: the interpreter would otherwise report a
    Ctrl-C that landed while an extension module was loading as its own death by SIGINT, even
    though the command caught it and stopped cleanly. A reader that closes the output early
    (``| head``) ends the command quietly.
    """
    try:
        status = main()
    except BrokenPipeError:  # the reader (``| head``) has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        os._exit(0)
    if status == EXIT_INTERRUPTED:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    sys.exit(status)


def _command(argv: Sequence[str] | None) -> int:
    arguments = list(sys.argv[1:] if argv is None else argv)
    if arguments[:1] == ["foxglove"]:
        from suspension_regen.nodes.foxglove_bridge import main as bridge_main

        return bridge_main(arguments[1:])
    args = build_parser().parse_args(argv)
    try:
        commands = {
            "run": _run,
            "evaluate": _evaluate,
            "recover": _recover,
            "replay": _replay,
            "simulate": _simulate,
            "bench": _bench,
            "identify": _identify,
            "ride": _ride,
            "tradeoff": _tradeoff,
            "sweep": _sweep,
            "optimize": _optimize,
        }
        return commands[args.command](args)
    except (ConfigError, BagError) as error:
        print(f"suspension-regen: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except DivergenceError as error:
        print(f"suspension-regen: run failed: {error}", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    console_main()
