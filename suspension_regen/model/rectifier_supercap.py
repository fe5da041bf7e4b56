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

import numpy as np

from suspension_regen.model.arrays import FloatArray, Slot
from suspension_regen.model.compiled import kernel


@dataclass(frozen=True)
class RectifierSupercapParameters:
    """Supercapacitor and load; ``capacitance_f = 0`` means no storage, the load alone."""

    capacitance_f: float
    esr_ohm: float
    leakage_resistance_ohm: float
    rated_voltage_v: float
    initial_voltage_v: float
    load_resistance_ohm: float


class RectifierSupercapStep(NamedTuple):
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


(
    B_VOLTAGE,
    B_LOAD_J,
    B_ESR_J,
    B_LEAKAGE_J,
    B_SHUNT_J,
    B_STORED_CHANGE_J,
) = range(6)
"""Slots of the bus's state array: the capacitor voltage, then the ledger."""
(
    Q_CAPACITANCE,
    Q_ESR,
    Q_LEAKAGE,
    Q_RATED,
    Q_LOAD,
    Q_PERIOD,
) = range(6)
"""Slots of the bus's parameter array."""


class RectifierSupercapLedger:
    """Energy totals of the bus since the start of the run, read from the bus's state array."""

    __slots__ = ("state",)

    load_j = Slot(B_LOAD_J)
    esr_j = Slot(B_ESR_J)
    leakage_j = Slot(B_LEAKAGE_J)
    shunt_j = Slot(B_SHUNT_J)
    stored_change_j = Slot(B_STORED_CHANGE_J)

    def __init__(self, state: FloatArray | None = None) -> None:
        self.state = np.zeros(6) if state is None else state


class RectifierSupercap:
    """The DC bus stepped once per exchange period: the compiled :func:`rectifier_supercap_step`
    on its arrays."""

    def __init__(self, params: RectifierSupercapParameters, period_s: float) -> None:
        if params.capacitance_f > 0.0 and params.initial_voltage_v > params.rated_voltage_v:
            raise ValueError(
                f"initial voltage {params.initial_voltage_v} V is above the rated voltage"
                f" {params.rated_voltage_v} V"
            )
        self.params = params
        self.period_s = period_s
        self.kernel_params = np.array(
            [
                params.capacitance_f,
                params.esr_ohm,
                params.leakage_resistance_ohm,
                params.rated_voltage_v,
                params.load_resistance_ohm,
                period_s,
            ]
        )
        self.state = np.zeros(6)
        self.state[B_VOLTAGE] = params.initial_voltage_v if params.capacitance_f > 0.0 else 0.0
        self.ledger = RectifierSupercapLedger(self.state)
        self._out = np.zeros(len(RectifierSupercapStep._fields))

    @property
    def capacitor_voltage_v(self) -> float:
        """Capacitor voltage now."""
        return float(self.state[B_VOLTAGE])

    @property
    def stored_energy_j(self) -> float:
        """``C U_c^2 / 2``."""
        return 0.5 * self.params.capacitance_f * self.capacitor_voltage_v**2

    def thevenin(self) -> tuple[float, float]:
        """``(U_s, R_s)``: the bus as the bridge sees it now."""
        source_v, source_ohm = thevenin(self.state, self.kernel_params)
        return float(source_v), float(source_ohm)

    def step(self, charge_c: float, square_a2s: float) -> RectifierSupercapStep:
        """Take the bridge's charge and ``int I^2 dt`` of one period; return the bus energies of the
        step (and book them).
        """
        rectifier_supercap_step(self.state, self.kernel_params, charge_c, square_a2s, self._out)
        return RectifierSupercapStep(*self._out.tolist())


@kernel
def thevenin(s: FloatArray, q: FloatArray) -> tuple[float, float]:
    """``(U_s, R_s)``: the bus as the bridge sees it now (compiled)."""
    if q[Q_CAPACITANCE] == 0.0:
        return 0.0, q[Q_LOAD]
    load, esr = q[Q_LOAD], q[Q_ESR]
    total = load + esr
    return s[B_VOLTAGE] * load / total, load * esr / total


@kernel
def rectifier_supercap_step(
    s: FloatArray, q: FloatArray, charge_c: float, square_a2s: float, out: FloatArray
) -> None:
    """One exchange period of the bus (compiled): the state and ledger in ``s`` move on, the
    step's ``RectifierSupercapStep`` fields go to ``out``."""
    dt, capacitance = q[Q_PERIOD], q[Q_CAPACITANCE]
    _source_v, source_ohm = thevenin(s, q)
    if capacitance == 0.0:
        load = source_ohm * square_a2s
        out[:] = 0.0
        out[1], out[2], out[3] = source_ohm * charge_c / dt, charge_c / dt, load
        s[B_LOAD_J] += load
        return
    load_ohm, esr_ohm, leakage_ohm = q[Q_LOAD], q[Q_ESR], q[Q_LEAKAGE]
    total = load_ohm + esr_ohm
    share = load_ohm / total
    rate = 1.0 / (capacitance * total) + 1.0 / (capacitance * leakage_ohm)
    decay = math.exp(-rate * dt)
    mean_current = charge_c / dt
    start = s[B_VOLTAGE]
    end = start * decay + share * mean_current / (capacitance * rate) * (1.0 - decay)
    mean_cap = 0.5 * (start + end)
    # Bus voltage U(t) = U_c (R_L/(R_L+ESR)) + R_s I(t), with U_c at its mean over the step.
    base = mean_cap * share
    load = (
        base * base * dt + 2.0 * base * source_ohm * charge_c + source_ohm**2 * square_a2s
    ) / load_ohm
    offset = base - mean_cap
    esr = (
        offset * offset * dt + 2.0 * offset * source_ohm * charge_c + source_ohm**2 * square_a2s
    ) / esr_ohm
    leakage = mean_cap * mean_cap * dt / leakage_ohm
    shunt = 0.0
    rated = q[Q_RATED]
    if end > rated:
        shunt = 0.5 * capacitance * (end * end - rated**2)
        end = rated
    stored_change = 0.5 * capacitance * (end * end - start * start)
    s[B_VOLTAGE] = end
    s[B_LOAD_J] += load
    s[B_ESR_J] += esr
    s[B_LEAKAGE_J] += leakage
    s[B_SHUNT_J] += shunt
    s[B_STORED_CHANGE_J] += stored_change
    out[0], out[1], out[2], out[3] = end, base + source_ohm * mean_current, mean_current, load
    out[4], out[5], out[6], out[7] = esr, leakage, shunt, stored_change
