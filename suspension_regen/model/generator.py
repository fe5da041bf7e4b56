"""Three-phase star-connected permanent-magnet generator feeding the diode bridge (paper section
4.2).

    u_k = R i_k + (L - M) di_k/dt + e_k,   i_a + i_b + i_c = 0,
    e_k = K_e omega shape(p theta - 2 pi k / 3),   P_e = sum e_k i_k,   T_e = P_e / omega.

``K_e`` is the phase peak EMF per rotor rad/s, ``L`` the effective phase inductance
``L - M``. Two electrical models share one interface (:meth:`Generator.substep`):

``phase_resolved``
    Phase currents integrated by the implicit midpoint rule with the bridge's diode
    conduction solved exactly in each sub-step. The midpoint rule keeps the discrete
    energy balance exact (EMF work = copper + magnetic + diode + DC), so no energy is
    made or lost by the integration; where a phase current passes zero inside a
    sub-step the sub-step is split there, and the small magnetic energy left when the
    diode is forced off is booked as ``commutation``. Where the circuit's time
    constant is shorter than a sub-step the midpoint rule would ring, and backward
    Euler takes over; its own small dissipation is booked as ``commutation`` too.
``mean_value``
    Quasi-static six-pulse bridge mean output with commutation overlap (lossless
    drop ``3 omega_e L / pi``) and an optional thyristor firing angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from suspension_regen.model.arrays import FloatArray, Slot
from suspension_regen.model.compiled import kernel
from suspension_regen.model.kinds import ElectricalModel, EmfShape
from suspension_regen.model.rectifier import (
    SIX_PULSE_MEAN_PER_PHASE_PEAK,
    firing_factor,
    mean_value_dc_current_a,
    solve_bridge,
    solve_pattern,
)

TWO_THIRDS_PI = 2.0 * math.pi / 3.0


@kernel
def trapezoid(angle_rad: float) -> float:
    """Unit trapezoidal EMF in phase with ``sin``: flat +-1 over 120 electrical degrees, linear
    between.
    """
    x = angle_rad % (2.0 * math.pi)
    sixth = math.pi / 6.0
    if x < sixth:
        return x / sixth
    if x < 5.0 * sixth:
        return 1.0
    if x < 7.0 * sixth:
        return 1.0 - (x - 5.0 * sixth) / sixth
    if x < 11.0 * sixth:
        return -1.0
    return -1.0 + (x - 11.0 * sixth) / sixth


@dataclass(frozen=True)
class GeneratorParameters:
    """PM machine, bridge diodes and the electrical model."""

    emf_constant_v_s_per_rad: float
    pole_pairs: int
    phase_resistance_ohm: float
    phase_inductance_h: float
    diode_forward_drop_v: float
    emf_shape: str = EmfShape.SINUSOIDAL
    electrical_model: str = ElectricalModel.PHASE_RESOLVED
    firing_angle_rad: float = 0.0
    substeps_per_electrical_period: int = 24


_TALLY_FIELDS = (
    "emf_j",
    "copper_j",
    "magnetic_j",
    "diode_j",
    "commutation_j",
    "dc_charge_c",
    "dc_square_a2s",
    "dc_energy_j",
    "dc_peak_a",
    "switch_j",
    "dc_drawn_j",
)
(
    EMF,
    COPPER,
    MAGNETIC,
    DIODE,
    COMMUTATION,
    DC_CHARGE,
    DC_SQUARE,
    DC_ENERGY,
    DC_PEAK,
    SWITCH,
    DC_DRAWN,
) = range(len(_TALLY_FIELDS))


class ElectricalTally:
    """Energy and charge of the electrical side, accumulated over sub-steps (held in one array the
    compiled kernel updates).
    """

    __slots__ = ("values",)

    emf_j = Slot(EMF, "values")
    copper_j = Slot(COPPER, "values")
    magnetic_j = Slot(MAGNETIC, "values")
    diode_j = Slot(DIODE, "values")
    commutation_j = Slot(COMMUTATION, "values")
    dc_charge_c = Slot(DC_CHARGE, "values")
    dc_square_a2s = Slot(DC_SQUARE, "values")
    dc_energy_j = Slot(DC_ENERGY, "values")
    dc_peak_a = Slot(DC_PEAK, "values")
    switch_j = Slot(SWITCH, "values")
    dc_drawn_j = Slot(DC_DRAWN, "values")
    """What the inverter drew from the bus, each period of its current loop counted on its own
    (``dc_energy_j`` is the net): the drive's own clock, not the exchange's, decides how power
    that changes sign inside a step is split into harvest and actuation."""

    def __init__(self) -> None:
        self.values: FloatArray = np.zeros(len(_TALLY_FIELDS))


class Generator:
    """The machine's electrical state (phase currents) and its sub-step integration."""

    def __init__(self, params: GeneratorParameters) -> None:
        if params.emf_shape not in tuple(EmfShape):
            raise ValueError(
                f"unknown EMF shape {params.emf_shape!r}; allowed: {', '.join(EmfShape)}"
            )
        if params.electrical_model not in tuple(ElectricalModel):
            raise ValueError(
                f"unknown electrical model {params.electrical_model!r}; allowed:"
                f" {', '.join(ElectricalModel)}"
            )
        self.params = params
        self._current_state = np.zeros(3)
        self.kernel_params = np.array(
            [
                params.emf_constant_v_s_per_rad,
                params.phase_resistance_ohm,
                params.phase_inductance_h,
                params.diode_forward_drop_v,
                0.0 if params.emf_shape == EmfShape.SINUSOIDAL else 1.0,
                0.0 if params.electrical_model == ElectricalModel.PHASE_RESOLVED else 1.0,
                float(params.pole_pairs),
                firing_factor(params.firing_angle_rad),
                float(params.substeps_per_electrical_period),
            ]
        )

    @property
    def currents_a(self) -> tuple[float, float, float]:
        """Phase currents now (positive into the bridge)."""
        a, b, c = self._current_state
        return float(a), float(b), float(c)

    @property
    def current_state(self) -> np.ndarray:
        """The phase currents as the array the compiled kernels update in place."""
        return self._current_state

    def substep(
        self,
        electrical_angle_rad: float,
        rotor_speed_rad_s: float,
        duration_s: float,
        source_v: float,
        source_ohm: float,
        tally: ElectricalTally,
    ) -> None:
        """One electrical sub-step at a constant rotor speed (phase-resolved or mean-value, as
        configured).
        """
        electrical_substep(
            self._current_state,
            tally.values,
            self.kernel_params,
            electrical_angle_rad,
            rotor_speed_rad_s,
            duration_s,
            source_v,
            source_ohm,
        )

    def is_idle(self, rotor_speed_rad_s: float, source_v: float) -> bool:
        """Whether no current flows and none can at this speed: the peak line-to-line EMF stays
        below the bus plus two diode drops.
        """
        return bool(is_idle(self._current_state, self.kernel_params, rotor_speed_rad_s, source_v))

    def substeps_for(self, rotor_speed_rad_s: float, duration_s: float) -> int:
        """Sub-steps needed to resolve the electrical waveform over ``duration_s``."""
        return int(substeps_for(self.kernel_params, rotor_speed_rad_s, duration_s))

    def spin(
        self,
        rotor_angle_rad: float,
        rotor_speed_rad_s: float,
        duration_s: float,
        source_v: float,
        source_ohm: float,
        tally: ElectricalTally,
    ) -> float:
        """Run the machine at a constant rotor speed for ``duration_s`` in as many sub-steps as it
        needs; returns the rotor angle after.
        """
        count = self.substeps_for(rotor_speed_rad_s, duration_s)
        return spin_at_speed(
            self._current_state,
            tally.values,
            self.kernel_params,
            rotor_angle_rad,
            rotor_speed_rad_s,
            duration_s / count,
            count,
            source_v,
            source_ohm,
        )


@kernel
def is_idle(currents: FloatArray, params: FloatArray, speed_rad_s: float, source_v: float) -> bool:
    """Whether no current flows and none can at this speed (compiled; see
    :meth:`Generator.is_idle`)."""
    if currents[0] != 0.0 or currents[1] != 0.0 or currents[2] != 0.0:
        return False
    sinusoidal = params[4] == 0.0
    if params[5] != 0.0:
        line_peak = (
            (SIX_PULSE_MEAN_PER_PHASE_PEAK if sinusoidal else 2.0)
            * params[0]
            * abs(speed_rad_s)
            * params[7]
        )
    else:
        line_peak = (math.sqrt(3.0) if sinusoidal else 2.0) * params[0] * abs(speed_rad_s)
    return bool(line_peak <= source_v + 2.0 * params[3])


@kernel
def substeps_for(params: FloatArray, speed_rad_s: float, duration_s: float) -> int:
    """Sub-steps that resolve the electrical waveform over ``duration_s`` (compiled; one for the
    mean-value model)."""
    if params[5] != 0.0:
        return 1
    electrical_turns = abs(speed_rad_s) * params[6] * duration_s / (2.0 * math.pi)
    return int(max(1, math.ceil(electrical_turns * params[8])))


@kernel
def _emf_shape(angle: float, trapezoidal: bool) -> float:
    return trapezoid(angle) if trapezoidal else math.sin(angle)


@kernel
def _book(
    tally: FloatArray,
    e0: float,
    e1: float,
    e2: float,
    c0: float,
    c1: float,
    c2: float,
    m0: float,
    m1: float,
    m2: float,
    n0: float,
    n1: float,
    n2: float,
    weight: float,
    h: float,
    dc_current: float,
    dc_voltage: float,
    resistance: float,
    inductance: float,
    drop: float,
) -> None:
    """Book one (sub-)step. With ``i_w`` the weighted current the discrete balance is exact:
    ``e i_w h = R i_w^2 h + L (i1^2 - i0^2) / 2 + L (w - 1/2) (i1 - i0)^2 + diodes + DC``;
    the third term (zero for the midpoint rule) is the integrator's own dissipation."""
    tally[EMF] += (e0 * m0 + e1 * m1 + e2 * m2) * h
    tally[COPPER] += resistance * (m0 * m0 + m1 * m1 + m2 * m2) * h
    tally[MAGNETIC] += (
        0.5 * inductance * (n0 * n0 + n1 * n1 + n2 * n2 - c0 * c0 - c1 * c1 - c2 * c2)
    )
    if weight != 0.5:
        d0, d1, d2 = n0 - c0, n1 - c1, n2 - c2
        tally[COMMUTATION] += inductance * (weight - 0.5) * (d0 * d0 + d1 * d1 + d2 * d2)
    tally[DIODE] += drop * (abs(m0) + abs(m1) + abs(m2)) * h
    if dc_current > 0.0:
        tally[DC_CHARGE] += dc_current * h
        tally[DC_SQUARE] += dc_current * dc_current * h
        tally[DC_ENERGY] += dc_voltage * dc_current * h
        if dc_current > tally[DC_PEAK]:
            tally[DC_PEAK] = dc_current


@kernel
def _extinguish(
    tally: FloatArray,
    c0: float,
    c1: float,
    c2: float,
    n0: float,
    n1: float,
    n2: float,
    inductance: float,
) -> tuple[float, float, float]:
    """Force to zero the phase currents that reached (or passed) zero; book the magnetic energy
    left.
    """
    start = (c0, c1, c2)
    end = (n0, n1, n2)
    scale = max(abs(c0), abs(c1), abs(c2))
    if scale == 0.0:
        scale = 1.0
    kept = [0.0, 0.0, 0.0]
    live = 0
    for k in range(3):
        if not ((start[k] != 0.0 and end[k] * start[k] <= 0.0) or abs(end[k]) < 1e-9 * scale):
            kept[k] = end[k]
            live += 1
    if live < 2:
        kept[0] = kept[1] = kept[2] = 0.0
    elif live == 2:
        imbalance = 0.5 * (kept[0] + kept[1] + kept[2])
        for k in range(3):
            if kept[k] != 0.0:
                kept[k] -= imbalance
    lost = (
        0.5
        * inductance
        * (n0 * n0 + n1 * n1 + n2 * n2 - kept[0] * kept[0] - kept[1] * kept[1] - kept[2] * kept[2])
    )
    tally[MAGNETIC] -= lost
    tally[COMMUTATION] += lost
    return kept[0], kept[1], kept[2]


@kernel
def phase_resolved_substep(
    currents: FloatArray,
    tally: FloatArray,
    params: FloatArray,
    electrical_angle: float,
    speed: float,
    h: float,
    source_v: float,
    source_ohm: float,
) -> None:
    """One electrical sub-step of the phase-resolved machine on the diode bridge (compiled).

    The implicit midpoint rule (backward Euler where the circuit's time constant is
    shorter than the sub-step, where the midpoint rule would ring); the bridge is
    solved exactly; where a phase current passes zero the sub-step is split there and
    the diode forced off. ``currents`` (3) and ``tally`` are updated in place.
    """
    emf_constant, resistance, inductance, drop, trapezoidal = (
        params[0],
        params[1],
        params[2],
        params[3],
        params[4] != 0.0,
    )
    scale = emf_constant * speed
    e0 = scale * _emf_shape(electrical_angle, trapezoidal)
    e1 = scale * _emf_shape(electrical_angle - TWO_THIRDS_PI, trapezoidal)
    e2 = scale * _emf_shape(electrical_angle + TWO_THIRDS_PI, trapezoidal)
    c0, c1, c2 = currents[0], currents[1], currents[2]
    if (
        c0 == 0.0
        and c1 == 0.0
        and c2 == 0.0
        and max(e0, e1, e2) - min(e0, e1, e2) <= source_v + 2.0 * drop
    ):
        return
    remaining = h
    for _ in range(6):
        weight = 0.5 if inductance >= remaining * (resistance + 0.5 * source_ohm) else 1.0
        gain = inductance / (weight * remaining)
        m0, m1, m2, dc_current, dc_voltage, _, _ = solve_bridge(
            e0 + gain * c0,
            e1 + gain * c1,
            e2 + gain * c2,
            resistance + gain,
            drop,
            source_v,
            source_ohm,
        )
        n0, n1, n2 = c0 + (m0 - c0) / weight, c1 + (m1 - c1) / weight, c2 + (m2 - c2) / weight
        if not (
            (c0 != 0.0 and n0 * c0 < 0.0)
            or (c1 != 0.0 and n1 * c1 < 0.0)
            or (c2 != 0.0 and n2 * c2 < 0.0)
        ):
            _book(
                tally,
                e0,
                e1,
                e2,
                c0,
                c1,
                c2,
                m0,
                m1,
                m2,
                n0,
                n1,
                n2,
                weight,
                remaining,
                dc_current,
                dc_voltage,
                resistance,
                inductance,
                drop,
            )
            currents[0], currents[1], currents[2] = n0, n1, n2
            return
        positive = (1 if c0 > 0.0 else 0) | (2 if c1 > 0.0 else 0) | (4 if c2 > 0.0 else 0)
        negative = (1 if c0 < 0.0 else 0) | (2 if c1 < 0.0 else 0) | (4 if c2 < 0.0 else 0)
        q0, q1, q2, _, _, _ = solve_pattern(
            e0 + gain * c0,
            e1 + gain * c1,
            e2 + gain * c2,
            resistance + gain,
            drop,
            source_v,
            source_ohm,
            positive,
            negative,
        )
        fraction = 2.0
        for c, q in ((c0, q0), (c1, q1), (c2, q2)):
            held = c + (q - c) / weight
            if c != 0.0 and held * c <= 0.0:
                fraction = min(fraction, c / (c - held))
        piece = remaining * min(1.0, max(1e-6, fraction)) if fraction <= 1.0 else remaining
        weight = 0.5 if inductance >= piece * (resistance + 0.5 * source_ohm) else 1.0
        gain = inductance / (weight * piece)
        q0, q1, q2, dc_current, dc_voltage, _ = solve_pattern(
            e0 + gain * c0,
            e1 + gain * c1,
            e2 + gain * c2,
            resistance + gain,
            drop,
            source_v,
            source_ohm,
            positive,
            negative,
        )
        n0, n1, n2 = c0 + (q0 - c0) / weight, c1 + (q1 - c1) / weight, c2 + (q2 - c2) / weight
        _book(
            tally,
            e0,
            e1,
            e2,
            c0,
            c1,
            c2,
            q0,
            q1,
            q2,
            n0,
            n1,
            n2,
            weight,
            piece,
            dc_current,
            dc_voltage,
            resistance,
            inductance,
            drop,
        )
        c0, c1, c2 = _extinguish(tally, c0, c1, c2, n0, n1, n2, inductance)
        remaining -= piece
        if remaining <= 1e-9 * h:
            break
    currents[0], currents[1], currents[2] = c0, c1, c2


@kernel
def mean_value_substep(
    tally: FloatArray,
    params: FloatArray,
    speed: float,
    h: float,
    source_v: float,
    source_ohm: float,
) -> None:
    """The averaged six-pulse bridge over ``h`` at a constant rotor speed (compiled)."""
    emf_constant, resistance, inductance, drop, trapezoidal = (
        params[0],
        params[1],
        params[2],
        params[3],
        params[4] != 0.0,
    )
    pole_pairs, firing = params[6], params[7]
    speed = abs(speed)
    per_peak = 2.0 if trapezoidal else SIX_PULSE_MEAN_PER_PHASE_PEAK
    open_circuit = per_peak * emf_constant * speed * firing
    commutation_ohm = 3.0 * pole_pairs * speed * inductance / math.pi
    current = mean_value_dc_current_a(
        open_circuit, resistance, commutation_ohm, drop, source_v, source_ohm
    )
    if current == 0.0:
        return
    tally[EMF] += (open_circuit - commutation_ohm * current) * current * h
    tally[COPPER] += 2.0 * resistance * current * current * h
    tally[DIODE] += 2.0 * drop * current * h
    tally[DC_CHARGE] += current * h
    tally[DC_SQUARE] += current * current * h
    tally[DC_ENERGY] += (source_v + source_ohm * current) * current * h
    tally[DC_PEAK] = max(tally[DC_PEAK], current)


@kernel
def electrical_substep(
    currents: FloatArray,
    tally: FloatArray,
    params: FloatArray,
    electrical_angle: float,
    speed: float,
    h: float,
    source_v: float,
    source_ohm: float,
) -> None:
    """One sub-step of the configured electrical model (``params[5]``: 0 phase-resolved, 1
    mean-value).
    """
    if params[5] == 0.0:
        phase_resolved_substep(
            currents, tally, params, electrical_angle, speed, h, source_v, source_ohm
        )
    else:
        mean_value_substep(tally, params, speed, h, source_v, source_ohm)


@kernel
def spin_at_speed(
    currents: FloatArray,
    tally: FloatArray,
    params: FloatArray,
    rotor_angle: float,
    speed: float,
    h: float,
    count: int,
    source_v: float,
    source_ohm: float,
) -> float:
    """``count`` electrical sub-steps at a constant rotor speed; returns the rotor angle after."""
    pole_pairs = params[6]
    for _ in range(count):
        electrical_substep(
            currents,
            tally,
            params,
            pole_pairs * (rotor_angle + 0.5 * speed * h),
            speed,
            h,
            source_v,
            source_ohm,
        )
        rotor_angle += speed * h
    return rotor_angle
