"""Three-bar hyperboloid linkage: the paper's stroke, inverse, velocity ratio, interference, virtual
work.
"""

import math

import numpy as np
import pytest

from suspension_regen.model.linkage import (
    LinkageGeometry,
    LinkageInstallation,
    force_from_torque_n,
    hollow_shaft_torsional_stiffness_n_m_per_rad,
)

PROTOTYPE = LinkageGeometry(rod_length_m=0.140, anchor_radius_m=0.035, rod_diameter_m=0.005)


def test_prototype_drop_at_half_turn_is_the_papers_18_76_mm():
    assert PROTOTYPE.drop_m(math.pi) * 1000 == pytest.approx(18.76, abs=0.005)
    assert PROTOTYPE.stroke_m(with_rod_diameter=False) * 1000 == pytest.approx(18.76, abs=0.005)


def test_drop_has_period_two_pi_and_rises_then_falls():
    angles = np.linspace(0.0, 4.0 * math.pi, 401)
    drops = np.array([PROTOTYPE.drop_m(a) for a in angles])
    assert np.allclose(drops[:201], drops[200:], atol=1e-12)
    assert drops[0] == pytest.approx(0.0, abs=1e-15)
    assert np.argmax(drops[:201]) == 100  # alpha = pi


def test_general_anchor_formula_matches_the_closed_form():
    """h = sqrt(l^2 - a^2 - b^2) with the paper's a, b (Eq. 31) for A1 straight below B1."""
    rod, r = 0.140, 0.035
    for alpha in np.linspace(0.1, 3.0, 7):
        x_a, y_a, x_b, y_b = r, 0.0, r, 0.0
        a = x_a * math.cos(alpha) - y_a * math.sin(alpha) - x_b
        b = y_a * math.cos(alpha) + x_a * math.sin(alpha) - y_b
        assert math.sqrt(rod * rod - a * a - b * b) == pytest.approx(
            PROTOTYPE.height_m(alpha), rel=1e-12
        )


def test_inverse_and_velocity_ratio_and_curvature():
    for alpha in np.linspace(0.2, 3.0, 9):
        height = PROTOTYPE.height_m(alpha)
        assert PROTOTYPE.angle_rad(height) == pytest.approx(alpha, rel=1e-9)
        dh = 1e-7
        numeric = (PROTOTYPE.angle_rad(height + dh) - PROTOTYPE.angle_rad(height - dh)) / (2 * dh)
        assert PROTOTYPE.angle_per_height_rad_per_m(alpha) == pytest.approx(numeric, rel=1e-5)
        dh = 1e-5
        second = (
            PROTOTYPE.angle_rad(height + dh) - 2 * alpha + PROTOTYPE.angle_rad(height - dh)
        ) / dh**2
        assert PROTOTYPE.angle_curvature_rad_per_m2(alpha) == pytest.approx(second, rel=5e-3)
    with pytest.raises(ValueError, match="outside the linkage's reach"):
        PROTOTYPE.angle_rad(0.2)


def test_rod_interference_bounds_the_angle_below_pi():
    limit = PROTOTYPE.interference_angle_rad()
    waist = 0.035 * math.cos(limit / 2)
    assert waist == pytest.approx(0.005 / math.sqrt(3), rel=1e-12)
    assert limit < math.pi
    assert PROTOTYPE.stroke_m(True) < PROTOTYPE.stroke_m(False)
    thin = LinkageGeometry(0.140, 0.035, 0.0)
    assert thin.interference_angle_rad() == pytest.approx(math.pi)


def test_virtual_work_relates_force_and_torque():
    alpha, torque = 1.3, 2.0
    ratio = PROTOTYPE.angle_per_height_rad_per_m(alpha)
    force = force_from_torque_n(torque, ratio)
    dh = 1e-8
    d_alpha = PROTOTYPE.angle_rad(PROTOTYPE.height_m(alpha) + dh) - alpha
    assert force * dh == pytest.approx(torque * d_alpha, rel=1e-5)


def test_torsional_stiffness_of_the_imaginary_cylinder():
    stiffness = hollow_shaft_torsional_stiffness_n_m_per_rad(210e9, 0.3, 0.010, 0.002, 0.140)
    shear = 210e9 / 2.6
    polar = math.pi * 0.010**4 * (1 - 0.2**4) / 32
    assert stiffness == pytest.approx(shear * polar / 0.140, rel=1e-12)


def test_installation_maps_travel_and_holds_at_end_stops():
    inst = LinkageInstallation(
        PROTOTYPE, math.radians(90), 0.5, math.radians(30), math.radians(150)
    )
    low, high = inst.travel_range_m
    assert low < 0.0 < high
    rest_angle, rest_stopped = inst.disc_angle_rad(0.0)
    assert rest_angle == pytest.approx(math.radians(90))
    assert not rest_stopped
    angle, stopped = inst.disc_angle_rad(0.5 * high)
    assert angle < math.radians(90) and not stopped
    assert inst.disc_angle_rad(high + 0.001) == (math.radians(30), True)
    assert inst.disc_angle_rad(low - 0.001) == (math.radians(150), True)
    with pytest.raises(ValueError, match="angles must satisfy"):
        LinkageInstallation(PROTOTYPE, math.radians(160), 0.5, math.radians(30), math.radians(150))
