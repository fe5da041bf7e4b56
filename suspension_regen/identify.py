"""Identify the prototype's unknown parameters from the paper's bench test (Table 2) by least
squares.

The bench rig (``bench_rig``) is run at Table 2's frequencies and the fitted keys
are moved, in log space (they are all positive), to minimise the relative errors of
the peak load voltage. Peak current and power are not separate data: on the 50 ohm
load they are ``U / R`` and ``U^2 / R`` of the same voltage. The fit reports each
parameter's standard error and the correlations from the Jacobian, so a parameter
the table cannot pin down shows as such instead of as a confident number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from suspension_regen.bench_rig import paper_table2, run_bench_point
from suspension_regen.config import Config
from suspension_regen.config import with_values as config_with_values
from suspension_regen.errors import ConfigError

DEFAULT_FIT = ("linkage_generator.emf_constant_v_s_per_rad", "linkage_generator.phase_inductance_h")
FITTABLE = (
    "linkage_generator.emf_constant_v_s_per_rad",
    "linkage_generator.phase_inductance_h",
    "linkage_generator.phase_resistance_ohm",
    "linkage_generator.bearing_friction_n_m",
    "linkage_generator.rotor_inertia_kg_m2",
    "road_profile.sine_amplitude_m",
)


@dataclass(frozen=True)
class Identification:
    """Fitted values, their uncertainty, and the fit's relative errors per frequency."""

    values: dict[str, float]
    standard_errors: dict[str, float]
    correlation: list[list[float]]
    frequencies_hz: list[float]
    relative_errors: list[float]
    evaluations: int

    @property
    def rms_relative_error(self) -> float:
        """Root-mean-square relative error of the fitted peak voltages."""
        return float(np.sqrt(np.mean(np.square(self.relative_errors))))


def check_fit_keys(keys: list[str]) -> list[str]:
    """Keys that may be fitted, or a ConfigError naming the first that may not."""
    if not keys:
        raise ConfigError(f"--fit needs at least one key; allowed: {', '.join(FITTABLE)}")
    for key in keys:
        if key not in FITTABLE:
            raise ConfigError(f"--fit: {key!r} cannot be fitted; allowed: {', '.join(FITTABLE)}")
    if len(set(keys)) != len(keys):
        raise ConfigError(f"--fit: keys repeat in {', '.join(keys)}")
    return keys


def with_values(config: Config, values: dict[str, float]) -> Config:
    """A copy of ``config`` with the fitted ``values`` set."""
    return config_with_values(config, {key: float(value) for key, value in values.items()})


def identify(config: Config, keys: list[str]) -> Identification:
    """Fit ``keys`` so the bench rig's peak voltages match Table 2."""
    table = paper_table2()
    frequencies = [row["excitation_hz"] for row in table]
    measured = np.array([row["max_voltage_v"] for row in table])
    start = np.log([config[key] for key in keys])
    evaluations = 0

    def residuals(log_values: np.ndarray) -> np.ndarray:
        nonlocal evaluations
        evaluations += 1
        trial = with_values(config, dict(zip(keys, np.exp(log_values), strict=True)))
        simulated = np.array([run_bench_point(trial, f).max_voltage_v for f in frequencies])
        return simulated / measured - 1.0

    fit = least_squares(
        residuals, start, diff_step=1e-3, x_scale=1.0, xtol=1e-10, ftol=1e-10, max_nfev=200
    )
    values = dict(zip(keys, np.exp(fit.x).tolist(), strict=True))
    jacobian = fit.jac
    dof = max(1, len(frequencies) - len(keys))
    variance = float(np.sum(fit.fun**2)) / dof
    try:
        covariance = np.linalg.inv(jacobian.T @ jacobian) * variance
    except np.linalg.LinAlgError:
        covariance = np.full((len(keys), len(keys)), math.inf)
    log_errors = np.sqrt(np.abs(np.diag(covariance)))
    scale = np.outer(log_errors, log_errors)
    correlation = np.divide(covariance, scale, out=np.zeros_like(covariance), where=scale > 0)
    return Identification(
        values=values,
        standard_errors={
            key: values[key] * float(err) for key, err in zip(keys, log_errors, strict=True)
        },
        correlation=correlation.round(4).tolist(),
        frequencies_hz=frequencies,
        relative_errors=fit.fun.tolist(),
        evaluations=evaluations,
    )
