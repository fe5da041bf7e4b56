"""Two-degree-of-freedom quarter car (paper Eq. 1; MODEL.md section 1).

    m_b x_b'' = -k_s (x_b - x_w) - c_s (x_b' - x_w') + F
    m_w x_w'' =  k_s (x_b - x_w) + c_s (x_b' - x_w') - k_t (x_w - x_g) - F

``F`` is the actuator force between body and wheel, positive pushing the body up and
the wheel down. Positions are measured from static equilibrium. The plant is linear
and is stepped exactly through the matrix exponential: over each exchange period the
actuator force is held (zero-order hold) and the road is the straight line between
this step's height and the next one's (first-order hold: the road ahead of the tyre
is known, and a held road would lag it by half a period, which shows in the tyre
deflection, a small difference of two large heights).

Each exchange step has two halves, so that the blocks that act on the plant can see
its state before they act: ``observe(road_height)`` reports the state at the start of
the step, ``advance(road_height, next_road_height, force)`` moves it to the next.

The tyre pushes and never pulls: its force is ``F_s + k_t (x_g - x_w)`` with the static
load ``F_s = (m_b + m_w) g`` while that is positive, and zero while the wheel is in the
air (``m_w x_w'' = k_s (x_b - x_w) + c_s (x_b' - x_w') - F_s - F``). The linkage's end
stops (``EndStops``) act between body and wheel as well: beyond the travel at which the
linkage reaches an end stop, a bump stop pushes back with ``-k_e p - c_e (x_b' - x_w')``,
``p`` the travel beyond the stop. Every phase (tyre on or off; free travel or either
stop) is linear and is integrated exactly; where a step changes phase inside it, the
moment (lift-off, touchdown, reaching or leaving a stop) is found on the exact solution
and the step goes on from there in the next phase. The stops' energy, elastic and
damped, comes from the same exact solution (the damping's ``c_e \\int (x_b' - x_w')^2 dt``
as Van Loan's integral of the matrix exponential). A step that stays clear of every
change of phase takes the free phase's precomputed propagator, so runs that never lift
off or reach a stop give exactly the results of the linear plant.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

GRAVITY_MPS2 = 9.80665
CHORD_ACCEL_BOUND_MPS2 = 500.0
"""An acceleration no free-phase motion of a corner reaches (the wheel hop of a 45 kg wheel on a
200 kN/m tyre over a 5 cm step is about 50 m/s^2): the tyre force and the travel depart from the
straight line between their values at a step's two ends by at most ``a T^2 / 8`` times their
gain, so a step that is clearer than that of a change of phase at both ends cannot change phase
within it."""
CONTACT_CLEARANCE = 0.01
"""A step whose tyre force stays above this share of the static load (or the chord bound, if
larger) at both ends cannot leave the road within it."""
PHASE_SAMPLES = 16
"""Points per step at which a step near a change of phase looks for one before locating it."""
MAX_PHASE_CHANGES = 8
"""Changes of phase located within one step; the rest of a step that chatters more than this
stays in the phase it is in."""
FREE, EXTENSION_STOP, COMPRESSION_STOP = 0, 1, -1
"""Where the travel is: between the end stops, beyond the extension stop, beyond the
compression stop."""


@dataclass(frozen=True)
class QuarterCarParameters:
    """Masses, stiffnesses and the conventional damper of one corner."""

    body_mass_kg: float
    wheel_mass_kg: float
    spring_stiffness_n_per_m: float
    damping_n_s_per_m: float
    tire_stiffness_n_per_m: float

    @property
    def static_tire_load_n(self) -> float:
        """Weight of the corner on its tyre, ``(m_b + m_w) g``."""
        return (self.body_mass_kg + self.wheel_mass_kg) * GRAVITY_MPS2

    def symbols(self) -> tuple[float, float, float, float, float]:
        """``(m_b, m_w, k_s, c_s, k_t)``, the parameters under the names the equations use."""
        return (
            self.body_mass_kg,
            self.wheel_mass_kg,
            self.spring_stiffness_n_per_m,
            self.damping_n_s_per_m,
            self.tire_stiffness_n_per_m,
        )


@dataclass(frozen=True)
class EndStops:
    """The bump stops beyond the linkage's end stops, acting on the suspension travel.

    Attributes:
        compression_travel_m: travel (negative) at which the linkage reaches its compression
            stop.
        extension_travel_m: travel (positive) at which it reaches its extension stop.
        stiffness_n_per_m: bump-stop stiffness beyond either.
        damping_n_s_per_m: bump-stop damping while one is pressed.
    """

    compression_travel_m: float
    extension_travel_m: float
    stiffness_n_per_m: float
    damping_n_s_per_m: float

    def zone(self, suspension_travel_m: float) -> int:
        """``FREE``, ``EXTENSION_STOP`` or ``COMPRESSION_STOP`` for this travel."""
        if suspension_travel_m > self.extension_travel_m:
            return EXTENSION_STOP
        if suspension_travel_m < self.compression_travel_m:
            return COMPRESSION_STOP
        return FREE

    def edge_m(self, zone: int) -> float:
        """The travel at which ``zone``'s stop begins (zero for the free zone)."""
        if zone == EXTENSION_STOP:
            return self.extension_travel_m
        if zone == COMPRESSION_STOP:
            return self.compression_travel_m
        return 0.0

    def potential_j(self, suspension_travel_m: float) -> float:
        """Elastic energy the stops hold at this travel."""
        zone = self.zone(suspension_travel_m)
        if zone == FREE:
            return 0.0
        beyond = suspension_travel_m - self.edge_m(zone)
        return 0.5 * self.stiffness_n_per_m * beyond * beyond


def continuous_matrices(params: QuarterCarParameters) -> tuple[np.ndarray, np.ndarray]:
    """State matrices of ``X' = A X + B u`` with ``X = [x_b', x_w', x_b, x_w]``,
    ``u = [x_g, F]``.
    """
    mb, mw, ks, cs, kt = params.symbols()
    a = np.array(
        [
            [-cs / mb, cs / mb, -ks / mb, ks / mb],
            [cs / mw, -cs / mw, ks / mw, -(ks + kt) / mw],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
        ]
    )
    b = np.array([[0.0, 1.0 / mb], [kt / mw, -1.0 / mw], [0.0, 0.0], [0.0, 0.0]])
    return a, b


def zero_order_hold(a: np.ndarray, b: np.ndarray, period_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretisation of ``X' = A X + B u`` with ``u`` held over ``period_s``."""
    n, m = b.shape
    augmented = np.zeros((n + m, n + m))
    augmented[:n, :n] = a
    augmented[:n, n:] = b
    from scipy.linalg import expm  # loaded by the plant alone, not by every block

    exponential = expm(augmented * period_s)
    return exponential[:n, :n], exponential[:n, n:]


def phase_matrix(
    params: QuarterCarParameters,
    in_contact: bool,
    zone: int = FREE,
    stops: EndStops | None = None,
) -> np.ndarray:
    """``z' = M z`` for ``z = [x_b', x_w', x_b, x_w, x_g, x_g', F, 1]``: the plant in contact
    (linear tyre) or in flight (no tyre force), free or against a stop, with the road ramping
    and the force held.
    """
    mb, mw, ks, cs, kt = params.symbols()
    static = params.static_tire_load_n
    m = np.zeros((8, 8))
    m[0, :4] = [-cs / mb, cs / mb, -ks / mb, ks / mb]
    m[0, 6] = 1.0 / mb
    if in_contact:
        m[1, :5] = [cs / mw, -cs / mw, ks / mw, -(ks + kt) / mw, kt / mw]
    else:
        m[1, :4] = [cs / mw, -cs / mw, ks / mw, -ks / mw]
        m[1, 7] = -static / mw
    m[1, 6] = -1.0 / mw
    if zone != FREE and stops is not None:
        ke, ce, edge = stops.stiffness_n_per_m, stops.damping_n_s_per_m, stops.edge_m(zone)
        stop_row = np.array([-ce, ce, -ke, ke, 0.0, 0.0, 0.0, ke * edge])
        m[0] += stop_row / mb
        m[1] -= stop_row / mw
    m[2, 0] = m[3, 1] = m[4, 5] = 1.0
    return m


def _van_loan(
    matrix: np.ndarray, weight: np.ndarray, duration_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """``exp(M t)`` and ``\\int_0^t exp(M' s) W exp(M s) ds`` (Van Loan, 1978), so that the
    integral of ``z' W z`` along the exact solution from ``z0`` is ``z0' G z0``.
    """
    from scipy.linalg import expm

    n = matrix.shape[0]
    block = np.zeros((2 * n, 2 * n))
    block[:n, :n] = -matrix.T
    block[:n, n:] = weight
    block[n:, n:] = matrix
    exponential = expm(block * duration_s)
    propagator = exponential[n:, n:]
    return propagator, propagator.T @ exponential[:n, n:]


class QuarterCarState(NamedTuple):
    """Plant state and outputs at the start of an exchange step.

    Accelerations are those just before the step, under the previous step's force.
    """

    body_velocity_mps: float
    wheel_velocity_mps: float
    body_position_m: float
    wheel_position_m: float
    body_accel_mps2: float
    wheel_accel_mps2: float
    suspension_travel_m: float
    """x_b - x_w: positive when the suspension extends."""
    tire_deflection_m: float
    """x_w - x_g: negative when the tyre is compressed."""
    dynamic_tire_load_n: float
    """k_t (x_g - x_w): tyre load above the static load; below -static load the wheel lifts off."""


class QuarterCar:
    """Quarter car stepped exactly at a fixed exchange period.

    Attributes:
        air_time_s: time the wheel has spent in the air since the start (lift-off to touchdown,
            exact).
        end_stop_time_s: time the travel has spent beyond an end stop (exact).
        end_stop_j: energy the stops have taken from the suspension (the elastic energy they
            hold now and what their damping dissipated).
    """

    def __init__(
        self,
        params: QuarterCarParameters,
        period_s: float,
        initial_road_height_m: float = 0.0,
        stops: EndStops | None = None,
    ) -> None:
        self.params = params
        self.period_s = period_s
        self.stops = stops
        a, b = continuous_matrices(params)
        road_ramp = np.zeros((5, 5))
        road_ramp[:4, :4] = a
        road_ramp[:4, 4] = b[:, 0]
        ramp_input = np.zeros((5, 2))
        ramp_input[4, 0] = 1.0
        ramp_input[:4, 1] = b[:, 1]
        ad, bd = zero_order_hold(road_ramp, ramp_input, period_s)
        from_height = ad[:4, 4] - bd[:4, 0] / period_s
        to_next_height = bd[:4, 0] / period_s
        self._ad = tuple(tuple(float(v) for v in row[:4]) for row in ad[:4])
        self._bd = tuple(
            (float(h0), float(h1), float(f))
            for h0, h1, f in zip(from_height, to_next_height, bd[:4, 1], strict=True)
        )
        self._accel_rows = tuple(
            tuple(float(v) for v in a[i]) + tuple(float(v) for v in b[i]) for i in range(2)
        )
        self._state = (0.0, 0.0, initial_road_height_m, initial_road_height_m)
        self._held_force_n = 0.0
        self.in_contact = True
        self.zone = FREE
        self.air_time_s = 0.0
        self.end_stop_time_s = 0.0
        self.end_stop_j = 0.0
        self._static_load_n = params.static_tire_load_n
        chord = CHORD_ACCEL_BOUND_MPS2 * period_s * period_s / 8.0
        self._clearance_n = max(
            CONTACT_CLEARANCE * self._static_load_n, params.tire_stiffness_n_per_m * chord
        )
        if stops is None:
            self._free_travel_m = (-np.inf, np.inf)
        else:
            self._free_travel_m = (
                stops.compression_travel_m + chord,
                stops.extension_travel_m - chord,
            )
        damping = 0.0 if stops is None else stops.damping_n_s_per_m
        rate = np.zeros(8)
        rate[0], rate[1] = 1.0, -1.0
        self._dissipation_weight = damping * np.outer(rate, rate)
        self._phase_matrices: dict[tuple[bool, int], np.ndarray] = {}
        self._full_steps: dict[tuple[bool, int], tuple[np.ndarray, np.ndarray]] = {}
        self._samples: dict[tuple[bool, int], np.ndarray] = {}
        from scipy.linalg import expm

        self._expm = expm

    def observe(self, road_height_m: float) -> QuarterCarState:
        """State at the start of this step, with this step's road height."""
        vb, vw, xb, xw = self._state
        held_force = self._held_force_n
        tire_deflection = xw - road_height_m
        tire_load = -self.params.tire_stiffness_n_per_m * tire_deflection
        if self.in_contact and self.zone == FREE:
            row_b, row_w = self._accel_rows
            body_accel = (
                row_b[0] * vb
                + row_b[1] * vw
                + row_b[2] * xb
                + row_b[3] * xw
                + row_b[5] * held_force
            )
            wheel_accel = (
                row_w[0] * vb
                + row_w[1] * vw
                + row_w[2] * xb
                + row_w[3] * xw
                + row_w[4] * road_height_m
                + row_w[5] * held_force
            )
        else:
            rates = self._phase((self.in_contact, self.zone))[:2] @ np.array(
                [vb, vw, xb, xw, road_height_m, 0.0, held_force, 1.0]
            )
            body_accel, wheel_accel = float(rates[0]), float(rates[1])
            if not self.in_contact:
                tire_load = -self._static_load_n
        return QuarterCarState(
            vb, vw, xb, xw, body_accel, wheel_accel, xb - xw, tire_deflection, tire_load
        )

    def advance(
        self, road_height_m: float, next_road_height_m: float, actuator_force_n: float
    ) -> float:
        """Move the state one period on: road ramping to ``next_road_height_m``, force held.

        Returns:
            The work the actuator force did on the plant during the step, in J
            (exact under the hold: force times the change of suspension travel).
        """
        vb, vw, xb, xw = self._state
        low, high = self._free_travel_m
        if (
            not self.in_contact
            or self.zone != FREE
            or self._tire_force_n(xw, road_height_m) < self._clearance_n
            or not low < xb - xw < high
        ):
            return self._advance_in_phases(road_height_m, next_road_height_m, actuator_force_n)
        (a00, a01, a02, a03), (a10, a11, a12, a13), (a20, a21, a22, a23), (a30, a31, a32, a33) = (
            self._ad
        )
        (b00, c00, f00), (b10, c10, f10), (b20, c20, f20), (b30, c30, f30) = self._bd
        h0, h1, force = road_height_m, next_road_height_m, actuator_force_n
        xb_next = a20 * vb + a21 * vw + a22 * xb + a23 * xw + b20 * h0 + c20 * h1 + f20 * force
        xw_next = a30 * vb + a31 * vw + a32 * xb + a33 * xw + b30 * h0 + c30 * h1 + f30 * force
        if (
            self._tire_force_n(xw_next, h1) < self._clearance_n
            or not low < xb_next - xw_next < high
        ):
            return self._advance_in_phases(road_height_m, next_road_height_m, actuator_force_n)
        self._state = (
            a00 * vb + a01 * vw + a02 * xb + a03 * xw + b00 * h0 + c00 * h1 + f00 * force,
            a10 * vb + a11 * vw + a12 * xb + a13 * xw + b10 * h0 + c10 * h1 + f10 * force,
            xb_next,
            xw_next,
        )
        self._held_force_n = force
        return force * (xb_next - xw_next - (xb - xw))

    def _tire_force_n(self, wheel_position_m: float, road_height_m: float) -> float:
        """The contact force the tyre would carry, ``F_s + k_t (x_g - x_w)`` (negative: in air)."""
        return self._static_load_n + self.params.tire_stiffness_n_per_m * (
            road_height_m - wheel_position_m
        )

    def _phase(self, phase: tuple[bool, int]) -> np.ndarray:
        matrix = self._phase_matrices.get(phase)
        if matrix is None:
            matrix = phase_matrix(self.params, phase[0], phase[1], self.stops)
            self._phase_matrices[phase] = matrix
        return matrix

    def _advance_in_phases(
        self, road_height_m: float, next_road_height_m: float, actuator_force_n: float
    ) -> float:
        """One step near or across a change of phase: the exact solution of each phase, switched
        at every lift-off, touchdown, and arrival at or departure from a stop inside the step.
        """
        period = self.period_s
        vb, vw, xb, xw = self._state
        slope = (next_road_height_m - road_height_m) / period
        z = np.array([vb, vw, xb, xw, road_height_m, slope, actuator_force_n, 1.0])
        start_potential = 0.0 if self.stops is None else self.stops.potential_j(xb - xw)
        phase = self._phase_at(z, (self.in_contact, self.zone))
        elapsed = 0.0
        dissipated = 0.0
        for changes in range(MAX_PHASE_CHANGES + 1):
            remaining = period - elapsed
            end, heat = self._propagate(z, phase, remaining)
            change = (
                self._first_change(z, phase, remaining, end)
                if changes < MAX_PHASE_CHANGES
                else None
            )
            duration = remaining if change is None else change
            if change is not None:
                end, heat = self._propagate(z, phase, change)
            self._book_phase_time(phase, duration)
            dissipated += heat
            z = end
            elapsed += duration
            if change is None:
                break
            phase = self._phase_at(z, phase)
        self.in_contact, self.zone = phase
        self._state = (float(z[0]), float(z[1]), float(z[2]), float(z[3]))
        self._held_force_n = actuator_force_n
        if self.stops is not None:
            end_potential = self.stops.potential_j(self._state[2] - self._state[3])
            self.end_stop_j += end_potential - start_potential + dissipated
        return actuator_force_n * (self._state[2] - self._state[3] - (xb - xw))

    def _book_phase_time(self, phase: tuple[bool, int], duration_s: float) -> None:
        if not phase[0]:
            self.air_time_s += duration_s
        if phase[1] != FREE:
            self.end_stop_time_s += duration_s

    def _phase_at(self, z: np.ndarray, previous: tuple[bool, int]) -> tuple[bool, int]:
        """The phase a state is in: the tyre in contact while it would push (or when it just
        touched down and is pressing on), the zone of its travel (on a stop's edge, the zone it
        is moving into). ``previous`` decides a state exactly at an edge that is not moving."""
        force = self._tire_force_n(float(z[3]), float(z[4]))
        if force != 0.0:
            contact = force > 0.0
        else:
            closing = float(z[5] - z[1])
            contact = closing >= 0.0 if closing != 0.0 else previous[0]
        zone = FREE
        if self.stops is not None:
            travel, rate = float(z[2] - z[3]), float(z[0] - z[1])
            zone = self.stops.zone(travel)
            if zone == FREE:
                if travel == self.stops.extension_travel_m and rate > 0.0:
                    zone = EXTENSION_STOP
                elif travel == self.stops.compression_travel_m and rate < 0.0:
                    zone = COMPRESSION_STOP
        return contact, zone

    def _margins(self, state: np.ndarray, phase: tuple[bool, int]) -> list[float]:
        """How far ``state`` is from leaving ``phase``, one value per way out (the tyre force, the
        travel to each edge it can cross); all are at least zero while it is in the phase."""
        force = self._tire_force_n(float(state[3]), float(state[4]))
        margins = [force if phase[0] else -force]
        stops = self.stops
        if stops is not None:
            travel = float(state[2] - state[3])
            if phase[1] == FREE:
                margins += [stops.extension_travel_m - travel, travel - stops.compression_travel_m]
            elif phase[1] == EXTENSION_STOP:
                margins.append(travel - stops.extension_travel_m)
            else:
                margins.append(stops.compression_travel_m - travel)
        return margins

    def _propagate(
        self, z: np.ndarray, phase: tuple[bool, int], duration_s: float
    ) -> tuple[np.ndarray, float]:
        """The exact state ``duration_s`` on in ``phase``, and the stop damping's heat over it."""
        if duration_s <= 0.0:
            return z, 0.0
        stopped = phase[1] != FREE
        if duration_s == self.period_s:
            full = self._full_steps.get(phase)
            if full is None:
                full = (
                    _van_loan(self._phase(phase), self._dissipation_weight, duration_s)
                    if stopped
                    else (self._expm(self._phase(phase) * duration_s), np.zeros((8, 8)))
                )
                self._full_steps[phase] = full
            propagator, heat = full
            return np.asarray(propagator @ z), float(z @ heat @ z) if stopped else 0.0
        if stopped:
            propagator, heat = _van_loan(self._phase(phase), self._dissipation_weight, duration_s)
            return np.asarray(propagator @ z), float(z @ heat @ z)
        return np.asarray(self._expm(self._phase(phase) * duration_s) @ z), 0.0

    def _sample_propagators(self, phase: tuple[bool, int]) -> np.ndarray:
        """``exp(M T i / n)`` for ``i = 1..n``, the sample points of a whole step in ``phase``."""
        samples = self._samples.get(phase)
        if samples is None:
            matrix = self._phase(phase)
            samples = np.array(
                [
                    self._expm(matrix * self.period_s * index / PHASE_SAMPLES)
                    for index in range(1, PHASE_SAMPLES + 1)
                ]
            )
            self._samples[phase] = samples
        return samples

    def _first_change(
        self, z: np.ndarray, phase: tuple[bool, int], duration_s: float, end: np.ndarray
    ) -> float | None:
        """When inside ``duration_s`` the state first leaves ``phase`` (to within 1e-12 of the
        period), or ``None``."""
        samples = PHASE_SAMPLES
        matrix = self._phase(phase)
        previous, at_low = 0.0, self._margins(z, phase)
        found: float | None = None
        whole = duration_s == self.period_s
        states = self._sample_propagators(phase) @ z if whole else None
        for index in range(1, samples + 1):
            at = duration_s * index / samples
            if index == samples:
                state = end
            elif states is not None:
                state = states[index - 1]
            else:
                state = self._expm(matrix * at) @ z
            margins = self._margins(state, phase)
            if min(margins) < 0.0:
                found, at_high = at, margins
                break
            previous, at_low = at, margins
        if found is None:
            return None

        def margin_of(way: int, time_s: float) -> float:
            return self._margins(self._expm(matrix * time_s) @ z, phase)[way]

        return min(
            self._crossing(functools.partial(margin_of, way), previous, found, low, high)
            for way, (low, high) in enumerate(zip(at_low, at_high, strict=True))
            if high < 0.0
        )

    def _crossing(
        self,
        margin: Callable[[float], float],
        low_s: float,
        high_s: float,
        low_value: float,
        high_value: float,
    ) -> float:
        """The first time past which ``margin`` (at least zero at ``low_s``, negative at
        ``high_s``) is negative, to within 1e-12 of the period: regula falsi with the Illinois
        modification, so that both ends of the bracket close in a few evaluations."""
        tolerance = 1e-12 * self.period_s
        moved = 0
        for count in itertools.count():
            if high_s - low_s <= tolerance:
                break
            guess = (low_s * high_value - high_s * low_value) / (high_value - low_value)
            if count % 4 == 3 or not low_s < guess < high_s:
                guess = 0.5 * (low_s + high_s)
            value = margin(guess)
            if value < 0.0:
                high_s, high_value = guess, value
                if moved == -1:
                    low_value *= 0.5
                moved = -1
            else:
                low_s, low_value = guess, value
                if moved == 1:
                    high_value *= 0.5
                moved = 1
        return high_s
