"""What the benchmarks share: their command line and the best-of timing."""

from __future__ import annotations

import argparse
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
    them (each block's wrapper around its compiled step), in the exchange order of
    ``model.chain.run_steps``; the benchmarks' baseline for the compiled loop. Returns the energy
    audit's input (the work the suspension did on the linkage and on the bump stops), which
    equals the compiled loop's to rounding.
    """
    from suspension_regen.blocks import (
        build_controller,
        build_harvester,
        build_plant,
        build_road,
        build_storage,
        step_count,
    )
    from suspension_regen.model.kinds import ControllerMode

    road = build_road(config)
    sample = road.step()
    plant = build_plant(config, sample.height_m)
    chain = config["active_controller.mode"] != ControllerMode.PASSIVE
    controller, harvester, storage = (
        build_controller(config),
        build_harvester(config),
        build_storage(config),
    )
    mechanical_input_j = 0.0
    for _ in range(step_count(config)):
        upcoming = road.step()
        state = plant.observe(sample.height_m)
        force = 0.0
        if chain:
            command = controller.step(state, storage.capacitor_voltage_v)
            source_v, source_ohm = storage.thevenin()
            harvest = harvester.step(
                state.suspension_travel_m,
                state.body_velocity_mps - state.wheel_velocity_mps,
                state.body_accel_mps2 - state.wheel_accel_mps2,
                source_v,
                source_ohm,
                command.force_n,
                command.drive,
            )
            storage.step(harvest.dc_charge_c, harvest.dc_square_a2s)
            force = harvest.force_n
        mechanical_input_j -= plant.advance(sample.height_m, upcoming.height_m, force)
        sample = upcoming
    return mechanical_input_j + plant.end_stop_j
