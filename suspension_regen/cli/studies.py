"""``sweep`` and ``optimize``: design studies on Dask."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from suspension_regen.cli.arguments import add_cluster_options, count


def add_parsers(commands: Any) -> None:
    """The ``sweep`` and ``optimize`` commands."""
    sweep = commands.add_parser(
        "sweep", help="run a sweep spec (grid, zipped lists, seeds) on Dask, one simulate a task"
    )
    sweep.add_argument("spec", type=Path, metavar="SPEC.yaml", help="the sweep spec")
    sweep.add_argument(
        "--out", type=Path, required=True, metavar="DIR", help="new directory for the results"
    )
    add_cluster_options(sweep)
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
        "--trials", type=count, metavar="N", help="designs to try in all (default: the spec's)"
    )
    add_cluster_options(search)
    search.add_argument(
        "--resume", action="store_true", help="continue the study stored in DIR/study.log"
    )


def sweep_command(args: argparse.Namespace) -> int:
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


def optimize_command(args: argparse.Namespace) -> int:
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
