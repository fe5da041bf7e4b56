"""Linkage-generator block: clutch behaviour, force direction, energy booked."""

import itertools
import math
from collections.abc import Callable

import numpy as np
import pytest

from suspension_regen.blocks import build_linkage_generator
from suspension_regen.config import resolve

RATE_HZ = 1000.0


def drive(clutch, travel_of_t, seconds=2.0, source=(0.0, 50.0), **keys):
    overrides = [
        "active_controller.mode=regen",
        f"linkage_generator.clutch={clutch}",
        f"sim.rate_hz={RATE_HZ}",
    ] + [f"linkage_generator.{k}={v}" for k, v in keys.items()]
    linkage_generator = build_linkage_generator(resolve(None, overrides), strut_mass=math.inf)
    dt = 1.0 / RATE_HZ
    steps = []
    for index in range(int(seconds / dt)):
        travel, rate, accel = travel_of_t(index * dt)
        steps.append((rate, linkage_generator.step(travel, rate, accel, *source)))
    return linkage_generator, steps


def sine(
    amplitude: float = 0.006, frequency: float = 1.5
) -> Callable[[float], tuple[float, float, float]]:
    """Travel, its rate and its acceleration of a sine stroke, as functions of time."""
    w = 2 * math.pi * frequency
    return lambda t: (
        amplitude * math.sin(w * t),
        amplitude * w * math.cos(w * t),
        -amplitude * w * w * math.sin(w * t),
    )


@pytest.mark.parametrize("clutch", ["one_way", "locked", "dual"])
def test_force_only_ever_resists_the_stroke_without_stored_energy(clutch):
    """No rotor inertia and no winding inductance: nothing can push back, the machine only
    brakes.
    """
    motion = sine()
    _, steps = drive(clutch, motion, rotor_inertia_kg_m2=0.0, phase_inductance_h=0.0)
    dt = 1.0 / RATE_HZ
    works = np.array(
        [
            s.force_n * (motion((i + 1) * dt)[0] - motion(i * dt)[0])
            for i, (_, s) in enumerate(steps)
        ]
    )
    assert np.all(works <= 1e-9)
    assert np.min(works) < -1e-3


def test_one_way_acts_on_compression_only_and_the_rotor_coasts_on_extension():
    _, steps = drive("one_way", sine(), rotor_inertia_kg_m2=1e-5)
    extension = [s for rate, s in steps[500:] if rate > 0.05]
    compression = [s for rate, s in steps[500:] if rate < -0.05]
    assert all(s.force_n == 0.0 and not s.engaged for s in extension)
    assert any(s.engaged and s.force_n > 0.0 for s in compression)
    assert all(s.rotor_speed_rad_s >= 0.0 for _, s in steps)
    speeds = [(rate, s.rotor_speed_rad_s) for rate, s in steps[500:]]
    assert all(
        later <= earlier + 1e-12
        for (rate, earlier), (_, later) in itertools.pairwise(speeds)
        if rate > 0.05
    )


def test_one_way_extension_option_mirrors():
    _, steps = drive("one_way", sine(), one_way_engages_on="extension", rotor_inertia_kg_m2=0.0)
    assert all(s.force_n == 0.0 for rate, s in steps if rate < -0.05)
    assert any(s.force_n < 0.0 for rate, s in steps if rate > 0.05)


def test_dual_harvests_both_strokes_more_than_one_way():
    one_way, _ = drive("one_way", sine())
    dual, steps = drive("dual", sine())
    assert dual.ledger.electrical.dc_energy_j > 1.5 * one_way.ledger.electrical.dc_energy_j
    assert any(s.force_n > 0 for rate, s in steps if rate < -0.05) and any(
        s.force_n < 0 for rate, s in steps if rate > 0.05
    )


@pytest.mark.parametrize("clutch", ["one_way", "locked", "dual"])
def test_imposed_stroke_energy_closes(clutch):
    """On the rig (velocity source) the work of the force on the exact imposed stroke equals what
    the block booked.
    """
    motion = sine(0.006, 1.2)
    linkage_generator, steps = drive(clutch, motion, seconds=4.0)
    dt = 1.0 / RATE_HZ
    work = sum(
        -s.force_n * (motion((i + 1) * dt)[0] - motion(i * dt)[0]) for i, (_, s) in enumerate(steps)
    )
    assert linkage_generator.ledger.mechanical_j > 0.0
    assert linkage_generator.ledger.mechanical_j == pytest.approx(work, rel=0.01)


def test_end_stop_holds_the_disc_and_the_linkage_carries_no_force():
    """Beyond an end stop the disc is held: no speed, no torque; the plant's bump stop pushes."""
    _harvester, steps = drive("locked", lambda t: (0.05, 0.0, 0.0), seconds=0.01)
    assert all(s.end_stop for _, s in steps)
    assert all(s.force_n == 0.0 for _, s in steps)
    assert all(s.disc_speed_rad_s == 0.0 for _, s in steps)


def test_a_step_that_reaches_an_end_stop_makes_its_force_only_until_the_stop():
    """A stroke at constant speed that reaches the extension stop 30 % into a step: the linkage's
    force over that step is the moving force weighted by the share of the travel before the stop
    (the plant holds one force over the step, and it must do the work the moving part booked),
    not the whole step's, and the force's exact square integral holds only that part."""
    installation = build_linkage_generator(
        resolve(None, ["active_controller.mode=regen"])
    ).installation
    high = installation.travel_range_m[1]
    dt, rate = 1.0 / RATE_HZ, 0.05
    start = high - 0.3 * rate * dt - 50 * rate * dt
    linkage_generator, steps = drive(
        "locked",
        lambda t: (start + rate * t, rate, 0.0),
        seconds=51 * dt,
        slip_torque_n_m=4.0,
    )
    forces = [s.force_n for _, s in steps]
    moving, crossing = float(np.mean(forces[-6:-1])), forces[-1]
    assert not steps[-1][1].end_stop
    assert moving < 0.0
    assert crossing == pytest.approx(0.3 * moving, rel=0.1)  # the bridge's ripple apart
    stepped = sum(f * f for f in forces) * dt
    part = crossing / 0.3  # the force while moving, 30 % of the step
    assert linkage_generator.ledger.force_square_n2_s == pytest.approx(
        stepped + (part**2 * 0.3 - crossing**2) * dt, rel=1e-6
    )


@pytest.mark.parametrize("clutch", ["one_way", "dual"])
def test_compliant_linkage_twists_by_torque_over_stiffness_and_conserves(clutch):
    """The paper's thin-walled-cylinder model: twist is T / k; the bench's energy still closes."""
    motion = sine(0.006, 1.2)
    rigid, _rigid_steps = drive(clutch, motion, seconds=4.0)
    compliant, steps = drive(clutch, motion, seconds=4.0, torsion_model="thin_walled_cylinder")
    dt = 1.0 / RATE_HZ
    work = sum(
        -s.force_n * (motion((i + 1) * dt)[0] - motion(i * dt)[0]) for i, (_, s) in enumerate(steps)
    )
    assert compliant.ledger.mechanical_j == pytest.approx(work, rel=0.01)
    stiffness = compliant.drivetrain.torsional_stiffness_n_m_per_rad
    assert 500.0 < stiffness < 1000.0
    peak_torque = max(abs(s.disc_torque_n_m) for _, s in steps)
    assert peak_torque / stiffness < 0.01
    assert compliant.ledger.electrical.dc_energy_j == pytest.approx(
        rigid.ledger.electrical.dc_energy_j, rel=0.05
    )
    assert compliant.ledger.clutch_j == 0.0


def motor_drive(command_n, current_limit_a, drive="motor", seconds=2.0):
    """The locked linkage-generator with its inverter on a slow sine stroke, asked for a constant
    force.
    """
    overrides = [
        "active_controller.mode=active_skyhook",
        "linkage_generator.clutch=locked",
        f"linkage_generator.inverter_current_limit_a={current_limit_a}",
    ]
    linkage_generator = build_linkage_generator(resolve(None, overrides), strut_mass=math.inf)
    motion, dt = sine(amplitude=0.002, frequency=0.5), 1.0 / 1000.0
    steps = [
        linkage_generator.step(*motion(i * dt), 40.0, 0.05, command_n, drive)
        for i in range(int(seconds / dt))
    ]
    return linkage_generator, steps


def test_inverter_makes_the_commanded_force_and_draws_to_push():
    _, steps = motor_drive(300.0, 5.0)
    forces = np.array([s.force_n for s in steps[200:]])
    assert np.mean(forces) == pytest.approx(300.0, rel=0.03)
    _, pulling = motor_drive(-300.0, 5.0)
    assert np.mean([s.force_n for s in pulling[200:]]) == pytest.approx(-300.0, rel=0.03)
    assert sum(s.dc_energy_j for s in steps) < 0.0


def test_current_limit_caps_the_force_by_the_kinematics():
    linkage_generator, steps = motor_drive(2000.0, 0.2)
    force = np.array([s.force_n for s in steps[200:]])
    angle = np.array([s.disc_angle_rad for s in steps[200:]])
    per_travel = np.array(
        [linkage_generator.installation.angle_per_travel_rad_per_m(a) for a in angle]
    )
    eta, ratio = (
        linkage_generator.drivetrain.gear_efficiency,
        linkage_generator.drivetrain.gear_ratio,
    )
    ceiling = (
        1.5
        * linkage_generator.generator.params.emf_constant_v_s_per_rad
        * 0.2
        * ratio
        * np.abs(per_travel)
        / eta
    )
    assert np.all(np.abs(force) <= ceiling * 1.01 + 1.0)
    assert np.mean(np.abs(force) / ceiling) > 0.8
    phases = np.abs(np.array([s.phase_currents_a for s in steps]))
    assert np.max(phases) <= 0.2 + 1e-9


def test_regenerating_drive_never_draws_even_when_asked_to_push():
    _, steps = motor_drive(300.0, 5.0, drive="regenerate")
    assert min(s.dc_energy_j for s in steps) >= 0.0
