"""Controllers: laws, semi-active clipping, the energy-aware hysteresis, LQR against the Riccati
solution.
"""

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from suspension_regen.model.controller import Controller, ControllerSettings, lqr_gains
from suspension_regen.model.kinds import Drive
from suspension_regen.model.quarter_car import QuarterCarParameters, QuarterCarState

PLANT = QuarterCarParameters(320.0, 45.0, 22000.0, 100.0, 200000.0)


def state(body_velocity=0.0, wheel_velocity=0.0, travel=0.0, tire=0.0):
    return QuarterCarState(body_velocity, wheel_velocity, 0.0, 0.0, 0.0, 0.0, travel, tire, 0.0)


def random_states(count=200, seed=4):
    rng = np.random.default_rng(seed)
    return [state(*values) for values in rng.normal(0.0, [0.1, 0.3, 0.01, 0.002], size=(count, 4))]


def test_skyhook_and_groundhook_laws():
    settings = ControllerSettings(
        "active_skyhook", skyhook_damping_n_s_per_m=3000.0, passive_damping_n_s_per_m=300.0
    )
    command = Controller(settings, PLANT).step(state(0.1, -0.2), 40.0)
    assert command.force_n == pytest.approx(-3000.0 * 0.1 - 300.0 * 0.3)
    assert command.drive == Drive.MOTOR
    ground = ControllerSettings(
        "semi_groundhook", groundhook_damping_n_s_per_m=1000.0, passive_damping_n_s_per_m=0.0
    )
    assert Controller(ground, PLANT).law_force_n(state(0.0, -0.2)) == pytest.approx(-200.0)


@pytest.mark.parametrize("mode", ["semi_skyhook", "semi_groundhook"])
def test_semi_active_only_ever_brakes_and_only_regenerates(mode):
    controller = Controller(ControllerSettings(mode), PLANT)
    commands = [(s, controller.step(s, 40.0)) for s in random_states()]
    assert all(c.drive == Drive.REGENERATE for _, c in commands)
    assert all(c.force_n * (s.body_velocity_mps - s.wheel_velocity_mps) <= 0.0 for s, c in commands)
    assert sum(c.force_n != 0.0 for _, c in commands) > 50


def test_passive_and_regen_command_nothing():
    for mode in ("passive", "regen"):
        controller = Controller(ControllerSettings(mode), PLANT)
        assert all(controller.step(s, 40.0) == (0.0, Drive.OFF) for s in random_states(20))


def test_force_limit_holds():
    settings = ControllerSettings(
        "active_skyhook", skyhook_damping_n_s_per_m=1e5, force_limit_n=500.0
    )
    assert Controller(settings, PLANT).law_force_n(state(1.0)) == -500.0


def test_energy_aware_spends_only_while_the_capacitor_holds_energy():
    settings = ControllerSettings(
        "energy_aware", spend_above_voltage_v=36.0, harvest_below_voltage_v=30.0
    )
    controller = Controller(settings, PLANT)
    moving = state(0.1, -0.2)
    drives = [
        controller.step(moving, voltage).drive
        for voltage in (33.0, 35.9, 36.0, 33.0, 30.5, 30.0, 33.0, 36.5)
    ]
    assert drives == [
        Drive.REGENERATE,
        Drive.REGENERATE,
        Drive.MOTOR,
        Drive.MOTOR,
        Drive.MOTOR,
        Drive.REGENERATE,
        Drive.REGENERATE,
        Drive.MOTOR,
    ]


def _hamiltonian_riccati(a, b, q, r, n):
    """The stabilising ARE solution from the stable invariant subspace of the Hamiltonian
    (independent of scipy's solver).
    """
    r_inv = 1.0 / r
    a_t = a - r_inv * b @ n.T
    q_t = q - r_inv * n @ n.T
    hamiltonian = np.block([[a_t, -r_inv * b @ b.T], [-q_t, -a_t.T]])
    values, vectors = np.linalg.eig(hamiltonian)
    stable = vectors[:, values.real < 0.0]
    size = a.shape[0]
    return np.real(stable[size:] @ np.linalg.inv(stable[:size]))


def _stationary_cost(design, gains):
    a_closed = design.a - design.b @ gains[None, :]
    road_velocity = np.array([[0.0], [0.0], [0.0], [-1.0]])
    covariance = solve_continuous_lyapunov(a_closed, -road_velocity @ road_velocity.T)
    weight = (
        design.q
        - design.n @ gains[None, :]
        - gains[:, None] @ design.n.T
        + design.r * np.outer(gains, gains)
    )
    return float(np.trace(weight @ covariance))


@pytest.mark.parametrize(
    "weights", [(1.0, 1e3, 1e3, 1e-6), (1.0, 1e2, 1e4, 1e-5), (0.1, 1e4, 1e3, 1e-7)]
)
def test_lqr_gains_are_the_riccati_optimum(weights):
    accel, travel, tire, force = weights
    settings = ControllerSettings(
        "active_lqr",
        lqr_body_accel_weight=accel,
        lqr_travel_weight_per_s4=travel,
        lqr_tire_weight_per_s4=tire,
        lqr_force_weight_per_kg2=force,
    )
    design = lqr_gains(PLANT, settings)
    independent = _hamiltonian_riccati(design.a, design.b, design.q, design.r, design.n)
    assert design.riccati == pytest.approx(
        independent, rel=1e-6, abs=1e-9 * np.abs(independent).max()
    )
    expected = (design.b.T @ independent + design.n.T)[0] / design.r
    assert design.gains == pytest.approx(expected, rel=1e-6)
    assert np.all(np.linalg.eigvals(design.a - design.b @ design.gains[None, :]).real < 0.0)
    best = _stationary_cost(design, design.gains)
    rng = np.random.default_rng(1)
    for _ in range(20):
        perturbed = design.gains * (1.0 + 0.05 * rng.standard_normal(4))
        if np.all(np.linalg.eigvals(design.a - design.b @ perturbed[None, :]).real < 0.0):
            assert _stationary_cost(design, perturbed) >= best * (1.0 - 1e-9)


def test_lqr_law_is_state_feedback():
    settings = ControllerSettings("active_lqr")
    gains = lqr_gains(PLANT, settings).gains
    s = state(0.05, -0.3, 0.004, -0.001)
    expected = -float(gains @ np.array([0.05, -0.3, 0.004, -0.001]))
    assert Controller(settings, PLANT).law_force_n(s) == pytest.approx(
        max(-2000.0, min(2000.0, expected))
    )


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="unknown controller mode 'fuzzy'"):
        Controller(ControllerSettings("fuzzy"), PLANT)
    with pytest.raises(ValueError, match="must not exceed"):
        Controller(
            ControllerSettings(
                "energy_aware", spend_above_voltage_v=10.0, harvest_below_voltage_v=20.0
            ),
            PLANT,
        )


def test_a_digital_controller_holds_its_command_between_samples():
    """At its default 1 kHz on a 4 kHz exchange the command changes every fourth step only, and is
    the law's at the sampled state; at a rate of 0 it follows every step."""
    held = ControllerSettings("active_skyhook")
    every = ControllerSettings("active_skyhook", sample_rate_hz=0.0)
    sampled, continuous = Controller(held, PLANT, 1.0 / 4000.0), Controller(every, PLANT, 0.00025)
    states = random_states(12)
    forces = [sampled.step(s, 40.0).force_n for s in states]
    laws = [continuous.step(s, 40.0).force_n for s in states]
    assert forces == [laws[4 * (index // 4)] for index in range(12)]
    assert len(set(laws)) == 12


@pytest.mark.parametrize("mode", ["active_skyhook", "semi_groundhook", "active_lqr"])
def test_the_command_law_is_the_laws_gradient_and_carries_it_over_a_step(mode):
    """``Controller.law`` gives the law's force before its limit and gate, and its gradient: a
    command moved along it to another state is the command the controller gives there."""
    from suspension_regen.model.controller import corrected_command, law_inputs

    settings = ControllerSettings(mode, force_limit_n=4000.0)
    for before, after in zip(random_states(60, 1), random_states(60, 2), strict=True):
        controller = Controller(settings, PLANT)
        controller.step(before, 40.0)
        law, gradient = controller.law(before)
        assert law == pytest.approx(
            float(np.dot(gradient, law_inputs(before))), rel=1e-12, abs=1e-9
        )
        if abs(law) < 4000.0:
            assert controller.law_force_n(before) == pytest.approx(law, rel=1e-12, abs=1e-9)
        there = Controller(settings, PLANT).step(after, 40.0)
        change = np.subtract(law_inputs(after), law_inputs(before))
        moved = corrected_command(
            4000.0,
            law,
            Drive(there.drive).code,
            np.array(gradient),
            change,
            after.body_velocity_mps - after.wheel_velocity_mps,
        )
        assert moved == pytest.approx(there.force_n, rel=1e-9, abs=1e-6)


def test_a_held_command_has_no_gradient_and_is_applied_as_it_is():
    from suspension_regen.model.controller import corrected_command

    settings = ControllerSettings("active_skyhook", sample_rate_hz=250.0)
    controller = Controller(settings, PLANT, exchange_period_s=1e-3)
    first = controller.step(state(0.1), 40.0)
    held = controller.step(state(0.3), 40.0)
    assert held.force_n == first.force_n
    law, gradient = controller.law(state(0.3))
    assert law == held.force_n and not any(gradient)
    moved = corrected_command(1e4, law, Drive(held.drive).code, np.array(gradient), np.ones(4), 1.0)
    assert moved == law
