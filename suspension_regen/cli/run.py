"""``run``: the node graph, one corner or a whole car, recorded, and its metrics."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from suspension_regen.cli.arguments import (
    VEHICLE_DEFAULT,
    add_config_arguments,
    add_foxglove_option,
    add_json_option,
    add_vehicle_option,
    external_node,
    fresh_bag,
    namespace,
    positive_seconds,
    print_metrics,
)
from suspension_regen.config import resolve
from suspension_regen.errors import ConfigError
from suspension_regen.interrupts import EXIT_INTERRUPTED
from suspension_regen.model.kinds import Exchange
from suspension_regen.progress import Progress


def add_parsers(commands: Any) -> None:
    """The ``run`` command."""
    run = commands.add_parser("run", help="run the node graph and print its metrics")
    add_config_arguments(run, "default.yaml")
    run.add_argument(
        "--realtime",
        action="store_true",
        help="pace the graph to the wall clock (default: lockstep, as fast as it goes)",
    )
    run.add_argument(
        "--namespace",
        type=namespace,
        default="/suspension",
        metavar="NS",
        help="namespace of the graph's nodes and topics (default /suspension)",
    )
    processes = run.add_mutually_exclusive_group()
    processes.add_argument(
        "--single-process",
        dest="single_process",
        action="store_true",
        default=True,
        help="compose the nodes in one executor in this process (the default)",
    )
    processes.add_argument(
        "--multi-process",
        dest="single_process",
        action="store_false",
        help="start one process per node (what a graph spread over several hosts does)",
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
        type=fresh_bag,
        metavar="PATH",
        help="bag directory to record the run in (default: bags/run-<date>-<time>)",
    )
    recording.add_argument("--no-record", action="store_true", help="do not record the run")
    add_json_option(run, "the metrics")
    add_foxglove_option(run, "the graph's topics")
    run.add_argument(
        "--external",
        action="append",
        default=[],
        type=external_node,
        metavar="NODE",
        help="do not start this block: a node outside the graph stands in for it, following the"
        " stepping contract (docs/outside_nodes.md); for a vehicle CORNER/BLOCK or '*/BLOCK';"
        " repeatable",
    )
    run.add_argument(
        "--external-timeout",
        type=positive_seconds,
        default=30.0,
        metavar="S",
        help="how long to wait for the outside nodes' topics before giving up (default 30)",
    )
    add_vehicle_option(
        run,
        "four corners under /front_left ... /rear_right on one two-track road, one /clock, one bag",
    )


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


def _graph_options(args: argparse.Namespace, record: Path | None) -> dict[str, Any]:
    """What a run of one corner and a vehicle's take alike from the command line."""
    from suspension_regen.graph.processes import OutsideNodes

    return {
        "realtime": args.realtime,
        "single_process": args.single_process,
        "record": record,
        "outside": OutsideNodes(frozenset(args.external), args.external_timeout),
    }


def run_command(args: argparse.Namespace) -> int:
    from suspension_regen.graph.run import run_graph

    if args.vehicle is not None:
        return _run_vehicle(args)
    cornered = [entry for entry in args.external if "/" in entry]
    if cornered:
        raise ConfigError(
            f"--external {cornered[0]}: a corner's block is for a vehicle (--vehicle); a run of"
            " one corner takes the block's name alone"
        )
    road = (
        ["road_profile.profile=recorded", f"road_profile.recorded_bag={args.road_from.resolve()}"]
        if args.road_from is not None
        else []
    )
    config = resolve(args.config, [*args.overrides, *road], args.duration)
    if args.external and config["sim.exchange"] == Exchange.PIPELINED:
        raise ConfigError(
            f"--external {args.external[0]}: an outside node steps in the sequential exchange"
            " (docs/outside_nodes.md); sim.exchange: pipelined needs the graph's own plant and"
            " controller for their prediction and law"
        )
    if args.road_from is not None:
        from suspension_regen.blocks import build_road

        build_road(config)
    record = _new_bag_path(args)
    outcome = _reported(
        config["sim.duration_s"],
        lambda progress: run_graph(
            config,
            namespace=args.namespace,
            progress=progress,
            foxglove_port=args.foxglove,
            **_graph_options(args, record),
        ),
    )
    if isinstance(outcome, int):
        return outcome
    print_metrics({**outcome.metrics, **outcome.facts}, args.json)
    if record is not None:
        print(f"recorded {record}", file=sys.stderr)
    return 0


def _run_vehicle(args: argparse.Namespace) -> int:
    from suspension_regen.graph.run import run_vehicle_graph
    from suspension_regen.graph.vehicle_audit import vehicle_stand_ins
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
    stood_in = vehicle_stand_ins(vehicle.body is not None, vehicle.shared_bus)
    for entry in args.external:
        block = entry.rpartition("/")[2]
        if "/" not in entry:
            raise ConfigError(
                f"--vehicle: --external {entry} names no corner; give CORNER/{entry} (CORNER:"
                f" {', '.join(vehicle.corners)}) or '*/{entry}' for every corner"
            )
        if block in stood_in:
            raise ConfigError(
                f"--external {entry}: this vehicle's {block} is one node for the whole car"
                f" ({stood_in[block]}), not a corner's block"
            )
    record = _new_bag_path(args)
    run = _reported(
        next(iter(vehicle.corners.values()))["sim.duration_s"],
        lambda progress: run_vehicle_graph(
            vehicle.corners,
            vehicle.body,
            progress=progress,
            shared_bus=vehicle.shared_bus,
            **_graph_options(args, record),
        ),
    )
    if isinstance(run, int):
        return run
    facts = dict(next(iter(run.corners.values())).facts)
    outside = [
        c.facts["external_nodes"] for c in run.corners.values() if "external_nodes" in c.facts
    ]
    if outside:
        facts["external_nodes"] = ",".join(outside)
    metrics = vehicle_metrics({name: corner.metrics for name, corner in run.corners.items()})
    print_metrics({**metrics, **run.vehicle_metrics, **facts}, args.json)
    if record is not None:
        print(f"recorded {record}", file=sys.stderr)
    return 0
