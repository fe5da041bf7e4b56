"""DC bus: supercapacitor (capacitance, ESR, leakage, rated voltage) with a load resistor across it.

    bus terminal U, bridge current I in;  load current U / R_L;
    capacitor branch (U - U_c) / ESR;    C dU_c/dt = (U - U_c) / ESR - U_c / R_leak.

Seen from the bridge the bus is a Thevenin source, ``U = U_s + R_s I`` with
``U_s = U_c R_L / (R_L + ESR)`` and ``R_s = R_L ESR / (R_L + ESR)``; without a capacitor
(``C = 0``, the bench) it is the load resistor alone. The capacitor never exceeds its
rated voltage: charge beyond it is shunted and its energy counted (``shunt``).

The bridge hands over, per exchange step, the charge ``Q = int I dt`` and ``S = int I^2 dt``;
with ``U`` linear in ``I`` these fix every energy of the step exactly. The capacitor
voltage is stepped exactly (exponential) with the step's mean current, and the
step's energies use its mean voltage over the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple


@dataclass(frozen=True)
class StorageParameters:
    """Supercapacitor and load; ``capacitance_f = 0`` means no storage, the load alone."""

    capacitance_f: float
    esr_ohm: float
    leakage_resistance_ohm: float
    rated_voltage_v: float
    initial_voltage_v: float
    load_resistance_ohm: float


class StorageStep(NamedTuple):
    """Bus state after one exchange step and the energies of the step."""

    capacitor_voltage_v: float
    terminal_voltage_v: float
    """Mean bus voltage over the step."""
    terminal_current_a: float
    """Mean current into the bus from the bridge over the step."""
    load_j: float
    esr_j: float
    leakage_j: float
    shunt_j: float
    stored_change_j: float


class StorageLedger:
    """Energy totals of the bus since the start of the run."""

    __slots__ = ("esr_j", "leakage_j", "load_j", "shunt_j", "stored_change_j")

    def __init__(self) -> None:
        self.load_j = 0.0
        self.esr_j = 0.0
        self.leakage_j = 0.0
        self.shunt_j = 0.0
        self.stored_change_j = 0.0

    def add(self, step: StorageStep) -> None:
        """Book one step's energies."""
        self.load_j += step.load_j
        self.esr_j += step.esr_j
        self.leakage_j += step.leakage_j
        self.shunt_j += step.shunt_j
        self.stored_change_j += step.stored_change_j


class Storage:
    """The DC bus stepped once per exchange period."""

    def __init__(self, params: StorageParameters, period_s: float) -> None:
        if params.capacitance_f > 0.0 and params.initial_voltage_v > params.rated_voltage_v:
            raise ValueError(
                f"initial voltage {params.initial_voltage_v} V is above the rated voltage"
                f" {params.rated_voltage_v} V"
            )
        self.params = params
        self.period_s = period_s
        self.ledger = StorageLedger()
        self._voltage_v = params.initial_voltage_v if params.capacitance_f > 0.0 else 0.0

    @property
    def capacitor_voltage_v(self) -> float:
        """Capacitor voltage now."""
        return self._voltage_v

    @property
    def stored_energy_j(self) -> float:
        """``C U_c^2 / 2``."""
        return 0.5 * self.params.capacitance_f * self._voltage_v**2

    def thevenin(self) -> tuple[float, float]:
        """``(U_s, R_s)``: the bus as the bridge sees it now."""
        p = self.params
        if p.capacitance_f == 0.0:
            return 0.0, p.load_resistance_ohm
        total = p.load_resistance_ohm + p.esr_ohm
        return (
            self._voltage_v * p.load_resistance_ohm / total,
            p.load_resistance_ohm * p.esr_ohm / total,
        )

    def step(self, charge_c: float, square_a2s: float) -> StorageStep:
        """Take the bridge's charge and ``int I^2 dt`` of one period; return the bus energies of the
        step.
        """
        step = self._step(charge_c, square_a2s)
        self.ledger.add(step)
        return step

    def _step(self, charge_c: float, square_a2s: float) -> StorageStep:
        p, dt = self.params, self.period_s
        _source_v, source_ohm = self.thevenin()
        if p.capacitance_f == 0.0:
            load = source_ohm * square_a2s
            return StorageStep(
                0.0, source_ohm * charge_c / dt, charge_c / dt, load, 0.0, 0.0, 0.0, 0.0
            )
        total = p.load_resistance_ohm + p.esr_ohm
        share = p.load_resistance_ohm / total
        rate = 1.0 / (p.capacitance_f * total) + 1.0 / (p.capacitance_f * p.leakage_resistance_ohm)
        decay = math.exp(-rate * dt)
        mean_current = charge_c / dt
        start = self._voltage_v
        end = start * decay + share * mean_current / (p.capacitance_f * rate) * (1.0 - decay)
        mean_cap = 0.5 * (start + end)
        # Bus voltage U(t) = U_c (R_L/(R_L+ESR)) + R_s I(t), with U_c at its mean over the step.
        base = mean_cap * share
        load = (
            base * base * dt + 2.0 * base * source_ohm * charge_c + source_ohm**2 * square_a2s
        ) / p.load_resistance_ohm
        offset = base - mean_cap
        esr = (
            offset * offset * dt + 2.0 * offset * source_ohm * charge_c + source_ohm**2 * square_a2s
        ) / p.esr_ohm
        leakage = mean_cap * mean_cap * dt / p.leakage_resistance_ohm
        shunt = 0.0
        if end > p.rated_voltage_v:
            shunt = 0.5 * p.capacitance_f * (end * end - p.rated_voltage_v**2)
            end = p.rated_voltage_v
        stored_change = 0.5 * p.capacitance_f * (end * end - start * start)
        self._voltage_v = end
        return StorageStep(
            end,
            base + source_ohm * mean_current,
            mean_current,
            load,
            esr,
            leakage,
            shunt,
            stored_change,
        )
