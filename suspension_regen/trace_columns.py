"""The signals of a run's trace, one column each: the road's, the plant's and the actuator's
(``PLANT_COLUMNS``), and the energy chain's (``ENERGY_COLUMNS``); the offline runners and the run
monitor both name their columns from here."""

from __future__ import annotations

from typing import NamedTuple

from suspension_regen.config import Config
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.model.road import RoadSample


class Actuation(NamedTuple):
    """The actuator's part of a step: the force held over it and the work it did on the plant."""

    actuator_force_n: float
    actuator_work_j: float


class EnergyRow(NamedTuple):
    """The energy chain's signals in one step of a run's trace."""

    commanded_force_n: float
    drive_mode: float
    """The drive's code (``model.linkage_generator.Drive.code``)."""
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


def trace_columns(config: Config) -> tuple[str, ...]:
    """Signals a run of this config records: the plant's, and the energy chain's unless passive."""
    return PLANT_COLUMNS if not config.has_energy_chain else PLANT_COLUMNS + ENERGY_COLUMNS
