"""Inverter drive: the closed-form step against numerical integration, limits, Park transform."""

import cmath
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from suspension_regen.model import inverter

K_E, R, L, R_ON, POLES = 0.2781, 2.0, 0.1082, 0.05, 4


def integrate(start, voltage, emf, reactance, dt):
    """``L dI/dt = E - V - (R + R_on + jX) I`` by a tight Runge-Kutta, with the integrals of I and
    |I|^2.
    """
    impedance = complex(R + R_ON, reactance)

    def rhs(_, y):
        current = complex(y[0], y[1])
        change = (emf - voltage - impedance * current) / L
        return [change.real, change.imag, current.real, abs(current) ** 2]

    solution = solve_ivp(rhs, (0.0, dt), [start.real, start.imag, 0.0, 0.0], rtol=1e-11, atol=1e-13)
    end = solution.y[:, -1]
    return complex(end[0], end[1]), end[2], end[3]


@pytest.mark.parametrize(
    ("start", "target", "speed", "bus"),
    [
        (0.2 + 0.1j, 1.5 + 0.0j, 60.0, 40.0),
        (-0.5 + 0.0j, -2.0 + 0.0j, -120.0, 40.0),
        (1.0 - 0.3j, -1.0 + 0.0j, 250.0, 24.0),
        (0.0j, 0.5 + 0.0j, 0.0, 40.0),
    ],
)
def test_closed_form_step_matches_numerical_integration_and_balances(start, target, speed, bus):
    emf, reactance, dt = K_E * speed, POLES * speed * L, 1e-3
    step = inverter.drive_step(
        start, target, emf, reactance, R, L, R_ON, K_E, inverter.voltage_limit_v(bus), dt
    )
    end, charge_like, square = integrate(start, step.voltage_v, emf, reactance, dt)
    assert step.end_current_a == pytest.approx(end, abs=1e-9)
    assert step.copper_j == pytest.approx(1.5 * R * square, rel=1e-7, abs=1e-12)
    assert step.emf_j == pytest.approx(1.5 * emf * charge_like, rel=1e-7, abs=1e-12)
    assert step.resisting_torque_n_m == pytest.approx(
        1.5 * K_E * charge_like / dt, rel=1e-7, abs=1e-12
    )
    # The bus receives what the terminals deliver: 1.5 Re(V conj(int I dt)), switches inside.
    terminal = (
        1.5
        * (
            step.voltage_v * np.conj(_current_integral(start, step.voltage_v, emf, reactance, dt))
        ).real
    )
    assert step.dc_energy_j == pytest.approx(terminal, rel=1e-7, abs=1e-10)
    assert abs(step.voltage_v) <= inverter.voltage_limit_v(bus) * (1 + 1e-12)


def _current_integral(start, voltage, emf, reactance, dt):
    impedance = complex(R + R_ON, reactance)

    def rhs(_, y):
        current = complex(y[0], y[1])
        change = (emf - voltage - impedance * current) / L
        return [change.real, change.imag, current.real, current.imag]

    solution = solve_ivp(rhs, (0.0, dt), [start.real, start.imag, 0.0, 0.0], rtol=1e-11, atol=1e-13)
    return complex(solution.y[2, -1], solution.y[3, -1])


def test_dead_beat_reaches_the_target_when_the_bus_allows_it():
    step = inverter.drive_step(
        0j,
        0.1 + 0j,
        K_E * 20.0,
        POLES * 20.0 * L,
        R,
        L,
        R_ON,
        K_E,
        inverter.voltage_limit_v(48.0),
        1e-3,
    )
    assert abs(step.voltage_v) < inverter.voltage_limit_v(48.0)
    assert step.end_current_a == pytest.approx(0.1 + 0j, abs=1e-12)


def test_voltage_limit_slows_the_current():
    ample = inverter.drive_step(0j, 3.0 + 0j, 0.0, 0.0, R, L, R_ON, K_E, 1e3, 1e-3)
    starved = inverter.drive_step(
        0j, 3.0 + 0j, 0.0, 0.0, R, L, R_ON, K_E, inverter.voltage_limit_v(12.0), 1e-3
    )
    assert ample.end_current_a.real == pytest.approx(3.0)
    assert abs(starved.voltage_v) == pytest.approx(inverter.voltage_limit_v(12.0))
    expected = (
        inverter.voltage_limit_v(12.0) / (R + R_ON) * (1.0 - math.exp(-(R + R_ON) * 1e-3 / L))
    )
    assert starved.voltage_v == pytest.approx(-inverter.voltage_limit_v(12.0))
    assert starved.end_current_a.real == pytest.approx(expected, rel=1e-9)


def test_motoring_draws_from_the_bus_and_braking_feeds_it():
    speed = 50.0

    def at_speed(current_a: complex):
        emf, reactance = K_E * speed, POLES * speed * L
        limit = inverter.voltage_limit_v(48.0)
        return inverter.drive_step(
            current_a, current_a, emf, reactance, R, L, R_ON, K_E, limit, 1e-3
        )

    brake, motor = at_speed(0.5 + 0j), at_speed(-0.5 + 0j)
    assert brake.dc_energy_j > 0.0 and brake.resisting_torque_n_m > 0.0
    assert motor.dc_energy_j < 0.0 and motor.resisting_torque_n_m < 0.0
    assert motor.switch_j == pytest.approx(R_ON / R * motor.copper_j)


def test_field_weakening_only_where_the_emf_needs_it():
    low = inverter.current_target(
        0.2, K_E, K_E * 20.0, POLES * 20.0 * L, R + R_ON, inverter.voltage_limit_v(48.0), 5.0
    )
    assert low.imag == 0.0 and low.real == pytest.approx(0.2 / (1.5 * K_E))
    speed = 150.0
    emf, reactance, limit = K_E * speed, POLES * speed * L, inverter.voltage_limit_v(48.0)
    assert emf > limit
    high = inverter.current_target(0.0, K_E, emf, reactance, R + R_ON, limit, 5.0)
    assert high.imag < 0.0
    assert abs(emf - complex(R + R_ON, reactance) * high) == pytest.approx(limit, rel=1e-9)
    capped = inverter.current_target(50.0, K_E, 0.0, 0.0, R + R_ON, limit, 5.0)
    assert abs(capped) == pytest.approx(5.0)


def test_park_transform_round_trips_and_keeps_the_magnetic_energy():
    for angle in np.linspace(0.0, 2.0 * math.pi, 7):
        current = 0.8 * cmath.exp(0.7j)
        phases = inverter.phases_from_phasor(current, angle)
        assert sum(phases) == pytest.approx(0.0, abs=1e-12)
        assert sum(p * p for p in phases) == pytest.approx(1.5 * abs(current) ** 2)
        assert inverter.phasor_from_phases(phases, angle) == pytest.approx(current, abs=1e-12)
    # In phase with the EMF e_k = K_e w sin(phi_k), a real phasor is pure torque current.
    phases = inverter.phases_from_phasor(1.0 + 0j, 0.3)
    emfs = [math.sin(0.3 - 2.0 * math.pi * k / 3.0) for k in range(3)]
    assert sum(e * i for e, i in zip(emfs, phases, strict=True)) == pytest.approx(1.5)


def regenerating(start, torque_n_m, speed, bus):
    emf, reactance = K_E * speed, POLES * speed * L
    limit = inverter.voltage_limit_v(bus)
    target = inverter.current_target(torque_n_m, K_E, emf, reactance, R + R_ON, limit, 20.0)
    args = (emf, reactance, R, L, R_ON, K_E, limit, 1.0 / 16000.0)
    return (
        inverter.regenerating_step(start, target, *args),
        inverter.drive_step(start, target, *args),
        target,
    )


def test_a_regenerating_drive_builds_its_current_from_the_machines_own_emf():
    """From no current, the dead-beat step to a braking target below the bus would draw energy
    (the voltage clipped, the inductance charged from the bus); the regenerating step makes the
    largest share of it that does not, more than nothing, so the machine brakes and the current
    grows period by period instead of staying at zero."""
    (step, driven), dead_beat, target = regenerating(0j, 0.0348, 49.0, 46.0)
    assert dead_beat.dc_energy_j < 0.0
    assert driven
    assert step.dc_energy_j >= 0.0
    assert 0.0 < step.end_current_a.real < target.real
    assert step.resisting_torque_n_m > 0.0


def test_the_regenerating_share_is_continuous_in_the_target():
    """Nearby targets give nearby torques (a choice among fixed fractions of the target jumped
    by a factor of two between them, and a drive's results with the exchange's step)."""
    torques = [
        regenerating(0.01j, t, 49.0, 46.0)[0][0].resisting_torque_n_m for t in (0.03, 0.0301)
    ]
    assert torques[1] == pytest.approx(torques[0], rel=0.01)


def test_a_regenerating_drive_takes_the_whole_target_where_that_feeds_the_bus():
    (step, driven), dead_beat, _ = regenerating(0.3 + 0j, 0.12, 150.0, 40.0)
    assert dead_beat.dc_energy_j > 0.0
    assert driven and step == dead_beat
