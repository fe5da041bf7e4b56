"""Quarter car: exact zero-order-hold stepping, equilibrium, actuator work."""

import itertools

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import cont2discrete

from suspension_regen.model.quarter_car import (
    EndStops,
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


def _event(function, direction):
    function.terminal, function.direction = True, direction
    return function


def _piecewise_reference(params, period_s, heights, forces, stops=None):
    """The unilateral plant, bump stops included, integrated by an adaptive solver with every
    lift-off, touchdown and arrival at or departure from a stop located by the solver: the
    reference for the exact stepping. A fifth state integrates the stops' damping heat.

    Returns the states at the step ends, the time in the air, the time against a stop, and the
    energy the stops took (elastic energy at the end plus heat).
    """
    mb, mw, ks, cs, kt = params.symbols()
    static = params.static_tire_load_n
    low, high = (stops.compression_travel_m, stops.extension_travel_m) if stops else (-1, 1)
    ke, ce = (stops.stiffness_n_per_m, stops.damping_n_s_per_m) if stops else (0.0, 0.0)
    state = np.array([0.0, 0.0, heights[0], heights[0], 0.0])
    contact, zone, air_time, stop_time, states = True, 0, 0.0, 0.0, [state[:4]]
    for step in range(len(forces)):
        h0, h1, force = heights[step], heights[step + 1], forces[step]
        slope = (h1 - h0) / period_s

        def road(t, h0=h0, slope=slope):
            return h0 + slope * t

        t, end = 0.0, period_s
        while t < end:

            def rates(time, x, contact=contact, zone=zone, force=force):
                vb, vw, xb, xw, _ = x
                suspension = ks * (xb - xw) + cs * (vb - vw)
                edge = high if zone == 1 else low
                stop = -ke * (xb - xw - edge) - ce * (vb - vw) if zone else 0.0
                tire = kt * (road(time) - xw) if contact else -static
                return [
                    (-suspension + force + stop) / mb,
                    (suspension + tire - force - stop) / mw,
                    vb,
                    vw,
                    ce * (vb - vw) ** 2 if zone else 0.0,
                ]

            events = [
                _event(lambda time, x: static + kt * (road(time) - x[3]), -1.0 if contact else 1.0)
            ]
            if zone == 0:
                events += [
                    _event(lambda time, x: x[2] - x[3] - high, 1.0),
                    _event(lambda time, x: x[2] - x[3] - low, -1.0),
                ]
            else:
                edge = high if zone == 1 else low
                events.append(_event(lambda time, x, edge=edge: x[2] - x[3] - edge, -float(zone)))
            solution = solve_ivp(
                rates, (t, end), state, method="DOP853", rtol=1e-12, atol=1e-14, events=events
            )
            reached = solution.t[-1]
            air_time += 0.0 if contact else reached - t
            stop_time += reached - t if zone else 0.0
            state, t = solution.y[:, -1], reached
            if solution.status == 1:
                fired = next(i for i, times in enumerate(solution.t_events) if len(times))
                if fired == 0:
                    contact = not contact
                elif zone == 0:
                    zone = 1 if fired == 1 else -1
                else:
                    zone = 0
        states.append(state[:4])
    travel = state[2] - state[3]
    beyond = travel - high if travel > high else travel - low if travel < low else 0.0
    return np.array(states), air_time, stop_time, 0.5 * ke * beyond**2 + state[4]


def test_the_tyre_never_pulls_and_flight_is_exact():
    """A wheel-hop sine throws the wheel into the air; each step, lift-off and touchdown
    located inside it, agrees with an adaptive integration of the unilateral plant."""
    period_s, frequency_hz, amplitude_m = 1e-3, 11.0, 0.012
    steps = 400
    times = np.arange(steps + 1) * period_s
    heights = amplitude_m * np.sin(2 * np.pi * frequency_hz * times)
    forces = np.zeros(steps)
    plant = QuarterCar(CAR, period_s, heights[0])
    states = [np.array(plant.positions_and_velocities)]
    loads = []
    for step in range(steps):
        loads.append(plant.observe(heights[step]).dynamic_tire_load_n)
        plant.advance(heights[step], heights[step + 1], forces[step])
        states.append(np.array(plant.positions_and_velocities))
    reference, air_time, _, _ = _piecewise_reference(CAR, period_s, heights, forces)
    assert air_time > 0.02
    assert plant.air_time_s == pytest.approx(air_time, abs=1e-9)
    scale = np.max(np.abs(reference), axis=0)
    assert np.max(np.abs(np.array(states) - reference) / scale) < 1e-8
    assert min(loads) >= -CAR.static_tire_load_n * (1 + 1e-12)


def test_a_road_that_keeps_the_tyre_on_gives_the_linear_plant():
    """No lift-off, no change: every step equals the linear plant's exact step, to rounding."""
    period_s, steps = 1e-3, 2000
    rng = np.random.default_rng(4)
    heights = np.cumsum(rng.normal(0.0, 2e-5, steps + 1))
    forces = rng.normal(0.0, 200.0, steps)
    a, b = continuous_matrices(CAR)
    ramp = np.zeros((5, 5))
    ramp[:4, :4], ramp[:4, 4] = a, b[:, 0]
    inputs = np.zeros((5, 2))
    inputs[4, 0], inputs[:4, 1] = 1.0, b[:, 1]
    ad, bd = zero_order_hold(ramp, inputs, period_s)
    plant = QuarterCar(CAR, period_s, heights[0])
    linear = np.array([0.0, 0.0, heights[0], heights[0]])
    for step in range(steps):
        plant.observe(heights[step])
        plant.advance(heights[step], heights[step + 1], forces[step])
        h0, h1 = heights[step], heights[step + 1]
        slope = (h1 - h0) / period_s
        linear = ad[:4, :4] @ linear + ad[:4, 4] * h0 + bd[:4, 0] * slope + bd[:4, 1] * forces[step]
        assert np.allclose(plant.positions_and_velocities, linear, rtol=1e-12, atol=1e-15)
    assert plant.air_time_s == 0.0 and plant.in_contact


STOPS = EndStops(-0.015, 0.012, 2e5, 2000.0)


def test_bump_stops_and_flight_together_are_exact():
    """A held force that throws the travel against both stops while a wheel-hop road lifts the
    wheel off: states, time in the air, time against a stop and the stops' energy (elastic and
    damped) agree with an adaptive integration that locates every change of phase."""
    car = QuarterCarParameters(320.0, 45.0, 22000.0, 100.0, 200000.0)
    period_s, steps = 1e-3, 600
    times = np.arange(steps + 1) * period_s
    heights = 0.004 * np.sin(2 * np.pi * 11.0 * times)
    forces = 2500.0 * np.sign(np.sin(2 * np.pi * 4.0 * times[:-1]))
    plant = QuarterCar(car, period_s, heights[0], STOPS)
    states = [np.array(plant.positions_and_velocities)]
    for step in range(steps):
        plant.observe(heights[step])
        plant.advance(heights[step], heights[step + 1], forces[step])
        states.append(np.array(plant.positions_and_velocities))
    reference, air_time, stop_time, stop_energy = _piecewise_reference(
        car, period_s, heights, forces, STOPS
    )
    assert air_time > 0.05 and stop_time > 0.1
    scale = np.max(np.abs(reference), axis=0)
    assert np.max(np.abs(np.array(states) - reference) / scale) < 1e-8
    assert plant.air_time_s == pytest.approx(air_time, abs=1e-9)
    assert plant.end_stop_time_s == pytest.approx(stop_time, abs=1e-9)
    assert plant.end_stop_j == pytest.approx(stop_energy, rel=1e-8)


def test_the_plant_conserves_energy_through_the_stops():
    """On a flat road, the actuator's work less what the stops took is the change of the plant's
    kinetic and elastic energy (the tyre's potential that of a spring that lets go at the static
    deflection): the stops' energy is what they really took, in contact and in flight."""
    car = QuarterCarParameters(320.0, 45.0, 22000.0, 0.0, 200000.0)
    plant = QuarterCar(car, 1e-3, 0.0, STOPS)
    work = 0.0
    for step in range(800):
        plant.observe(0.0)
        work += plant.advance(0.0, 0.0, 3000.0 * np.sign(np.sin(2 * np.pi * 3.0 * step * 1e-3)))
    vb, vw, xb, xw = plant.positions_and_velocities
    mb, mw, ks, _, kt = car.symbols()
    static = car.static_tire_load_n
    lift = static / kt
    tire = 0.5 * kt * xw**2 if xw < lift else static * xw - 0.5 * static * lift
    mechanical = 0.5 * (mb * vb**2 + mw * vw**2 + ks * (xb - xw) ** 2) + tire
    assert plant.end_stop_time_s > 0.1 and plant.air_time_s > 0.1
    assert work - plant.end_stop_j == pytest.approx(mechanical, rel=1e-9)


def test_the_prediction_corrected_with_the_real_force_is_the_next_state():
    """The pipelined exchange's coupling: the state one step ahead under the held force, moved
    along its sensitivity by the real force's difference, is the state the plant then reaches:
    to rounding wherever it stays in one phase, and within 1e-8 through the stops and the flight
    (where it is the secant over the probe, exact where the real change equals the probe)."""
    car = QuarterCarParameters(320.0, 45.0, 22000.0, 100.0, 200000.0)
    period_s, steps = 1e-3, 600
    times = np.arange(steps + 1) * period_s
    heights = 0.004 * np.sin(2 * np.pi * 11.0 * times)
    steady = 2500.0 * np.sign(np.sin(2 * np.pi * 4.0 * times[:-1]))
    forces = steady + 300.0 * np.sin(times[:-1] * 90.0)
    plant = QuarterCar(car, period_s, heights[0], STOPS)
    linear: list[float] = []
    phased: list[float] = []
    held = 0.0
    for step in range(steps):
        plant.observe(heights[step])
        for probe in (1.0, forces[step] - held):
            if abs(probe) < 1.0:
                continue
            prediction, sensitivity = plant.predict(heights[step], heights[step + 1], probe)
            corrected = np.array(prediction) + np.array(sensitivity) * (forces[step] - held)
            ahead = QuarterCar(car, period_s, heights[0], STOPS)
            ahead.state[:] = plant.state
            ahead.advance(heights[step], heights[step + 1], forces[step])
            actual = np.array(ahead.observe(heights[step + 1]))
            error = np.max(np.abs(corrected - actual) / (1e-3 + np.abs(actual)))
            (linear if probe == 1.0 else phased).append(error)
        plant.advance(heights[step], heights[step + 1], forces[step])
        held = forces[step]
    assert plant.air_time_s > 0.05 and plant.end_stop_time_s > 0.05
    assert np.max(phased) < 1e-8 and np.max(linear) < 1e-8
    assert np.median(linear) < 1e-12
