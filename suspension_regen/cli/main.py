"""``suspension-regen``: command-line entry point.

Exit status: 0 on success, 2 on bad input (one line on stderr naming what was wrong
and what is allowed; nothing is written).

The parser gathers the command groups' own; ``HANDLERS`` maps each command to its handler.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence

from suspension_regen import __version__
from suspension_regen.cli import paper, recordings, run, simulate, studies
from suspension_regen.cli.arguments import EXIT_BAD_INPUT, EXIT_FAILED, Parser
from suspension_regen.errors import BagError, ConfigError, DivergenceError
from suspension_regen.interrupts import EXIT_INTERRUPTED, SIGNALLED, interruptible


def build_parser() -> argparse.ArgumentParser:
    """The CLI's argument parser: each command group's parsers (``cli.simulate``, ``cli.run``,
    ``cli.recordings``, ``cli.paper``, ``cli.studies``) under one."""
    parser = Parser(
        prog="suspension-regen", description="Energy-regenerating suspension simulator."
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    simulate.add_parsers(commands)
    run.add_parsers(commands)
    recordings.add_parsers(commands)
    paper.add_parsers(commands)
    commands.add_parser(
        "foxglove",
        help="relay the graph's topics to Foxglove over WebSocket (suspension-regen foxglove"
        " --help)",
        add_help=False,
    )
    studies.add_parsers(commands)
    return parser


HANDLERS: dict[str, Callable[[argparse.Namespace], int]] = {
    "run": run.run_command,
    "evaluate": recordings.evaluate_command,
    "recover": recordings.recover_command,
    "replay": recordings.replay_command,
    "simulate": simulate.simulate_command,
    "bench": paper.bench_command,
    "identify": paper.identify_command,
    "ride": paper.ride_command,
    "tradeoff": paper.tradeoff_command,
    "sweep": studies.sweep_command,
    "optimize": studies.optimize_command,
}
"""Each command's handler, by the command's name."""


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
        return HANDLERS[args.command](args)
    except (ConfigError, BagError) as error:
        print(f"suspension-regen: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except DivergenceError as error:
        print(f"suspension-regen: run failed: {error}", file=sys.stderr)
        return EXIT_FAILED
