"""What the benchmarks share: their command line and the best-of timing."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections.abc import Callable
from typing import Any, TypeVar

Result = TypeVar("Result")


def best_of(repeat: int, job: Callable[[], Result]) -> tuple[float, Result]:
    """Smallest wall time of ``repeat`` runs of ``job``, and the last run's result."""
    start = time.perf_counter()
    result = job()
    best = time.perf_counter() - start
    for _ in range(repeat - 1):
        start = time.perf_counter()
        result = job()
        best = min(best, time.perf_counter() - start)
    return best, result


def arguments(doc: str, duration_s: float, repeat: int) -> argparse.Namespace:
    """``--duration`` (simulated seconds per run) and ``--repeat`` (runs per contender, the best is
    kept) of a benchmark whose module docstring is ``doc``.
    """
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument(
        "--duration",
        type=float,
        default=duration_s,
        help=f"simulated seconds per run (default {duration_s:g})",
    )
    parser.add_argument(
        "--repeat",
        type=int,
        default=repeat,
        help=f"runs per contender; the best is kept (default {repeat})",
    )
    return parser.parse_args()


def step_blocks(config: Any) -> float:
    """The blocks of ``config`` stepped one call at a time from Python, as the graph's nodes step
    them (``simulation.step_blocks``); the benchmarks' baseline for the compiled loop. Returns
    the energy audit's input (the work the suspension did on the linkage and on the bump
    stops), which equals the compiled loop's to rounding.
    """
    from suspension_regen.simulation import step_blocks as stepped

    done = stepped(config)
    return float(done.linkage_input_j + done.plant.end_stop_j)


def console_json(arguments: list[str], before: tuple[str, ...] = ()) -> dict[str, Any]:
    """What ``suspension-regen ARGUMENTS`` (with ``--json``) prints, started as a user starts it
    (``before``: a wrapper such as ``/usr/bin/time``); a failed command ends the benchmark."""
    done = subprocess.run(
        [*before, sys.executable, "-m", "suspension_regen.console", *arguments],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise SystemExit(f"{arguments[0]} failed: {done.stderr.strip()}")
    result: dict[str, Any] = json.loads(done.stdout)
    return result
