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
from array import array
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from suspension_regen.blocks import (
    build_controller,
    build_harvester,
    build_plant,
    build_road,
    build_storage,
    period_s,
    step_count,
    warm_up_harvester,
)
from suspension_regen.config import Config
from suspension_regen.errors import DivergenceError
from suspension_regen.metrics import MetricsAccumulator
from suspension_regen.model.energy import EnergyAudit
from suspension_regen.model.energy import audit as energy_audit
from suspension_regen.model.kinds import ControllerMode, Drive
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.model.road import RoadSample
from suspension_regen.progress import Progress


class Actuation(NamedTuple):
    """The actuator's part of a step: the force held over it and the work it did on the plant."""

    actuator_force_n: float
    actuator_work_j: float


class EnergyRow(NamedTuple):
    """The energy chain's signals in one step of a run's trace."""

    commanded_force_n: float
    drive_mode: float
    """The drive's code (``model.harvester.Drive.code``)."""
    linkage_force_n: float
    disc_angle_rad: float
    disc_speed_rad_s: float
    disc_torque_n_m: float
    rotor_angle_rad: float
    rotor_speed_rad_s: float
    electromagnetic_torque_n_m: float
    clutch_engaged: float
    linkage_end_stop: float
    phase_current_a_a: float
    phase_current_b_a: float
    phase_current_c_a: float
    dc_peak_current_a: float
    bus_power_w: float
    mechanical_power_w: float
    capacitor_voltage_v: float
    bus_voltage_v: float
    bus_current_a: float


PLANT_COLUMNS: tuple[str, ...] = RoadSample._fields + QuarterCarState._fields + Actuation._fields
ENERGY_COLUMNS: tuple[str, ...] = EnergyRow._fields


class EnergyChain:
    """Controller, linkage-generator and bus composed for one step, as the graph exchanges them."""

    def __init__(self, config: Config) -> None:
        self.controller = build_controller(config)
        self.harvester = build_harvester(config)
        self.storage = build_storage(config)
        self.period_s = period_s(config)
        self.mechanical_input_j = 0.0

    def step(self, state: QuarterCarState) -> EnergyRow:
        """The command, the linkage's response and the bus after it, for a plant at ``state``."""
        command = self.controller.step(state, self.storage.capacitor_voltage_v)
        source_v, source_ohm = self.storage.thevenin()
        harvest = self.harvester.step(
            state.suspension_travel_m,
            state.body_velocity_mps - state.wheel_velocity_mps,
            state.body_accel_mps2 - state.wheel_accel_mps2,
            source_v,
            source_ohm,
            command.force_n,
            command.drive,
        )
        bus = self.storage.step(harvest.dc_charge_c, harvest.dc_square_a2s)
        return EnergyRow(
            command.force_n,
            Drive(command.drive).code,
            harvest.force_n,
            harvest.disc_angle_rad,
            harvest.disc_speed_rad_s,
            harvest.disc_torque_n_m,
            harvest.rotor_angle_rad,
            harvest.rotor_speed_rad_s,
            harvest.electromagnetic_torque_n_m,
            float(harvest.engaged),
            float(harvest.end_stop),
            *harvest.phase_currents_a,
            harvest.dc_peak_current_a,
            harvest.dc_energy_j / self.period_s,
            harvest.mechanical_energy_j / self.period_s,
            bus.capacitor_voltage_v,
            bus.terminal_voltage_v,
            bus.terminal_current_a,
        )

    def audit(self, steps: int, stops_j: float) -> EnergyAudit:
        """Where the energy went over ``steps`` steps, from every block's ledger (``stops_j``: the
        plant's bump stops' share).
        """
        return energy_audit(
            self.mechanical_input_j,
            self.harvester.ledger,
            self.storage.ledger,
            steps,
            self.storage.capacitor_voltage_v,
            stops_j,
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


def trace_columns(config: Config) -> tuple[str, ...]:
    """Signals a run of this config records: the plant's, and the energy chain's unless passive."""
    return (
        PLANT_COLUMNS
        if config["active_controller.mode"] == ControllerMode.PASSIVE
        else PLANT_COLUMNS + ENERGY_COLUMNS
    )


PROGRESS_EVERY_STEPS = 1000
BLOCK_STEPS = 4096
"""Steps a run holds before it hands them on (to its metrics, to ``on_block``): its memory, unless
the trace is kept."""

TraceBlock = dict[str, np.ndarray]


def _diverged_block(state: QuarterCarState, work: float, energy: EnergyRow | None) -> str:
    """The first block, in the order a step passes through them, whose output is not finite."""
    if energy is not None:
        if not math.isfinite(energy.commanded_force_n):
            return "active_controller"
        if not math.isfinite(sum(energy[2:17])):
            return "linkage_generator"
        if not math.isfinite(sum(energy[17:])):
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

    The metrics are accumulated as the run goes, ``BLOCK_STEPS`` steps at a time, and each block
    of the trace is handed to ``on_block`` (to stream it to a file); only with ``keep_trace``
    does the result hold the whole trace, so a run without it stays flat in memory however long
    it is.
    """
    road = build_road(config)
    first = road.step()
    plant = build_plant(config, first.height_m)
    chain = None
    if config["active_controller.mode"] != ControllerMode.PASSIVE:
        warm_up_harvester(config)
        chain = EnergyChain(config)
    columns = trace_columns(config)
    accumulator = MetricsAccumulator(config)
    kept: list[np.ndarray] = []

    def hand_on(values: array[float]) -> None:
        table = np.array(values, dtype=float).reshape(-1, len(columns))
        block_trace = {name: table[:, column] for column, name in enumerate(columns)}
        accumulator.add_trace(block_trace)
        if on_block is not None:
            on_block(block_trace)
        if keep_trace:
            kept.append(table)

    values = array("d")
    sample = first
    steps = step_count(config)
    block = ""
    for step in range(steps):
        if progress is not None and step % PROGRESS_EVERY_STEPS == 0 and step:
            progress.advance(PROGRESS_EVERY_STEPS * period_s(config))
        try:
            block = "road_profile"
            upcoming = road.step()
            block = "quarter_car"
            state = plant.observe(sample.height_m)
            block = "linkage_generator"
            energy = None if chain is None else chain.step(state)
            force = 0.0 if energy is None else energy.linkage_force_n
            block = "quarter_car"
            work = plant.advance(sample.height_m, upcoming.height_m, force)
        except (ArithmeticError, ValueError) as error:
            raise DivergenceError(
                f"step {step}: the {block} block failed ({error.__class__.__name__}: {error});"
                " the run diverged"
            ) from None
        if not math.isfinite(work + state.body_position_m + state.wheel_velocity_mps) or (
            energy is not None and not math.isfinite(sum(energy))
        ):
            raise DivergenceError(
                f"step {step}: the {_diverged_block(state, work, energy)} block's state is no"
                " longer finite; the run diverged"
            )
        values.extend(sample)
        values.extend(state)
        values.extend(Actuation(force, work))
        if chain is not None and energy is not None:
            chain.mechanical_input_j -= work
            values.extend(energy)
        sample = upcoming
        if (step + 1) % BLOCK_STEPS == 0:
            hand_on(values)
            values = array("d")
    if values:
        hand_on(values)
    audit = None if chain is None else chain.audit(steps, plant.end_stop_j)
    table = np.concatenate(kept) if kept else np.zeros((0, len(columns)))
    return RunResult(
        config=config,
        trace={name: table[:, column] for column, name in enumerate(columns)},
        metrics=accumulator.metrics(audit, plant.air_time_s, plant.end_stop_time_s),
        audit=audit,
    )
