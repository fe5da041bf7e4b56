"""Closed-form and linear-systems results for the passive quarter car.

These are the references the simulator is validated against: the stationary
covariance from the Lyapunov equation on an ISO 8608 road, the damper power of
Zuo & Zhang (J. Vib. Acoust. 2013), and the plant's frequency response.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from suspension_regen.model.iso8608 import REFERENCE_SPATIAL_FREQUENCY_PER_M
from suspension_regen.model.quarter_car import QuarterCarParameters, continuous_matrices


def damper_power_ceiling_w(
    tire_stiffness_n_per_m: float,
    roughness_m3: float | npt.NDArray[np.float64],
    speed_mps: float | npt.NDArray[np.float64],
) -> float | npt.NDArray[np.float64]:
    """Mean power a passive damper dissipates on an ISO road, ``pi^2 k_t Gq(n0) n0^2 v``.

    Independent of masses, spring and damper: the ceiling of what any
    damper-replacing harvester can take from that road.
    """
    n0 = REFERENCE_SPATIAL_FREQUENCY_PER_M
    return math.pi**2 * tire_stiffness_n_per_m * roughness_m3 * n0 * n0 * speed_mps


@dataclass(frozen=True)
class StationaryResponse:
    """Stationary statistics of the passive quarter car on a random road."""

    rms_body_accel_mps2: float
    rms_suspension_travel_m: float
    rms_tire_deflection_m: float
    mean_damper_power_w: float


def stationary_response(
    params: QuarterCarParameters,
    roughness_m3: float,
    speed_mps: float,
    cutoff_spatial_frequency_per_m: float,
) -> StationaryResponse:
    """Solve the Lyapunov equation of the plant driven by the filtered-white-noise road.

    The augmented state is ``[x_b', x_w', x_b, x_w, x_g]`` (MODEL.md section 1) and the
    white noise has one-sided unit PSD (two-sided intensity 1/2), which gives the
    ISO 8608 road PSD.
    """
    a4, b4 = continuous_matrices(params)
    n0 = REFERENCE_SPATIAL_FREQUENCY_PER_M
    a = np.zeros((5, 5))
    a[:4, :4] = a4
    a[:4, 4] = b4[:, 0]
    a[4, 4] = -2.0 * math.pi * cutoff_spatial_frequency_per_m * speed_mps
    noise_input = np.zeros((5, 1))
    noise_input[4, 0] = 2.0 * math.pi * n0 * math.sqrt(roughness_m3 * speed_mps)
    from scipy.linalg import solve_continuous_lyapunov

    covariance = solve_continuous_lyapunov(a, -0.5 * noise_input @ noise_input.T)

    def rms(row: np.ndarray) -> float:
        return math.sqrt(float(row @ covariance @ row))

    body_accel = a[0]
    travel = np.array([0.0, 0.0, 1.0, -1.0, 0.0])
    tire = np.array([0.0, 0.0, 0.0, 1.0, -1.0])
    relative_velocity = np.array([1.0, -1.0, 0.0, 0.0, 0.0])
    return StationaryResponse(
        rms_body_accel_mps2=rms(body_accel),
        rms_suspension_travel_m=rms(travel),
        rms_tire_deflection_m=rms(tire),
        mean_damper_power_w=params.damping_n_s_per_m * rms(relative_velocity) ** 2,
    )


@dataclass(frozen=True)
class FrequencyResponse:
    """Complex response per metre of sinusoidal road height at one frequency."""

    body_accel_per_m: complex
    suspension_travel_per_m: complex
    tire_deflection_per_m: complex


@dataclass(frozen=True)
class Mode:
    """A free vibration mode of the linear quarter car: its undamped natural frequency and its
    damping ratio, from the eigenvalue pair ``-zeta w +- j w sqrt(1 - zeta^2)``."""

    natural_frequency_hz: float
    damping_ratio: float


def natural_modes(params: QuarterCarParameters) -> tuple[Mode, Mode]:
    """The body-bounce and wheel-hop modes (in that order) of the plant with its strut's
    viscous damping ``params.damping_n_s_per_m``. An overdamped mode (two real eigenvalues) has
    a damping ratio of at least 1: ``(l1 + l2) / (2 sqrt(l1 l2))``."""
    a, _ = continuous_matrices(params)
    eigenvalues = np.linalg.eigvals(a)
    pairs = [
        Mode(abs(root) / (2.0 * math.pi), -root.real / abs(root))
        for root in eigenvalues
        if root.imag > 0.0
    ]
    real_roots = sorted(-root.real for root in eigenvalues if root.imag == 0.0)
    for first, second in zip(real_roots[0::2], real_roots[1::2], strict=True):
        product = math.sqrt(first * second)
        pairs.append(Mode(product / (2.0 * math.pi), (first + second) / (2.0 * product)))
    body, wheel = sorted(pairs, key=lambda mode: mode.natural_frequency_hz)
    return body, wheel


def frequency_response(params: QuarterCarParameters, frequency_hz: float) -> FrequencyResponse:
    """Steady-state response of the passive plant to ``x_g = exp(j 2 pi f t)``."""
    a, b = continuous_matrices(params)
    s = 2j * math.pi * frequency_hz
    state = np.linalg.solve(s * np.eye(4) - a, b[:, 0])
    return FrequencyResponse(
        body_accel_per_m=complex(s * state[0]),
        suspension_travel_per_m=complex(state[2] - state[3]),
        tire_deflection_per_m=complex(state[3] - 1.0),
    )
