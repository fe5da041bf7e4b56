"""The full-car plant (7 DOF) against its own modal analysis and the quarter car it reduces to."""

import math

import numpy as np
import pytest

from suspension_regen.blocks import build_road, end_stops, period_s, quarter_car_parameters
from suspension_regen.config import resolve
from suspension_regen.model.full_car import (
    BodyParameters,
    FullCar,
    mass_and_stiffness,
    natural_modes,
)
from suspension_regen.model.quarter_car import QuarterCar, QuarterCarParameters

WHEELBASE_M, TRACK_M = 2.7, 1.5


def corner(config=None):
    return quarter_car_parameters(config if config is not None else resolve(None))


def decoupled_body(corner_mass_kg):
    """The decoupled limit: centre of mass midway, ``I_theta = M a b``, ``I_phi = M t^2 / 4``."""
    mass = 4.0 * corner_mass_kg
    half = WHEELBASE_M / 2.0
    return BodyParameters(
        mass, mass * half * half, mass * TRACK_M**2 / 4.0, WHEELBASE_M, half, TRACK_M
    )


COUPLED = BodyParameters(1200.0, 1800.0, 450.0, WHEELBASE_M, 1.1, TRACK_M, 0.3, 0.35)
"""A car whose modes mix heave, pitch and wheel hop (centre of mass ahead of the middle,
``I_theta`` below ``M a b``)."""


def quarter_car_frequencies_hz(params: QuarterCarParameters):
    """The two undamped natural frequencies of the 2-DOF quarter car, in closed form."""
    mb, mw, ks, _, kt = params.symbols()
    trace = ks / mb + (ks + kt) / mw
    determinant = ks * kt / (mb * mw)
    root = math.sqrt(trace * trace / 4.0 - determinant)
    return [math.sqrt(trace / 2.0 + sign * root) / (2.0 * math.pi) for sign in (-1.0, 1.0)]


def test_the_decoupled_car_has_the_quarter_cars_modes_three_times_and_a_warp_hop():
    """Heave, pitch and roll each ride at the quarter car's body frequency and their wheel hops
    at its wheel frequency; the wheels' warp, which a rigid body cannot follow, hops at
    ``sqrt((k_s + k_t) / m_w)``."""
    params = corner()
    frequencies, _ = natural_modes(decoupled_body(params.body_mass_kg), [params] * 4)
    body_hz, wheel_hz = quarter_car_frequencies_hz(params)
    _, mw, ks, _, kt = params.symbols()
    warp_hz = math.sqrt((ks + kt) / mw) / (2.0 * math.pi)
    expected = sorted([body_hz] * 3 + [wheel_hz] * 3 + [warp_hz])
    assert frequencies == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("mode", [0, 1, 2, 4, 6])
def test_a_free_undamped_car_started_in_a_mode_stays_in_it_at_its_frequency(mode):
    """The plant's exact stepping against the modal analysis of the same car, built separately
    from its energies: from rest in mode ``k``'s shape, the positions are that shape times
    ``cos(2 pi f_k t)``, whatever mixes the mode (heave, pitch, roll, wheel hop)."""
    params = QuarterCarParameters(320.0, 45.0, 22000.0, 0.0, 200000.0)
    corners = [params] * 4
    frequencies, shapes = natural_modes(COUPLED, corners)
    dt = 1e-3
    car = FullCar(COUPLED, corners, [None] * 4, dt, np.zeros(4))
    shape = shapes[:, mode] / np.max(np.abs(shapes[:, mode])) * 1e-3
    car.state[7:] = shape
    omega = 2.0 * math.pi * frequencies[mode]
    worst = 0.0
    for step in range(1, 1501):
        car.advance(np.zeros(4), np.zeros(4), np.zeros(4))
        expected = shape * math.cos(omega * step * dt)
        worst = max(worst, float(np.max(np.abs(car.state[7:] - expected))))
    assert worst < 1e-10 * 1e-3  # a ten-billionth of the mode's amplitude


def test_the_stiffness_is_the_hessian_of_the_springs_energy():
    """``K`` against a finite difference of the potential energy at a random state."""
    params = corner()
    mass, stiffness = mass_and_stiffness(COUPLED, [params] * 4)
    jacobian = COUPLED.corner_jacobian()

    def energy(x):
        travel = jacobian @ x[:3] - x[3:]
        return 0.5 * params.spring_stiffness_n_per_m * travel @ travel + 0.5 * (
            params.tire_stiffness_n_per_m * x[3:] @ x[3:]
        )

    rng = np.random.default_rng(1)
    x = rng.normal(size=7) * 1e-2
    assert energy(x) == pytest.approx(0.5 * x @ stiffness @ x, rel=1e-12)
    assert np.allclose(np.diag(mass)[:3], [1200.0, 1800.0, 450.0])


def test_in_the_decoupled_limit_each_corner_is_the_quarter_car_on_a_rough_road():
    """Same road under the left and right wheels, the rear on the front's track a wheelbase later:
    each corner equals the quarter car with a quarter of the body, through lift-offs and end stops
    (grade D at 60 km/h), ledgers included."""
    overrides = ["road_profile.grade=D", "road_profile.speed_kmh=60"]
    front = resolve(None, [*overrides, "road_profile.wheel=front_left"], 3.0)
    rear = resolve(None, [*overrides, "road_profile.wheel=rear_left"], 3.0)
    params, stops, dt = corner(front), end_stops(front), period_s(front)
    roads = [build_road(front), build_road(rear)]
    heights = np.array([[road.step().height_m for _ in range(3001)] for road in roads])
    car = FullCar(
        decoupled_body(params.body_mass_kg),
        [params] * 4,
        [stops] * 4,
        dt,
        heights[[0, 0, 1, 1], 0],
    )
    quarter = [QuarterCar(params, dt, heights[axle, 0], stops) for axle in (0, 1)]
    worst = 0.0
    for step in range(3000):
        now, ahead = heights[[0, 0, 1, 1], step], heights[[0, 0, 1, 1], step + 1]
        observed = car.observe(now)
        force = 400.0 * math.sin(0.013 * step)
        for axle, plant in enumerate(quarter):
            expected = np.array(plant.observe(heights[axle, step]))
            for side in (0, 1):
                gap = np.abs(observed[2 * axle + side] - expected) / (np.abs(expected) + 1e-3)
                worst = max(worst, float(np.max(gap)))
            plant.advance(heights[axle, step], heights[axle, step + 1], force)
        car.advance(now, ahead, np.full(4, force))
    assert worst < 1e-5
    for axle, plant in enumerate(quarter):
        assert plant.air_time_s > 0.0 and plant.end_stop_time_s > 0.0
        for side in (0, 1):
            index = 2 * axle + side
            assert car.air_time_s[index] == pytest.approx(plant.air_time_s, rel=1e-6)
            assert car.end_stop_time_s[index] == pytest.approx(plant.end_stop_time_s, rel=1e-6)
            assert car.end_stop_j[index] == pytest.approx(plant.end_stop_j, rel=1e-6)


def test_a_pitch_inertia_off_the_decoupled_limit_couples_the_axles():
    """The check above can fail: with ``I_theta`` away from ``M a b`` the front corners no longer
    move as the quarter car."""
    params = corner()
    body = decoupled_body(params.body_mass_kg)
    coupled = BodyParameters(
        body.mass_kg,
        0.7 * body.pitch_inertia_kg_m2,
        body.roll_inertia_kg_m2,
        WHEELBASE_M,
        body.cg_behind_front_axle_m,
        TRACK_M,
    )
    car = FullCar(coupled, [params] * 4, [None] * 4, 1e-3, np.zeros(4))
    quarter = QuarterCar(params, 1e-3, 0.0)
    bump = np.array([0.01, 0.01, 0.0, 0.0])
    gap = 0.0
    for _ in range(500):
        car.advance(bump, bump, np.zeros(4))
        quarter.advance(0.01, 0.01, 0.0)
        gap = max(gap, abs(car.observe(bump)[0, 2] - quarter.observe(0.01).body_position_m))
    assert gap > 1e-4


def test_the_prediction_corrected_with_every_corners_force_is_the_next_state():
    """The full car's pipelined coupling: each corner's state a step ahead under the held forces,
    moved along its sensitivity to each of the four forces by that force's real change, is the
    state the plant then reaches: to rounding over a step that keeps every corner's phase (every
    force moves every corner through the body), and within 1e-6 over a step that changes one
    (a stop met or left, a tyre lifting off or landing: the secant)."""
    config = resolve(None)
    stops = end_stops(config)
    params = corner(config)
    period, steps = 1e-3, 600
    times = np.arange(steps + 1) * period
    phases = np.array([0.0, 0.7, 1.9, 2.6])
    heights = 0.03 * np.sin(2 * np.pi * 11.0 * times[:, None] + phases)
    forces = 2500.0 * np.sign(np.sin(2 * np.pi * 4.0 * times[:-1, None] + phases))
    forces += 300.0 * np.sin(times[:-1, None] * 90.0 + phases)
    plant = FullCar(COUPLED, [params] * 4, [stops] * 4, period, heights[0])
    held = np.zeros(4)
    linear: list[float] = []
    phased: list[float] = []
    for step in range(steps):
        change = forces[step] - held
        probes = np.where(np.abs(change) >= 1.0, change, 1.0)
        prediction, sensitivity = plant.predict(heights[step], heights[step + 1], probes)
        corrected = prediction + np.einsum("ijf,j->if", sensitivity, change)
        phase = (plant.contact.copy(), plant.zone.copy())
        plant.advance(heights[step], heights[step + 1], forces[step])
        actual = plant.observe(heights[step + 1])
        error = float(np.max(np.abs(corrected - actual) / (1e-3 + np.abs(actual))))
        kept = (phase[0] == plant.contact).all() and (phase[1] == plant.zone).all()
        (linear if kept else phased).append(error)
        held = forces[step].copy()
    assert min(plant.air_time_s) > 0.0 and min(plant.end_stop_time_s) > 0.0
    assert len(phased) > 20 and len(linear) > 200
    assert np.max(phased) < 1e-6
    assert np.median(linear) < 1e-12 and np.max(linear) < 1e-9
