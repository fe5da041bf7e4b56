"""Quarter car: exact zero-order-hold stepping, equilibrium, actuator work."""

import itertools

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import cont2discrete

from suspension_regen.model.quarter_car import (
    QuarterCar,
    QuarterCarParameters,
    continuous_matrices,
    zero_order_hold,
)

CAR = QuarterCarParameters(320.0, 45.0, 22000.0, 1500.0, 200000.0)


def test_zero_order_hold_matches_scipy():
    a, b = continuous_matrices(CAR)
    ad, bd = zero_order_hold(a, b, 0.002)
    ad_ref, bd_ref, *_ = cont2discrete((a, b, np.eye(4), np.zeros((4, 2))), 0.002, method="zoh")
    assert np.allclose(ad, ad_ref, rtol=1e-12, atol=1e-14)
    assert np.allclose(bd, bd_ref, rtol=1e-12, atol=1e-14)


def test_stepping_is_exact_for_held_inputs():
    """With road and force held, 200 steps equal a tight ODE integration of the continuous plant."""
    car = QuarterCar(CAR, 0.005)
    road, force = 0.02, 300.0
    for _ in range(200):
        car.advance(road, road, force)
    final = car.observe(road)
    a, b = continuous_matrices(CAR)
    u = np.array([road, force])
    reference = solve_ivp(
        lambda t, x: a @ x + b @ u, (0.0, 1.0), np.zeros(4), rtol=1e-11, atol=1e-14
    ).y[:, -1]
    got = np.array(
        [
            final.body_velocity_mps,
            final.wheel_velocity_mps,
            final.body_position_m,
            final.wheel_position_m,
        ]
    )
    assert np.allclose(got, reference, rtol=1e-7, atol=1e-11)


def test_rest_on_the_initial_road_height_is_equilibrium():
    car = QuarterCar(CAR, 0.001, initial_road_height_m=0.015)
    for _ in range(1000):
        car.advance(0.015, 0.015, 0.0)
    state = car.observe(0.015)
    assert state.body_position_m == pytest.approx(0.015, abs=1e-12)
    assert state.body_velocity_mps == pytest.approx(0.0, abs=1e-12)
    assert state.dynamic_tire_load_n == pytest.approx(0.0, abs=1e-6)
    assert state.body_accel_mps2 == pytest.approx(0.0, abs=1e-9)


def test_force_sign_and_static_deflection():
    """A constant upward force on the body settles at travel F / k_s and leaves the tyre load
    unchanged.
    """
    car = QuarterCar(CAR, 0.002)
    for _ in range(10_000):
        car.advance(0.0, 0.0, 440.0)
    state = car.observe(0.0)
    assert state.suspension_travel_m == pytest.approx(
        440.0 / CAR.spring_stiffness_n_per_m, rel=1e-6
    )
    assert state.dynamic_tire_load_n == pytest.approx(0.0, abs=1e-6)


def test_actuator_work_is_force_times_travel_change():
    car = QuarterCar(CAR, 0.001)
    rng = np.random.default_rng(0)
    travel = [car.observe(0.0).suspension_travel_m]
    work = 0.0
    forces = rng.normal(0.0, 200.0, 500)
    for force in forces:
        work += car.advance(0.0, 0.0, float(force))
        travel.append(car.observe(0.0).suspension_travel_m)
    assert work == pytest.approx(float(np.sum(forces * np.diff(travel))), rel=1e-12)


def test_accelerations_are_consistent_with_velocities():
    """Reported accelerations integrate (trapezoid) to the velocity change between steps."""
    car = QuarterCar(CAR, 0.0005)
    t = np.arange(4001) * 0.0005
    road = 0.01 * np.sin(2 * np.pi * 3.0 * t)
    states = []
    for height, upcoming in itertools.pairwise(road):
        states.append(car.observe(float(height)))
        car.advance(float(height), float(upcoming), 0.0)
    vb = np.array([s.body_velocity_mps for s in states])
    ab = np.array([s.body_accel_mps2 for s in states])
    assert np.allclose(
        np.diff(vb), 0.5 * (ab[1:] + ab[:-1]) * 0.0005, atol=1e-6 * np.max(np.abs(vb))
    )
