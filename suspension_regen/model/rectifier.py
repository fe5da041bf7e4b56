"""Three-phase bridge rectifier: six diodes, each dropping V_F when it conducts (paper Fig. 14).

The DC side is a Thevenin source ``U = U_s + R_s I`` (the storage and load as the
bridge sees them). Each phase k is an EMF ``E_k`` behind a resistance ``R`` to its
terminal; the star point floats. A phase conducts to the positive rail (terminal at
``U + V_F``), to the negative rail (terminal at ``-V_F``) or not at all; nothing flows
until the largest line-to-line EMF exceeds ``U_s + 2 V_F``.

:func:`solve_bridge` solves this piecewise-linear network exactly. The phase-resolved
generator calls it with effective EMFs and resistances that fold the winding
inductance in (implicit midpoint rule); both solvers are compiled (numba) because
they run in every electrical sub-step. :func:`mean_value_dc_current_a` is the
averaged alternative: the classical mean output of a thyristor (or, at zero firing
angle, diode) bridge with commutation overlap.
"""

from __future__ import annotations

import math

from suspension_regen.model.compiled import kernel

# : Mean DC voltage of a six-pulse bridge per phase peak EMF (sinusoidal): 3 sqrt(3) / pi = 2.34 /
# sqrt(2).
SIX_PULSE_MEAN_PER_PHASE_PEAK = 3.0 * math.sqrt(3.0) / math.pi


def solve_pattern(
    e0: float,
    e1: float,
    e2: float,
    resistance_ohm: float,
    forward_drop_v: float,
    source_v: float,
    source_ohm: float,
    positive_mask: int,
    negative_mask: int,
) -> tuple[float, float, float, float, float, float]:
    """Solve the bridge with the phases whose bits are set in the masks conducting to each rail.

    Returns:
        Phase currents (into the bridge), DC current, DC voltage and the star-point
        potential (negative rail at zero).
    """
    emf = (e0, e1, e2)
    n_pos = n_neg = 0
    sum_pos = sum_neg = 0.0
    for k in range(3):
        if positive_mask >> k & 1:
            n_pos += 1
            sum_pos += emf[k]
        elif negative_mask >> k & 1:
            n_neg += 1
            sum_neg += emf[k]
    n = n_pos + n_neg
    weight = n_pos * n_neg / n
    drive = (n_neg * sum_pos - n_pos * sum_neg) / n
    dc_current = (drive - weight * (source_v + 2.0 * forward_drop_v)) / (
        resistance_ohm + weight * source_ohm
    )
    dc_voltage = source_v + source_ohm * dc_current
    star = (n_pos * (dc_voltage + forward_drop_v) - n_neg * forward_drop_v - sum_pos - sum_neg) / n
    high_rail = star - dc_voltage - forward_drop_v
    low_rail = star + forward_drop_v
    currents = [0.0, 0.0, 0.0]
    for k in range(3):
        if positive_mask >> k & 1:
            currents[k] = (emf[k] + high_rail) / resistance_ohm
        elif negative_mask >> k & 1:
            currents[k] = (emf[k] + low_rail) / resistance_ohm
    return currents[0], currents[1], currents[2], dc_current, dc_voltage, star


def solve_bridge(
    e0: float,
    e1: float,
    e2: float,
    resistance_ohm: float,
    forward_drop_v: float,
    source_v: float,
    source_ohm: float,
) -> tuple[float, float, float, float, float, int, int]:
    """Currents of the diode bridge fed by three EMFs behind equal resistances.

    The conducting set is the phase of highest EMF to the positive rail and the one
    of lowest to the negative rail, joined by the middle phase when its terminal would
    otherwise pass a rail (commutation overlap).

    Returns:
        Phase currents (into the bridge), DC current, DC voltage, and the bit masks of
        the phases conducting to the positive and to the negative rail.
    """
    if e0 <= e1:
        if e1 <= e2:
            low, mid, high = 0, 1, 2
        elif e0 <= e2:
            low, mid, high = 0, 2, 1
        else:
            low, mid, high = 2, 0, 1
    elif e0 <= e2:
        low, mid, high = 1, 0, 2
    elif e1 <= e2:
        low, mid, high = 1, 2, 0
    else:
        low, mid, high = 2, 1, 0
    emf = (e0, e1, e2)
    dc_current = (0.5 * (emf[high] - emf[low]) - 0.5 * (source_v + 2.0 * forward_drop_v)) / (
        resistance_ohm + 0.5 * source_ohm
    )
    if dc_current <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, source_v, 0, 0
    dc_voltage = source_v + source_ohm * dc_current
    star = 0.5 * (dc_voltage - emf[high] - emf[low])
    terminal_mid = emf[mid] + star
    positive, negative = 1 << high, 1 << low
    if terminal_mid > dc_voltage + forward_drop_v:
        positive |= 1 << mid
    elif terminal_mid < -forward_drop_v:
        negative |= 1 << mid
    else:
        currents = [0.0, 0.0, 0.0]
        currents[high] = dc_current
        currents[low] = -dc_current
        return currents[0], currents[1], currents[2], dc_current, dc_voltage, positive, negative
    i0, i1, i2, dc_current, dc_voltage, _ = solve_pattern(
        e0, e1, e2, resistance_ohm, forward_drop_v, source_v, source_ohm, positive, negative
    )
    return i0, i1, i2, dc_current, dc_voltage, positive, negative


solve_pattern = kernel(solve_pattern)
solve_bridge = kernel(solve_bridge)


def firing_factor(firing_angle_rad: float) -> float:
    """Mean-output factor of a thyristor bridge: ``cos(a)`` up to 60 deg, ``1 + cos(pi/3 + a)``
    above (paper Sec. 4.1).
    """
    if firing_angle_rad <= math.pi / 3.0:
        return math.cos(firing_angle_rad)
    return max(0.0, 1.0 + math.cos(math.pi / 3.0 + firing_angle_rad))


@kernel
def mean_value_dc_current_a(
    open_circuit_dc_v: float,
    phase_resistance_ohm: float,
    commutation_ohm: float,
    forward_drop_v: float,
    source_v: float,
    source_ohm: float,
) -> float:
    """Mean DC current of a six-pulse bridge, ``(U_d0 - 2 V_F - U_s) / (2 R + R_c + R_s)``, or zero.

    ``U_d0`` is the bridge's mean no-load output (``2.34 U_2`` times the firing factor)
    and ``R_c = 3 omega_e L / pi`` the commutation overlap's equivalent resistance (a
    voltage drop that dissipates nothing).
    """
    current = (open_circuit_dc_v - 2.0 * forward_drop_v - source_v) / (
        2.0 * phase_resistance_ohm + commutation_ohm + source_ohm
    )
    return max(0.0, current)
