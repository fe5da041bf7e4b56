"""Three-phase star-connected permanent-magnet generator feeding the diode bridge (paper section 4.2).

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

from suspension_regen.model.rectifier import (
    SIX_PULSE_MEAN_PER_PHASE_PEAK,
    firing_factor,
    mean_value_dc_current_a,
    solve_bridge,
    solve_pattern,
)

TWO_THIRDS_PI = 2.0 * math.pi / 3.0
EMF_SHAPES = ("sinusoidal", "trapezoidal")
ELECTRICAL_MODELS = ("phase_resolved", "mean_value")


def trapezoid(angle_rad: float) -> float:
    """Unit trapezoidal EMF in phase with ``sin``: flat +-1 over 120 electrical degrees, linear between."""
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
    emf_shape: str = "sinusoidal"
    electrical_model: str = "phase_resolved"
    firing_angle_rad: float = 0.0
    substeps_per_electrical_period: int = 24


class ElectricalTally:
    """Energy and charge of the electrical side, accumulated over sub-steps."""

    __slots__ = ("emf_j", "copper_j", "magnetic_j", "diode_j", "commutation_j", "dc_charge_c", "dc_square_a2s", "dc_peak_a", "dc_energy_j")

    def __init__(self) -> None:
        self.emf_j = 0.0
        self.copper_j = 0.0
        self.magnetic_j = 0.0
        self.diode_j = 0.0
        self.commutation_j = 0.0
        self.dc_charge_c = 0.0
        self.dc_square_a2s = 0.0
        self.dc_peak_a = 0.0
        self.dc_energy_j = 0.0


class Generator:
    """The machine's electrical state (phase currents) and its sub-step integration."""

    def __init__(self, params: GeneratorParameters) -> None:
        if params.emf_shape not in EMF_SHAPES:
            raise ValueError(f"unknown EMF shape {params.emf_shape!r}; allowed: {', '.join(EMF_SHAPES)}")
        if params.electrical_model not in ELECTRICAL_MODELS:
            raise ValueError(f"unknown electrical model {params.electrical_model!r}; allowed: {', '.join(ELECTRICAL_MODELS)}")
        self.params = params
        self._shape = math.sin if params.emf_shape == "sinusoidal" else trapezoid
        self._currents = (0.0, 0.0, 0.0)
        self.substep = self._phase_resolved if params.electrical_model == "phase_resolved" else self._mean_value

    @property
    def currents_a(self) -> tuple[float, float, float]:
        """Phase currents now (positive into the bridge)."""
        return self._currents

    def is_idle(self, rotor_speed_rad_s: float, source_v: float) -> bool:
        """Whether no current flows and none can at this speed: the peak line-to-line EMF stays below the bus plus two diode drops."""
        if self._currents != (0.0, 0.0, 0.0):
            return False
        p = self.params
        line_peak = (math.sqrt(3.0) if p.emf_shape == "sinusoidal" else 2.0) * p.emf_constant_v_s_per_rad * abs(rotor_speed_rad_s)
        if p.electrical_model == "mean_value":
            line_peak = (SIX_PULSE_MEAN_PER_PHASE_PEAK if p.emf_shape == "sinusoidal" else 2.0) * p.emf_constant_v_s_per_rad * abs(rotor_speed_rad_s) * firing_factor(p.firing_angle_rad)
        return line_peak <= source_v + 2.0 * p.diode_forward_drop_v

    def substeps_for(self, rotor_speed_rad_s: float, duration_s: float) -> int:
        """Sub-steps needed to resolve the electrical waveform over ``duration_s``."""
        if self.params.electrical_model == "mean_value":
            return 1
        electrical_turns = abs(rotor_speed_rad_s) * self.params.pole_pairs * duration_s / (2.0 * math.pi)
        return max(1, math.ceil(electrical_turns * self.params.substeps_per_electrical_period))

    def _emf(self, electrical_angle_rad: float, rotor_speed_rad_s: float) -> tuple[float, float, float]:
        scale = self.params.emf_constant_v_s_per_rad * rotor_speed_rad_s
        shape = self._shape
        return (
            scale * shape(electrical_angle_rad),
            scale * shape(electrical_angle_rad - TWO_THIRDS_PI),
            scale * shape(electrical_angle_rad + TWO_THIRDS_PI),
        )

    def _mean_value(
        self, electrical_angle_rad: float, rotor_speed_rad_s: float, duration_s: float, source_v: float, source_ohm: float, tally: ElectricalTally
    ) -> None:
        p = self.params
        speed = abs(rotor_speed_rad_s)
        peak_emf = p.emf_constant_v_s_per_rad * speed
        per_peak = SIX_PULSE_MEAN_PER_PHASE_PEAK if p.emf_shape == "sinusoidal" else 2.0
        open_circuit = per_peak * peak_emf * firing_factor(p.firing_angle_rad)
        commutation_ohm = 3.0 * p.pole_pairs * speed * p.phase_inductance_h / math.pi
        current = mean_value_dc_current_a(open_circuit, p.phase_resistance_ohm, commutation_ohm, p.diode_forward_drop_v, source_v, source_ohm)
        if current == 0.0:
            return
        h = duration_s
        tally.emf_j += (open_circuit - commutation_ohm * current) * current * h
        tally.copper_j += 2.0 * p.phase_resistance_ohm * current * current * h
        tally.diode_j += 2.0 * p.diode_forward_drop_v * current * h
        self._tally_dc(current, source_v + source_ohm * current, h, tally)

    @staticmethod
    def _tally_dc(current: float, voltage: float, h: float, tally: ElectricalTally) -> None:
        tally.dc_charge_c += current * h
        tally.dc_square_a2s += current * current * h
        tally.dc_energy_j += voltage * current * h
        if current > tally.dc_peak_a:
            tally.dc_peak_a = current

    def _phase_resolved(
        self, electrical_angle_rad: float, rotor_speed_rad_s: float, duration_s: float, source_v: float, source_ohm: float, tally: ElectricalTally
    ) -> None:
        emf = self._emf(electrical_angle_rad, rotor_speed_rad_s)
        currents = self._currents
        drop = self.params.diode_forward_drop_v
        if currents == (0.0, 0.0, 0.0) and max(emf) - min(emf) <= source_v + 2.0 * drop:
            return
        resistance, inductance = self.params.phase_resistance_ohm, self.params.phase_inductance_h
        remaining = duration_s
        for _ in range(6):
            weight = self._weight(remaining, source_ohm)
            gain = inductance / (weight * remaining)
            c0, c1, c2 = currents
            solution = solve_bridge((emf[0] + gain * c0, emf[1] + gain * c1, emf[2] + gain * c2), resistance + gain, drop, source_v, source_ohm)
            m0, m1, m2 = solution.currents_a
            end = (c0 + (m0 - c0) / weight, c1 + (m1 - c1) / weight, c2 + (m2 - c2) / weight)
            if not ((c0 != 0.0 and end[0] * c0 < 0.0) or (c1 != 0.0 and end[1] * c1 < 0.0) or (c2 != 0.0 and end[2] * c2 < 0.0)):
                self._account(emf, currents, solution, end, weight, remaining, tally)
                self._currents = end
                return
            effective = (emf[0] + gain * c0, emf[1] + gain * c1, emf[2] + gain * c2)
            positive = tuple(k for k in range(3) if currents[k] > 0.0)
            negative = tuple(k for k in range(3) if currents[k] < 0.0)
            held, _ = solve_pattern(effective, resistance + gain, drop, source_v, source_ohm, positive, negative)
            held_end = self._end_currents(currents, held.currents_a, weight)
            fractions = [currents[k] / (currents[k] - held_end[k]) for k in range(3) if currents[k] != 0.0 and held_end[k] * currents[k] <= 0.0]
            piece = remaining * min(1.0, max(1e-6, min(fractions))) if fractions else remaining
            weight = self._weight(piece, source_ohm)
            gain = inductance / (weight * piece)
            effective = (emf[0] + gain * currents[0], emf[1] + gain * currents[1], emf[2] + gain * currents[2])
            held, _ = solve_pattern(effective, resistance + gain, drop, source_v, source_ohm, positive, negative)
            held_end = self._end_currents(currents, held.currents_a, weight)
            self._account(emf, currents, held, held_end, weight, piece, tally)
            currents = self._extinguish(currents, held_end, tally)
            remaining -= piece
            if remaining <= 1e-9 * duration_s:
                break
        self._currents = currents

    def _weight(self, h: float, source_ohm: float) -> float:
        """Implicit weight of the step: the midpoint rule (energy-exact), or backward Euler where the
        circuit's time constant is shorter than the step (the midpoint rule would ring there)."""
        return 0.5 if self.params.phase_inductance_h >= h * (self.params.phase_resistance_ohm + 0.5 * source_ohm) else 1.0

    @staticmethod
    def _end_currents(start, weighted, weight: float) -> tuple[float, float, float]:
        return (
            start[0] + (weighted[0] - start[0]) / weight,
            start[1] + (weighted[1] - start[1]) / weight,
            start[2] + (weighted[2] - start[2]) / weight,
        )

    def _account(self, emf, start, solution, end, weight: float, h: float, tally: ElectricalTally) -> None:
        """Book one (sub-)step. With ``i_w`` the weighted current the discrete balance is exact:
        ``e i_w h = R i_w^2 h + L (i1^2 - i0^2) / 2 + L (w - 1/2) (i1 - i0)^2 + diodes + DC``;
        the third term (zero for the midpoint rule) is the integrator's own dissipation."""
        m0, m1, m2 = solution.currents_a
        s0, s1, s2 = start
        e0, e1, e2 = end
        p = self.params
        tally.emf_j += (emf[0] * m0 + emf[1] * m1 + emf[2] * m2) * h
        tally.copper_j += p.phase_resistance_ohm * (m0 * m0 + m1 * m1 + m2 * m2) * h
        tally.magnetic_j += 0.5 * p.phase_inductance_h * (e0 * e0 + e1 * e1 + e2 * e2 - s0 * s0 - s1 * s1 - s2 * s2)
        if weight != 0.5:
            d0, d1, d2 = e0 - s0, e1 - s1, e2 - s2
            tally.commutation_j += p.phase_inductance_h * (weight - 0.5) * (d0 * d0 + d1 * d1 + d2 * d2)
        tally.diode_j += p.diode_forward_drop_v * (abs(m0) + abs(m1) + abs(m2)) * h
        if solution.dc_current_a > 0.0:
            self._tally_dc(solution.dc_current_a, solution.dc_voltage_v, h, tally)

    def _extinguish(self, start, end, tally: ElectricalTally) -> tuple[float, float, float]:
        """Force to zero the phase currents that reached (or passed) zero; book the magnetic energy left."""
        scale = max(abs(c) for c in start) or 1.0
        kept = [0.0 if (s != 0.0 and e * s <= 0.0) or abs(e) < 1e-9 * scale else e for s, e in zip(start, end)]
        live = [k for k in range(3) if kept[k] != 0.0]
        if len(live) < 2:
            kept = [0.0, 0.0, 0.0]
        elif len(live) == 2:
            imbalance = 0.5 * (kept[live[0]] + kept[live[1]])
            kept[live[0]] -= imbalance
            kept[live[1]] -= imbalance
        half_l = 0.5 * self.params.phase_inductance_h
        lost = half_l * (sum(e * e for e in end) - sum(k * k for k in kept))
        tally.magnetic_j -= lost
        tally.commutation_j += lost
        return (kept[0], kept[1], kept[2])
