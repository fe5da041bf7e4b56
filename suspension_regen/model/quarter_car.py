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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

GRAVITY_MPS2 = 9.80665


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
        return QuarterCarState(
            vb,
            vw,
            xb,
            xw,
            body_accel,
            wheel_accel,
            xb - xw,
            tire_deflection,
            -self.params.tire_stiffness_n_per_m * tire_deflection,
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
        (a00, a01, a02, a03), (a10, a11, a12, a13), (a20, a21, a22, a23), (a30, a31, a32, a33) = (
            self._ad
        )
        (b00, c00, f00), (b10, c10, f10), (b20, c20, f20), (b30, c30, f30) = self._bd
        h0, h1, force = road_height_m, next_road_height_m, actuator_force_n
        xb_next = a20 * vb + a21 * vw + a22 * xb + a23 * xw + b20 * h0 + c20 * h1 + f20 * force
        xw_next = a30 * vb + a31 * vw + a32 * xb + a33 * xw + b30 * h0 + c30 * h1 + f30 * force
        self._state = (
            a00 * vb + a01 * vw + a02 * xb + a03 * xw + b00 * h0 + c00 * h1 + f00 * force,
            a10 * vb + a11 * vw + a12 * xb + a13 * xw + b10 * h0 + c10 * h1 + f10 * force,
            xb_next,
            xw_next,
        )
        self._held_force_n = force
        return force * (xb_next - xw_next - (xb - xw))
