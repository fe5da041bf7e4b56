"""The linkage, gear, clutch, rotor, generator and inverter: the harvester's drive line."""

from __future__ import annotations

from suspension_regen.config.parameter import ParameterSpec
from suspension_regen.model.kinds import (
    Clutch,
    ElectricalModel,
    EmfShape,
    Stroke,
    TorsionModel,
)

SECTION: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "linkage_generator.rod_length_m",
        0.14,
        "m",
        "Rod length l of the three-bar linkage.",
        0.01,
        2.0,
    ),
    ParameterSpec(
        "linkage_generator.anchor_radius_m",
        0.035,
        "m",
        "Radius r of the rod anchors on disc and platform (below half the rod length).",
        0.001,
        1.0,
    ),
    ParameterSpec(
        "linkage_generator.rod_diameter_m",
        0.005,
        "m",
        "Rod diameter D; bounds the disc angle by rod interference.",
        0.0,
        0.1,
    ),
    ParameterSpec(
        "linkage_generator.operating_angle_deg",
        90.0,
        "deg",
        "Disc angle at static equilibrium (pre-rotation away from the dead points).",
        1.0,
        179.0,
    ),
    ParameterSpec(
        "linkage_generator.min_angle_deg",
        30.0,
        "deg",
        "End stop toward the upper dead point (full extension).",
        0.1,
        178.0,
    ),
    ParameterSpec(
        "linkage_generator.max_angle_deg",
        150.0,
        "deg",
        "End stop toward the lower dead point (full compression); at most the rod-interference"
        " angle.",
        1.0,
        179.9,
    ),
    ParameterSpec(
        "linkage_generator.end_stop_stiffness_n_per_m",
        200000.0,
        "N/m",
        "Bump-stop stiffness, at the wheel, beyond the linkage's end stops.",
        0.0,
        1.0e8,
    ),
    ParameterSpec(
        "linkage_generator.end_stop_damping_n_s_per_m",
        2000.0,
        "N s/m",
        "Bump-stop damping while a stop is pressed.",
        0.0,
        1.0e6,
    ),
    ParameterSpec(
        "linkage_generator.stroke_ratio",
        0.3,
        "",
        "Linkage platform travel per unit of suspension travel (installation lever).",
        0.01,
        10.0,
    ),
    ParameterSpec(
        "linkage_generator.torsion_model",
        TorsionModel.RIGID.value,
        "",
        "`rigid` linkage, or the paper's torsionally compliant `thin_walled_cylinder` (section"
        " 4.1).",
        choices=tuple(TorsionModel),
    ),
    ParameterSpec(
        "linkage_generator.torsion_outer_diameter_m",
        0.0108,
        "m",
        "Outer diameter D of the imaginary thin-walled cylinder (twice the contact-circle radius"
        " plus the rod diameter).",
        0.0001,
        1.0,
    ),
    ParameterSpec(
        "linkage_generator.torsion_inner_diameter_m",
        0.0008,
        "m",
        "Inner diameter d of the imaginary cylinder (the circle the three rods touch).",
        0.0,
        1.0,
    ),
    ParameterSpec(
        "linkage_generator.youngs_modulus_pa",
        210.0e9,
        "Pa",
        "Young's modulus E of the rods (steel: 210 GPa).",
        1.0e6,
        1.0e13,
    ),
    ParameterSpec(
        "linkage_generator.poisson_ratio", 0.3, "", "Poisson's ratio of the rods.", 0.0, 0.5
    ),
    ParameterSpec(
        "linkage_generator.gear_ratio",
        20.0,
        "",
        "Speed-up of the gear stage inside the generator, rotor speed per disc speed.",
        1.0,
        1000.0,
    ),
    ParameterSpec(
        "linkage_generator.gear_efficiency",
        0.9,
        "",
        "Efficiency of linkage and gear, eta (both directions of power flow).",
        0.1,
        1.0,
    ),
    ParameterSpec(
        "linkage_generator.clutch",
        Clutch.LOCKED.value,
        "",
        "Disc-to-rotor coupling: `one_way` bearing (the paper's), `locked` (both ways), `dual`"
        " (full-wave motion rectifier).",
        choices=tuple(Clutch),
    ),
    ParameterSpec(
        "linkage_generator.one_way_engages_on",
        Stroke.COMPRESSION.value,
        "",
        "Stroke on which a `one_way` clutch drives the rotor.",
        choices=tuple(Stroke),
    ),
    ParameterSpec(
        "linkage_generator.rotor_inertia_kg_m2", 1.0e-5, "kg m^2", "Rotor inertia, J.", 0.0, 1.0
    ),
    ParameterSpec(
        "linkage_generator.slip_torque_n_m",
        4.0,
        "N m",
        "Torque limiter between gear and rotor (rotor side): the most torque that brings the"
        " rotor to the gear's speed when a clutch engages or the disc stops at an end stop; it"
        " slips beyond (the default is about twice the inverter's peak machine torque). 0: none,"
        " a rigid coupling, whose plastic impact within one step makes results depend on"
        " sim.rate_hz.",
        0.0,
        1000.0,
    ),
    ParameterSpec(
        "linkage_generator.bearing_friction_n_m",
        0.002,
        "N m",
        "Coulomb friction torque of the rotor bearings.",
        0.0,
        10.0,
    ),
    ParameterSpec(
        "linkage_generator.viscous_friction_n_m_s_per_rad",
        1.0e-6,
        "N m s/rad",
        "Viscous friction of the rotor.",
        0.0,
        1.0,
    ),
    ParameterSpec("linkage_generator.pole_pairs", 4, "", "Pole pairs p of the PM machine.", 1, 64),
    ParameterSpec(
        "linkage_generator.emf_constant_v_s_per_rad",
        0.2781,
        "V s/rad",
        "Phase peak EMF per rotor rad/s, K_e.",
        0.0001,
        100.0,
    ),
    ParameterSpec(
        "linkage_generator.phase_resistance_ohm",
        2.0,
        "ohm",
        "Phase winding resistance, R.",
        0.001,
        1.0e4,
    ),
    ParameterSpec(
        "linkage_generator.phase_inductance_h",
        0.1082,
        "H",
        "Effective phase inductance L - M.",
        0.0,
        10.0,
    ),
    ParameterSpec(
        "linkage_generator.emf_shape",
        EmfShape.SINUSOIDAL.value,
        "",
        "Back-EMF waveform.",
        choices=tuple(EmfShape),
    ),
    ParameterSpec(
        "linkage_generator.diode_forward_drop_v",
        0.7,
        "V",
        "Forward drop V_F of each bridge diode.",
        0.0,
        5.0,
    ),
    ParameterSpec(
        "linkage_generator.electrical_model",
        ElectricalModel.PHASE_RESOLVED.value,
        "",
        "`phase_resolved` phases and diodes in sub-steps, or the averaged `mean_value` bridge.",
        choices=tuple(ElectricalModel),
    ),
    ParameterSpec(
        "linkage_generator.firing_angle_deg",
        0.0,
        "deg",
        "Thyristor firing angle of the `mean_value` bridge (0 is a diode bridge).",
        0.0,
        120.0,
    ),
    ParameterSpec(
        "linkage_generator.substeps_per_electrical_period",
        24,
        "",
        "Sub-steps per electrical period of the `phase_resolved` model.",
        4,
        10000,
    ),
    ParameterSpec(
        "linkage_generator.inverter_switch_resistance_ohm",
        0.05,
        "ohm",
        "On-resistance of the inverter switch in each phase (inverter modes: every `semi_*`,"
        " `active_*` and `energy_aware`).",
        0.0,
        100.0,
    ),
    ParameterSpec(
        "linkage_generator.inverter_current_limit_a",
        5.0,
        "A",
        "Peak phase current the machine and inverter allow.",
        0.001,
        1000.0,
    ),
    ParameterSpec(
        "linkage_generator.inverter_min_bus_voltage_v",
        5.0,
        "V",
        "Bus voltage below which the inverter's gates are off and it is a plain diode bridge.",
        0.0,
        1000.0,
    ),
    ParameterSpec(
        "linkage_generator.inverter_inertia_compensation",
        1.0,
        "",
        "Share of the rotor's inertial torque the inverter supplies, so the suspension does not"
        " feel the rotor's reflected mass.",
        0.0,
        1.0,
    ),
    ParameterSpec(
        "linkage_generator.inverter_current_loop_rate_hz",
        16000.0,
        "Hz",
        "Rate of the inverter's digital current loop (one voltage per period, its own clock):"
        " a whole number of periods per exchange step, at least one (with an inverter mode,"
        " sim.rate_hz may not exceed it).",
        100.0,
        1000000.0,
    ),
)
