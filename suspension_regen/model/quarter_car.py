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
air (``m_w x_w'' = k_s (x_b - x_w) + c_s (x_b' - x_w') - F_s - F``). Both phases are linear
and are integrated exactly; where the tyre force changes sign inside a step, the moment
of lift-off or touchdown is found (bisection on the exact solution) and the step goes on
from there in the other phase. A step whose tyre force stays clear of zero takes the
contact phase's precomputed propagator, so roads without lift-off give exactly the
results of the linear plant.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

GRAVITY_MPS2 = 9.80665
CONTACT_CLEARANCE = 0.01
"""A step whose tyre force stays above this share of the static load at both ends cannot leave
the road within it (the force departs from a straight line between its ends by ``k_t a T^2 / 8``,
a few newtons for any wheel acceleration a plant reaches at these periods)."""
PHASE_SAMPLES = 16
"""Points per step at which a step near the air looks for a change of phase before bisecting."""
MAX_PHASE_CHANGES = 8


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


def phase_matrix(params: QuarterCarParameters, in_contact: bool) -> np.ndarray:
    """``z' = M z`` for ``z = [x_b', x_w', x_b, x_w, x_g, x_g', F, 1]``: the plant in contact
    (linear tyre) or in flight (no tyre force), with the road ramping and the force held.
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
    m[2, 0] = m[3, 1] = m[4, 5] = 1.0
    return m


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
    """Quarter car stepped exactly at a fixed exchange period."""

    def __init__(
        self, params: QuarterCarParameters, period_s: float, initial_road_height_m: float = 0.0
    ) -> None:
        self.params = params
        self.period_s = period_s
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
        self.air_time_s = 0.0
        """Time the wheel has spent in the air since the start (lift-off to touchdown, exact)."""
        self._static_load_n = params.static_tire_load_n
        self._clearance_n = CONTACT_CLEARANCE * self._static_load_n
        self._phase_matrices = {phase: phase_matrix(params, phase) for phase in (True, False)}
        from scipy.linalg import expm

        self._expm = expm
        self._flight_step = expm(self._phase_matrices[False] * period_s)

    def observe(self, road_height_m: float) -> QuarterCarState:
        """State at the start of this step, with this step's road height."""
        vb, vw, xb, xw = self._state
        row_b, row_w = self._accel_rows
        held_force = self._held_force_n
        body_accel = (
            row_b[0] * vb + row_b[1] * vw + row_b[2] * xb + row_b[3] * xw + row_b[5] * held_force
        )
        wheel_accel = (
            row_w[0] * vb
            + row_w[1] * vw
            + row_w[2] * xb
            + row_w[3] * xw
            + row_w[4] * road_height_m
            + row_w[5] * held_force
        )
        tire_deflection = xw - road_height_m
        tire_load = -self.params.tire_stiffness_n_per_m * tire_deflection
        if not self.in_contact:
            wheel_accel += (-self._static_load_n - tire_load) / self.params.wheel_mass_kg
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
        if not self.in_contact or self._tire_force_n(xw, road_height_m) < self._clearance_n:
            return self._advance_in_phases(road_height_m, next_road_height_m, actuator_force_n)
        (a00, a01, a02, a03), (a10, a11, a12, a13), (a20, a21, a22, a23), (a30, a31, a32, a33) = (
            self._ad
        )
        (b00, c00, f00), (b10, c10, f10), (b20, c20, f20), (b30, c30, f30) = self._bd
        h0, h1, force = road_height_m, next_road_height_m, actuator_force_n
        xb_next = a20 * vb + a21 * vw + a22 * xb + a23 * xw + b20 * h0 + c20 * h1 + f20 * force
        xw_next = a30 * vb + a31 * vw + a32 * xb + a33 * xw + b30 * h0 + c30 * h1 + f30 * force
        if self._tire_force_n(xw_next, h1) < self._clearance_n:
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

    def _advance_in_phases(
        self, road_height_m: float, next_road_height_m: float, actuator_force_n: float
    ) -> float:
        """One step near or in the air: the exact solution of each phase, switched at every
        lift-off and touchdown inside the step.
        """
        period = self.period_s
        vb, vw, xb, xw = self._state
        slope = (next_road_height_m - road_height_m) / period
        z = np.array([vb, vw, xb, xw, road_height_m, slope, actuator_force_n, 1.0])
        elapsed = 0.0
        contact = self._contact_at(z)
        for _ in range(MAX_PHASE_CHANGES):
            remaining = period - elapsed
            end = self._propagate(z, contact, remaining)
            change = self._first_change(z, contact, remaining, end)
            if change is None:
                if not contact:
                    self.air_time_s += remaining
                z = end
                break
            if not contact:
                self.air_time_s += change
            z = self._propagate(z, contact, change)
            elapsed += change
            contact = not contact
        self.in_contact = contact
        self._state = (float(z[0]), float(z[1]), float(z[2]), float(z[3]))
        self._held_force_n = actuator_force_n
        return actuator_force_n * (self._state[2] - self._state[3] - (xb - xw))

    def _contact_at(self, z: np.ndarray) -> bool:
        """The phase a state starts in: in contact while the tyre would push (or when it just
        touched down and is pressing on)."""
        force = self._tire_force_n(float(z[3]), float(z[4]))
        if force != 0.0:
            return force > 0.0
        return float(z[5] - z[1]) >= 0.0

    def _propagate(self, z: np.ndarray, contact: bool, duration_s: float) -> np.ndarray:
        if duration_s <= 0.0:
            return z
        if not contact and duration_s == self.period_s:
            return np.asarray(self._flight_step @ z)
        return np.asarray(self._expm(self._phase_matrices[contact] * duration_s) @ z)

    def _first_change(
        self, z: np.ndarray, contact: bool, duration_s: float, end: np.ndarray
    ) -> float | None:
        """When inside ``duration_s`` the tyre force first crosses zero the wrong way for
        ``contact`` (to within 1e-12 of the period), or ``None``."""

        def wrong(state: np.ndarray) -> bool:
            force = self._tire_force_n(float(state[3]), float(state[4]))
            return force < 0.0 if contact else force > 0.0

        samples = PHASE_SAMPLES
        previous = 0.0
        found: float | None = None
        for index in range(1, samples + 1):
            at = duration_s * index / samples
            state = end if index == samples else self._propagate(z, contact, at)
            if wrong(state):
                found = at
                break
            previous = at
        if found is None:
            return None
        low, high = previous, found
        while high - low > 1e-12 * self.period_s:
            middle = 0.5 * (low + high)
            if wrong(self._propagate(z, contact, middle)):
                high = middle
            else:
                low = middle
        return high
