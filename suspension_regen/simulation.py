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

from array import array
from dataclasses import dataclass
from typing import Any

import numpy as np

from suspension_regen.blocks import build_controller, build_harvester, build_road, build_storage, period_s, quarter_car_parameters, step_count
from suspension_regen.config import Config
from suspension_regen.metrics import compute_metrics
from suspension_regen.model.harvester import DRIVES
from suspension_regen.model.energy import EnergyAudit
from suspension_regen.model.energy import audit as energy_audit
from suspension_regen.model.quarter_car import QuarterCar, QuarterCarState
from suspension_regen.model.road import RoadSample

PLANT_COLUMNS: tuple[str, ...] = RoadSample._fields + QuarterCarState._fields + ("actuator_force_n", "actuator_work_j")
ENERGY_COLUMNS: tuple[str, ...] = (
    "commanded_force_n",
    "drive_mode",
    "linkage_force_n",
    "disc_angle_rad",
    "disc_speed_rad_s",
    "disc_torque_n_m",
    "rotor_angle_rad",
    "rotor_speed_rad_s",
    "electromagnetic_torque_n_m",
    "clutch_engaged",
    "linkage_end_stop",
    "phase_current_a_a",
    "phase_current_b_a",
    "phase_current_c_a",
    "dc_peak_current_a",
    "bus_power_w",
    "mechanical_power_w",
    "capacitor_voltage_v",
    "bus_voltage_v",
    "bus_current_a",
)


@dataclass(frozen=True)
class RunResult:
    """Time series of every signal, one row per exchange step, the run's metrics and energy audit."""

    config: Config
    trace: dict[str, np.ndarray]
    metrics: dict[str, Any]
    audit: EnergyAudit | None


def trace_columns(config: Config) -> tuple[str, ...]:
    """Signals a run of this config records: the plant's, and the energy chain's unless passive."""
    return PLANT_COLUMNS if config["active_controller.mode"] == "passive" else PLANT_COLUMNS + ENERGY_COLUMNS


def simulate(config: Config) -> RunResult:
    """Run the blocks for ``sim.duration_s`` and compute the metrics."""
    road = build_road(config)
    first = road.step()
    plant = QuarterCar(quarter_car_parameters(config), period_s(config), first.height_m)
    values = array("d")
    sample = first
    steps = step_count(config)
    audit: EnergyAudit | None = None
    if config["active_controller.mode"] == "passive":
        for _ in range(steps):
            upcoming = road.step()
            state = plant.observe(sample.height_m)
            force = 0.0
            work = plant.advance(sample.height_m, upcoming.height_m, force)
            values.extend(sample)
            values.extend(state)
            values.append(force)
            values.append(work)
            sample = upcoming
    else:
        controller = build_controller(config)
        harvester = build_harvester(config)
        storage = build_storage(config)
        dt = period_s(config)
        mechanical_input = 0.0
        for _ in range(steps):
            upcoming = road.step()
            state = plant.observe(sample.height_m)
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
            bus = storage.step(harvest.dc_charge_c, harvest.dc_square_a2s)
            force = harvest.force_n
            work = plant.advance(sample.height_m, upcoming.height_m, force)
            mechanical_input -= work
            values.extend(sample)
            values.extend(state)
            values.append(force)
            values.append(work)
            values.extend(
                (
                    command.force_n,
                    float(DRIVES.index(command.drive)),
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
                    harvest.dc_energy_j / dt,
                    harvest.mechanical_energy_j / dt,
                    bus.capacitor_voltage_v,
                    bus.terminal_voltage_v,
                    bus.terminal_current_a,
                )
            )
            sample = upcoming
        audit = energy_audit(mechanical_input, harvester.ledger, storage.ledger, steps, storage.capacitor_voltage_v)
    columns = trace_columns(config)
    table = np.frombuffer(values, dtype=float).reshape(-1, len(columns))
    trace = {name: table[:, column] for column, name in enumerate(columns)}
    return RunResult(config=config, trace=trace, metrics=compute_metrics(trace, config, audit), audit=audit)
