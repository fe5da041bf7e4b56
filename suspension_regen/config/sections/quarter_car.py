"""The quarter car: masses, springs and dampers of the plant."""

from __future__ import annotations

from suspension_regen.config.parameter import ParameterSpec

SECTION: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "quarter_car.body_mass_kg",
        320.0,
        "kg",
        "Sprung (body) mass of the corner, m_b.",
        10.0,
        5000.0,
    ),
    ParameterSpec(
        "quarter_car.wheel_mass_kg", 45.0, "kg", "Unsprung (wheel) mass, m_w.", 1.0, 1000.0
    ),
    ParameterSpec(
        "quarter_car.spring_stiffness_n_per_m",
        22000.0,
        "N/m",
        "Suspension spring stiffness, k_s.",
        100.0,
        1.0e6,
    ),
    ParameterSpec(
        "quarter_car.damping_n_s_per_m",
        1500.0,
        "N s/m",
        "Conventional (viscous) damper, c_s.",
        0.0,
        1.0e5,
    ),
    ParameterSpec(
        "quarter_car.tire_stiffness_n_per_m",
        200000.0,
        "N/m",
        "Tyre vertical stiffness, k_t.",
        1000.0,
        1.0e7,
    ),
    ParameterSpec(
        "quarter_car.parasitic_damping_n_s_per_m",
        100.0,
        "N s/m",
        "Viscous damping left in the strut when the linkage and generator replace the damper (every"
        " mode but `passive`).",
        0.0,
        1.0e5,
    ),
)
