"""Per-step physics time of each block, as the graph's nodes pay it (issue 12): each block's step
methods (the wrappers around the compiled steps, which the nodes call) timed while the blocks are
stepped one call at a time from Python, as the nodes step them, in microseconds per step; beside
it, the whole step of that Python-stepped loop and of ``simulate``'s compiled loop.

    .venv/bin/python bench/bench_blocks.py [--duration S] [--set KEY=VALUE]...
"""

from __future__ import annotations

import argparse
import functools
import sys
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

from suspension_regen.config import resolve
from suspension_regen.model.controller import Controller
from suspension_regen.model.linkage_generator import LinkageGenerator
from suspension_regen.model.quarter_car import QuarterCar
from suspension_regen.model.rectifier_supercap import RectifierSupercap
from suspension_regen.model.road import RandomRoad
from suspension_regen.simulation import simulate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import step_blocks

NODES: dict[str, list[tuple[type, str]]] = {
    "road_profile": [(RandomRoad, "step")],
    "quarter_car": [(QuarterCar, "observe"), (QuarterCar, "advance")],
    "active_controller": [(Controller, "step")],
    "linkage_generator": [(LinkageGenerator, "step")],
    "rectifier_supercap": [(RectifierSupercap, "step")],
}


def timed(spent: dict[str, float], node: str, method: Callable[..., Any]) -> Callable[..., Any]:
    @functools.wraps(method)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        try:
            return method(*args, **kwargs)
        finally:
            spent[node] += time.perf_counter() - start

    return wrapper


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--set", action="append", default=[], dest="overrides")
    args = parser.parse_args()
    config = resolve(None, args.overrides, args.duration)
    simulate(resolve(None, args.overrides, 1.0), keep_trace=False)
    step_blocks(resolve(None, args.overrides, 1.0))
    start = time.perf_counter()
    result = simulate(config, keep_trace=False)
    compiled_wall = time.perf_counter() - start
    spent: dict[str, float] = defaultdict(float)
    originals = []
    for node, methods in NODES.items():
        for owner, name in methods:
            original = getattr(owner, name)
            originals.append((owner, name, original))
            setattr(owner, name, timed(spent, node, original))
    try:
        start = time.perf_counter()
        step_blocks(config)
        wall = time.perf_counter() - start
    finally:
        for owner, name, original in originals:
            setattr(owner, name, original)
    steps = result.metrics["steps"]
    print(
        f"{args.duration:g} s on the default config ({' '.join(args.overrides) or 'no overrides'}),"
        f" {steps} steps"
    )
    print(
        f"  blocks stepped from Python, as the nodes step them: {wall / steps * 1e6:.1f} us per"
        f" step in all ({args.duration / wall:.1f} x real time); of which"
    )
    for node in NODES:
        print(f"    {node:20s} {spent[node] / steps * 1e6:8.2f} us per step")
    print(
        f"  simulate's compiled loop: {compiled_wall / steps * 1e6:.2f} us per step"
        f" ({args.duration / compiled_wall:.0f} x real time)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
