"""Current-controlled three-phase inverter driving the PM machine as motor or brake.

The diode bridge can only take current out of the machine. An active (four-quadrant)
drive needs switches: a two-level inverter whose antiparallel diodes form the same
six-diode bridge when its gates are off. With the gates on, a digital current
controller sets the phase voltages once per period of its own clock
(``current_loop_rate_hz``), several times per exchange step; its rate, not the
exchange's, decides how the current follows the command.

The machine is written as one complex phasor per quantity in the rotor frame
(generator convention, currents out of the machine, ``i_k = Im(I exp(j phi_k))`` with
``phi_k = p theta - 2 pi k / 3``, the EMF along the real axis):

    L dI/dt = E - V - (R + R_on + j X) I,    E = K_e omega,  X = p omega L.

``Re I`` (the q axis) makes torque, ``T = 1.5 K_e Re I`` against the rotation (a
negative value motors); ``Im I`` (the d axis) only weakens the field, which the
controller uses when the EMF exceeds what the bus can oppose. The inverter's
switches add their on-resistance ``R_on`` in series with every phase. The voltage is
limited to ``|V| <= U_bus / sqrt(3)`` (space-vector modulation, linear range).

Per period the controller chooses the one constant voltage that would bring the
current to its target at the end of the period (dead-beat), clipped to that limit; the
current then follows exactly (a first-order complex exponential), and every energy of
the period is integrated in closed form:

    EMF work = copper + switch conduction + magnetic change + DC energy to the bus.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from typing import NamedTuple

from suspension_regen.model.compiled import kernel

SVPWM_PHASE_PEAK_PER_BUS_VOLT = 1.0 / math.sqrt(3.0)
THREE_PHASE_POWER_FACTOR = 1.5
"""Three-phase power and torque per product of peak phasor amplitudes."""


@dataclass(frozen=True)
class InverterParameters:
    """Switches and limits of the drive."""

    switch_resistance_ohm: float
    """On-resistance of the switch conducting each phase (``R_on``)."""
    current_limit_a: float
    """Peak phase current the machine and switches allow."""
    min_bus_voltage_v: float
    """Below this bus voltage the gate drivers are off and the drive is a diode bridge."""
    inertia_compensation: float = 0.0
    """Share of the rotor's own inertial torque the drive supplies, so the suspension does not feel
    it.
    """
    current_loop_rate_hz: float = 16000.0
    """Rate of the digital current loop: one voltage per period, the inverter's own clock, not the
    exchange's."""

    def loop_periods(self, step_s: float) -> int:
        """Current-loop periods in one exchange step of ``step_s``: the loop's rate rounded to a
        whole number of periods per step, and at least one (an exchange faster than the loop
        updates the voltage every step)."""
        return max(1, round(step_s * self.current_loop_rate_hz))


class InverterStep(NamedTuple):
    """One exchange step of the drive."""

    end_current_a: complex
    """Current phasor at the end of the step."""
    voltage_v: complex
    """Phase voltage phasor the inverter applied over the step."""
    resisting_torque_n_m: float
    """Mean electromagnetic torque against the rotation over the step."""
    emf_j: float
    copper_j: float
    switch_j: float
    magnetic_change_j: float
    dc_energy_j: float
    """Energy delivered to the bus (negative: drawn from it)."""


@kernel
def phasor_from_phases(
    currents_a: tuple[float, float, float], electrical_angle_rad: float
) -> complex:
    """The current phasor of three balanced phase currents at an electrical angle (Park
    transform).
    """
    q = d = 0.0
    for k, current in enumerate(currents_a):
        phase = electrical_angle_rad - 2.0 * math.pi * k / 3.0
        q += current * math.sin(phase)
        d += current * math.cos(phase)
    return complex(2.0 * q / 3.0, 2.0 * d / 3.0)


@kernel
def phases_from_phasor(
    current_a: complex, electrical_angle_rad: float
) -> tuple[float, float, float]:
    """Phase currents ``Im(I exp(j phi_k))`` of a phasor at an electrical angle."""
    rotated = [
        current_a * cmath.exp(1j * (electrical_angle_rad - 2.0 * math.pi * k / 3.0))
        for k in range(3)
    ]
    return rotated[0].imag, rotated[1].imag, rotated[2].imag


@kernel
def current_target(
    resisting_torque_n_m: float,
    emf_constant_v_s_per_rad: float,
    emf_v: float,
    reactance_ohm: float,
    resistance_ohm: float,
    voltage_limit_v: float,
    current_limit_a: float,
) -> complex:
    """Current phasor that makes a torque with the least copper loss the voltage limit allows.

    The q current follows from the torque; the d current stays zero unless the
    steady-state voltage ``|E - Z I|`` would exceed the limit, and then takes the
    smallest value that brings it back (field weakening). The magnitude is held to
    the current limit, the torque giving way to the field-weakening current.
    """
    q = resisting_torque_n_m / (THREE_PHASE_POWER_FACTOR * emf_constant_v_s_per_rad)
    q = max(-current_limit_a, min(current_limit_a, q))
    d = 0.0
    impedance_squared = resistance_ohm**2 + reactance_ohm**2
    for _ in range(2):
        constant = (emf_v - resistance_ohm * q) ** 2 + (reactance_ohm * q) ** 2 - voltage_limit_v**2
        if constant <= 0.0 or impedance_squared == 0.0:
            d = 0.0
        else:
            linear = reactance_ohm * emf_v
            discriminant = linear * linear - impedance_squared * constant
            d = (
                -math.copysign(abs(linear) - math.sqrt(max(discriminant, 0.0)), linear)
                / impedance_squared
            )
        d = max(-current_limit_a, min(current_limit_a, d))
        room = math.sqrt(max(current_limit_a**2 - d * d, 0.0))
        if abs(q) <= room:
            break
        q = math.copysign(room, q)
    return complex(q, d)


@kernel
def drive_step(
    start_current_a: complex,
    target_current_a: complex,
    emf_v: float,
    reactance_ohm: float,
    resistance_ohm: float,
    inductance_h: float,
    switch_resistance_ohm: float,
    emf_constant_v_s_per_rad: float,
    voltage_limit_v: float,
    duration_s: float,
) -> InverterStep:
    """Dead-beat voltage toward ``target_current_a``, clipped, and the step it gives; pure, books
    nothing.
    """
    dt = duration_s
    total_resistance = resistance_ohm + switch_resistance_ohm
    impedance = complex(total_resistance, reactance_ohm)
    if inductance_h == 0.0:
        voltage = emf_v - impedance * target_current_a
        if abs(voltage) > voltage_limit_v:
            voltage *= voltage_limit_v / abs(voltage)
        end = (emf_v - voltage) / impedance
        integral, square = end * dt, abs(end) ** 2 * dt
    else:
        rate = impedance / inductance_h
        decay = cmath.exp(-rate * dt)
        steady = (target_current_a - decay * start_current_a) / (1.0 - decay)
        voltage = emf_v - impedance * steady
        if abs(voltage) > voltage_limit_v:
            voltage *= voltage_limit_v / abs(voltage)
            steady = (emf_v - voltage) / impedance
        transient = start_current_a - steady
        end = steady + transient * decay
        fading = (1.0 - decay) / rate
        integral = steady * dt + transient * fading
        real_rate = 2.0 * total_resistance / inductance_h
        square = (
            abs(steady) ** 2 * dt
            + 2.0 * (steady.conjugate() * transient * fading).real
            + abs(transient) ** 2 * (1.0 - math.exp(-real_rate * dt)) / real_rate
        )
    emf_work = THREE_PHASE_POWER_FACTOR * emf_v * integral.real
    copper = THREE_PHASE_POWER_FACTOR * resistance_ohm * square
    switch = THREE_PHASE_POWER_FACTOR * switch_resistance_ohm * square
    magnetic = 0.75 * inductance_h * (abs(end) ** 2 - abs(start_current_a) ** 2)
    return InverterStep(
        end_current_a=end,
        voltage_v=complex(voltage),
        resisting_torque_n_m=THREE_PHASE_POWER_FACTOR
        * emf_constant_v_s_per_rad
        * integral.real
        / dt,
        emf_j=emf_work,
        copper_j=copper,
        switch_j=switch,
        magnetic_change_j=magnetic,
        dc_energy_j=emf_work - copper - switch - magnetic,
    )


@kernel
def regenerating_step(
    start_current_a: complex,
    target_current_a: complex,
    emf_v: float,
    reactance_ohm: float,
    resistance_ohm: float,
    inductance_h: float,
    switch_resistance_ohm: float,
    emf_constant_v_s_per_rad: float,
    voltage_limit_v: float,
    duration_s: float,
) -> tuple[InverterStep, bool]:
    """The step toward the largest share (0 to 1) of the target current that still delivers
    energy to the bus, for a drive that may only regenerate; ``False`` where not even driving
    the current to zero does. Pure, books nothing.

    Without the voltage limit the current is linear in the share, so the bus energy of the period
    is a quadratic in it: the unlimited steps at no, half and the whole target give that
    quadratic, its largest root in the range is the share, and a step at the share, limited,
    confirms it (halving the share toward zero where the clipped voltage makes it draw). The
    share is continuous in the state, so the drive gives the same torque whatever the exchange's
    step (a choice among a few fixed fractions would flip between them).
    """
    args = (
        emf_v,
        reactance_ohm,
        resistance_ohm,
        inductance_h,
        switch_resistance_ohm,
        emf_constant_v_s_per_rad,
        voltage_limit_v,
        duration_s,
    )
    whole = drive_step(start_current_a, target_current_a, *args)
    if whole.dc_energy_j >= 0.0:
        return whole, True
    none = drive_step(start_current_a, 0j, *args)
    if none.dc_energy_j < 0.0:
        return none, False
    free = (
        emf_v,
        reactance_ohm,
        resistance_ohm,
        inductance_h,
        switch_resistance_ohm,
        emf_constant_v_s_per_rad,
        math.inf,
        duration_s,
    )
    at_none = drive_step(start_current_a, 0j, *free).dc_energy_j
    at_half = drive_step(start_current_a, 0.5 * target_current_a, *free).dc_energy_j
    at_whole = drive_step(start_current_a, target_current_a, *free).dc_energy_j
    quadratic = 2.0 * (at_whole - 2.0 * at_half + at_none)
    linear = at_whole - at_none - quadratic
    share = 0.0
    if quadratic == 0.0:
        share = -at_none / linear if linear != 0.0 else 0.0
    else:
        root = math.sqrt(max(linear * linear - 4.0 * quadratic * at_none, 0.0))
        for sign in (1.0, -1.0):
            candidate = (-linear + sign * root) / (2.0 * quadratic)
            if 0.0 <= candidate <= 1.0:
                share = max(share, candidate)
    share *= 1.0 - 1e-9
    for _ in range(8):
        if share <= 0.0:
            break
        step = drive_step(start_current_a, share * target_current_a, *args)
        if step.dc_energy_j >= 0.0:
            return step, True
        share *= 0.5
    return none, True


@kernel
def voltage_limit_v(bus_voltage_v: float) -> float:
    """Largest phase voltage amplitude the inverter makes from a bus voltage."""
    return max(bus_voltage_v, 0.0) * SVPWM_PHASE_PEAK_PER_BUS_VOLT


@kernel
def bus_current_a(
    dc_energy_j: float, source_v: float, source_ohm: float, duration_s: float
) -> float:
    """Constant bus current that carries ``dc_energy_j`` over the step into a Thevenin source
    ``U = U_s + R_s I``.
    """
    power = dc_energy_j / duration_s
    if source_ohm == 0.0:
        return power / source_v if source_v > 0.0 else 0.0
    discriminant = source_v * source_v + 4.0 * source_ohm * power
    return (-source_v + math.sqrt(max(discriminant, 0.0))) / (2.0 * source_ohm)
