"""``evaluate``, ``replay`` and ``recover``: the commands over recordings."""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path
from typing import Any

from suspension_regen.cli.arguments import (
    add_foxglove_option,
    add_json_option,
    fresh_bag,
    fresh_directory,
    positive_seconds,
    print_metrics,
    rate,
)
from suspension_regen.interrupts import EXIT_INTERRUPTED


def add_parsers(commands: Any) -> None:
    """The ``evaluate``, ``replay`` and ``recover`` commands."""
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
        type=fresh_directory,
        metavar="DIR",
        help="write PNG plots (accelerations, current, storage, road PSD) to a new directory",
    )
    add_json_option(evaluate, "the metrics")

    replay = commands.add_parser(
        "replay", help="publish a recording with its recorded timing and /clock, as if live"
    )
    replay.add_argument("bag", type=Path, metavar="BAG", help="rosbag2 directory or .mcap file")
    replay.add_argument(
        "--rate",
        type=rate,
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
        type=positive_seconds,
        default=1.0,
        metavar="S",
        help=(
            "wait before the first message and after the last, for subscribers to match (default 1)"
        ),
    )
    add_foxglove_option(replay, "the replayed topics")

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
        type=fresh_bag,
        metavar="OUT",
        help="new bag directory (default: BAG-recovered)",
    )


def evaluate_command(args: argparse.Namespace) -> int:
    from suspension_regen.plots import write_run_plots
    from suspension_regen.tools.evaluate import compare, evaluate_bag

    metrics, trace = evaluate_bag(args.bag, args.config, keep_trace=args.plots is not None)
    baseline = evaluate_bag(args.baseline, None)[0] if args.baseline is not None else None
    if args.plots is not None:
        from suspension_regen.tools.evaluate import config_of_bag

        write_run_plots(trace, config_of_bag(args.bag, args.config), args.plots)
    report = (
        metrics
        if baseline is None
        else {"metrics": metrics, "baseline": baseline, **compare(metrics, baseline)}
    )
    print_metrics(report, args.json)
    return 0


def replay_command(args: argparse.Namespace) -> int:
    from suspension_regen.tools.replay import replay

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


def recover_command(args: argparse.Namespace) -> int:
    from suspension_regen.tools.recover import recover_bag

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
