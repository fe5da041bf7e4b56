"""Offline runner: the model blocks composed with the node graph's exchange semantics.

Every block steps once per exchange period ``1 / sim.rate_hz`` and hands on one
value per signal per step, in the order the graph's messages flow within a step:

1. the road reports its sample at ``t_k`` and, one step ahead, at ``t_k+1`` (the
   road ahead of the tyre is known; the plant ramps between the two);
2. the quarter car reports its state at ``t_k`` (with that road height);
3. the controller turns that state, and the supercapacitor voltage after the previous
   step, into its command for the step (a force and a drive mode);
4. unless `passive`, the linkage-generator takes the state (travel and its rate), the
   command and the bus as it stood after the previous step, and returns its force and
   the charge it delivered (negative when it drew); the rectifier-supercapacitor bus
   takes that charge;
5. the quarter car holds the linkage's force over the period and advances to ``t_k+1``.

The plant starts at rest in static equilibrium on the first road sample.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from suspension_regen.blocks import (
    build_controller,
    build_linkage_generator,
    build_quarter_car,
    build_rectifier_supercap,
    build_road,
    chain_arrays,
    compile_lock,
    period_s,
    step_count,
)
from suspension_regen.config import Config
from suspension_regen.errors import DivergenceError
from suspension_regen.metrics import MetricsAccumulator
from suspension_regen.model.chain import (
    ACTIVE_CONTROLLER_BLOCK,
    EXCHANGE_SLOTS,
    LINKAGE_GENERATOR_BLOCK,
    QUARTER_CAR_BLOCK,
    RECTIFIER_SUPERCAP_BLOCK,
    ROAD_PROFILE_BLOCK,
    run_steps,
    run_steps_pipelined,
)
from suspension_regen.model.energy import EnergyAudit
from suspension_regen.model.energy import audit as energy_audit
from suspension_regen.model.kinds import Exchange
from suspension_regen.progress import Progress
from suspension_regen.trace_columns import (
    ENERGY_COLUMNS,
    PLANT_COLUMNS,
    trace_columns,
)


@dataclass(frozen=True)
class RunResult:
    """Time series of every signal, one row per exchange step (empty unless kept), the run's
    metrics and energy audit.
    """

    config: Config
    trace: dict[str, np.ndarray]
    metrics: dict[str, Any]
    audit: EnergyAudit | None


BLOCK_STEPS = 4096
"""Steps a run holds before it hands them on (to its metrics, to ``on_block``, to ``progress``):
its memory, unless the trace is kept."""

TraceBlock = dict[str, np.ndarray]
_BLOCK_NAMES = {
    ROAD_PROFILE_BLOCK: "road_profile",
    QUARTER_CAR_BLOCK: "quarter_car",
    ACTIVE_CONTROLLER_BLOCK: "active_controller",
    LINKAGE_GENERATOR_BLOCK: "linkage_generator",
    RECTIFIER_SUPERCAP_BLOCK: "rectifier_supercap",
}


def _diverged_block(row: np.ndarray) -> str:
    """The first block, in the order a step passes through them, whose output is not finite."""
    energy = row[len(PLANT_COLUMNS) :]
    if energy.size:
        if not math.isfinite(energy[0]):
            return "active_controller"
        if not math.isfinite(float(np.sum(energy[2:17]))):
            return "linkage_generator"
        if not math.isfinite(float(np.sum(energy[17:]))):
            return "rectifier_supercap"
    return "quarter_car"


def simulate(
    config: Config,
    progress: Progress | None = None,
    keep_trace: bool = True,
    on_block: Callable[[TraceBlock], None] | None = None,
) -> RunResult:
    """Run the blocks for ``sim.duration_s`` and compute the metrics (``progress`` counts the
    simulated time as it goes).

    The blocks step in the compiled loop ``model.chain.run_steps``, ``BLOCK_STEPS`` steps at a
    time; the metrics are accumulated block by block, and each block of the trace is handed to
    ``on_block`` (to stream it to a file); only with ``keep_trace`` does the result hold the whole
    trace, so a run without it stays flat in memory however long it is. Without either, the
    metrics read the loop's own table in place (no copy to allocate, page in and free).
    """
    road = build_road(config)
    first = road.step()
    sample = np.array(first)
    plant = build_quarter_car(config, first.height_m)
    with_chain = config.has_energy_chain
    controller = build_controller(config)
    linkage_generator = build_linkage_generator(config)
    storage = build_rectifier_supercap(config)
    columns = trace_columns(config)
    accumulator = MetricsAccumulator(config)
    kept: list[np.ndarray] = []
    table = np.zeros((BLOCK_STEPS, len(PLANT_COLUMNS) + len(ENERGY_COLUMNS)))
    record = np.zeros(4)
    steps = step_count(config)
    done = 0
    blocks = (road, plant, controller, linkage_generator, storage)
    loop = _loop(config)
    with compile_lock():  # the loop and every step it calls compile, or load, at its first call
        loop(0, *_loop_arguments(sample, with_chain, blocks, record, done, table))
    while done < steps:
        count = min(BLOCK_STEPS, steps - done)
        road.reserve(count)
        try:
            arguments = _loop_arguments(sample, with_chain, blocks, record, done, table)
            ran = int(loop(count, *arguments))
        except (ArithmeticError, ValueError) as error:
            raise _failed(record, error) from None
        if record[3]:
            raise DivergenceError(
                f"step {done + ran}: the {_diverged_block(table[ran, : len(columns)])} block's"
                " state is no longer finite; the run diverged"
            )
        block_table = table[:ran, : len(columns)]
        if keep_trace or on_block is not None:
            block_table = block_table.copy()
        if keep_trace:
            kept.append(block_table)
        block_trace = {name: block_table[:, column] for column, name in enumerate(columns)}
        accumulator.add_trace(block_trace)
        if on_block is not None:
            on_block(block_trace)
        done += ran
        if progress is not None:
            progress.advance(ran * period_s(config))
    audit = None
    if with_chain:
        audit = energy_audit(
            float(record[2]),
            linkage_generator.ledger,
            storage.ledger,
            steps,
            storage.capacitor_voltage_v,
            plant.end_stop_j,
        )
    trace_table = np.concatenate(kept) if kept else np.zeros((0, len(columns)))
    return RunResult(
        config=config,
        trace={name: trace_table[:, column] for column, name in enumerate(columns)},
        metrics=accumulator.metrics(audit, plant.air_time_s, plant.end_stop_time_s),
        audit=audit,
    )


def _loop(config: Config) -> Callable[..., int]:
    """The compiled loop of ``config``'s exchange (``sim.exchange``): ``run_steps``, or
    ``run_steps_pipelined`` with what the exchange carries from one block of steps to the next
    (a run with no energy chain has nothing to pipeline)."""
    if config["sim.exchange"] != Exchange.PIPELINED or not config.has_energy_chain:
        return run_steps
    carried = np.zeros(EXCHANGE_SLOTS)

    def pipelined(steps: int, *arguments: Any) -> int:
        sample, road_s, road_a, plant_s, plant_a, _, chain, record, first, table = arguments
        return int(
            run_steps_pipelined(
                steps,
                sample,
                road_s,
                road_a,
                plant_s,
                plant_a,
                chain,
                record,
                first,
                table,
                carried,
            )
        )

    return pipelined


def _loop_arguments(
    sample: np.ndarray,
    with_chain: bool,
    blocks: tuple[Any, ...],
    record: np.ndarray,
    done: int,
    table: np.ndarray,
) -> tuple[Any, ...]:
    """The compiled loop's arguments after its count of steps: the blocks' arrays read afresh
    for each block of steps (a random road lays itself further ahead into new arrays), the
    loop's record, the first step and the table."""
    road, plant, controller, linkage_generator, storage = blocks
    return (
        sample,
        road.state,
        road.kernel_arrays,
        plant.state,
        plant.kernel_arrays,
        with_chain,
        chain_arrays(controller, linkage_generator, storage),
        record,
        done,
        table,
    )


def _failed(record: np.ndarray, error: Exception) -> DivergenceError:
    """The divergence a block's exception inside the compiled loop means, naming its step and
    block (the loop's ``record``)."""
    return DivergenceError(
        f"step {int(record[0])}: the {_BLOCK_NAMES[int(record[1])]} block failed"
        f" ({error.__class__.__name__}: {error}); the run diverged"
    )


class SteppedBlocks(NamedTuple):
    """The blocks after :func:`step_blocks`, and the work the suspension did on the linkage."""

    linkage_input_j: float
    plant: Any
    linkage_generator: Any
    storage: Any


def step_blocks(
    config: Config, on_harvest: Callable[[Any, Any], None] | None = None
) -> SteppedBlocks:
    """The blocks of ``config`` stepped one call at a time from Python, as the graph's nodes step
    them (each block's wrapper around its compiled step), in the exchange order of
    ``model.chain.run_steps``: the baseline the benchmarks time the compiled loop against, and
    the path a test can reach into between blocks (``on_harvest(linkage_generator, step)`` after
    each linkage-generator step)."""
    road = build_road(config)
    sample = road.step()
    plant = build_quarter_car(config, sample.height_m)
    chain = config.has_energy_chain
    controller, linkage_generator, storage = (
        build_controller(config),
        build_linkage_generator(config),
        build_rectifier_supercap(config),
    )
    linkage_input_j = 0.0
    for _ in range(step_count(config)):
        upcoming = road.step()
        state = plant.observe(sample.height_m)
        force = 0.0
        if chain:
            command = controller.step(state, storage.capacitor_voltage_v)
            harvest = linkage_generator.step(
                state.suspension_travel_m,
                state.body_velocity_mps - state.wheel_velocity_mps,
                state.body_accel_mps2 - state.wheel_accel_mps2,
                *storage.thevenin(),
                command.force_n,
                command.drive,
            )
            if on_harvest is not None:
                on_harvest(linkage_generator, harvest)
            storage.step(harvest.dc_charge_c, harvest.dc_square_a2s)
            force = harvest.force_n
        linkage_input_j -= plant.advance(sample.height_m, upcoming.height_m, force)
        sample = upcoming
    return SteppedBlocks(linkage_input_j, plant, linkage_generator, storage)
