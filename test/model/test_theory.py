"""The quarter car's free modes (``model.theory.natural_modes``) against their limits in closed
form: a body too heavy to move leaves the wheel a single-degree-of-freedom oscillator on the
spring and the tyre, and a wheel too light to matter leaves the body one on the two in series."""

import math

import pytest

from suspension_regen.model.quarter_car import QuarterCarParameters
from suspension_regen.model.theory import natural_modes

SPRING, TIRE, WHEEL, BODY = 22000.0, 190000.0, 40.0, 320.0


def oscillator(stiffness_n_per_m: float, mass_kg: float, damping_n_s_per_m: float):
    """Natural frequency (Hz) and damping ratio of ``m x'' + c x' + k x = 0``."""
    return (
        math.sqrt(stiffness_n_per_m / mass_kg) / (2.0 * math.pi),
        damping_n_s_per_m / (2.0 * math.sqrt(stiffness_n_per_m * mass_kg)),
    )


@pytest.mark.parametrize("damping_n_s_per_m", [0.0, 100.0, 1500.0, 6000.0, 40000.0])
def test_with_the_body_held_the_wheel_hop_is_the_wheels_own_oscillator(damping_n_s_per_m):
    params = QuarterCarParameters(1.0e10, WHEEL, SPRING, damping_n_s_per_m, TIRE)
    _, wheel = natural_modes(params)
    frequency_hz, ratio = oscillator(SPRING + TIRE, WHEEL, damping_n_s_per_m)
    assert wheel.natural_frequency_hz == pytest.approx(frequency_hz, rel=1e-6)
    assert wheel.damping_ratio == pytest.approx(ratio, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("damping_n_s_per_m", [0.0, 300.0, 1500.0])
def test_with_a_light_wheel_the_body_bounces_on_spring_and_tyre_in_series(damping_n_s_per_m):
    params = QuarterCarParameters(BODY, 1.0e-4, SPRING, damping_n_s_per_m, 1.0e12)
    body, _ = natural_modes(params)
    frequency_hz, ratio = oscillator(SPRING, BODY, damping_n_s_per_m)
    assert body.natural_frequency_hz == pytest.approx(frequency_hz, rel=1e-6)
    assert body.damping_ratio == pytest.approx(ratio, rel=1e-5, abs=1e-9)


def test_more_damping_damps_the_wheel_hop_more_up_to_its_optimum():
    ratios = [
        natural_modes(QuarterCarParameters(BODY, WHEEL, SPRING, c, TIRE))[1].damping_ratio
        for c in (100.0, 500.0, 1500.0)
    ]
    assert ratios == sorted(ratios) and ratios[0] < 0.05 < ratios[-1]
