"""Run configuration: the parameter schema, ROS params files and validation.

One schema serves the offline runner, the CLI and (later) the ROS nodes. A config
file is a ROS 2 params file::

    /**:
      ros__parameters:
        sim:
          rate_hz: 1000.0
    road_profile:
      ros__parameters:
        grade: B

Keys are flat and dotted: ``sim.rate_hz`` applies to every node (the ``/**``
section), ``road_profile.grade`` is parameter ``grade`` of node ``road_profile``.
Types are as strict as ROS's: ``250`` is an integer and is refused where a double
is declared (write ``250.0``).
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import yaml

from suspension_regen.errors import ConfigError
from suspension_regen.model.iso8608 import GRADES
from suspension_regen.model.kinds import (
    CORNERS,
    ENERGY_AWARE_LAWS,
    INVERTER_MODES,
    MODES,
    MOTORING_MODES,
    TRACK_WIDTH_RANGE_M,
    WHEELBASE_RANGE_M,
    Clutch,
    ControlLaw,
    ControllerMode,
    ElectricalModel,
    EmfShape,
    RoadProfile,
    Stroke,
    TorsionModel,
)

NODE_NAMES = (
    "road_profile",
    "quarter_car",
    "linkage_generator",
    "rectifier_supercap",
    "active_controller",
)
GLOBAL_SECTION = "/**"
GLOBAL_PREFIXES = ("sim",)

Value = bool | int | float | str | list[str] | list[float]


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: type, default, unit, allowed values and meaning."""

    key: str
    default: Value
    unit: str
    description: str
    minimum: float | None = None
    maximum: float | None = None
    minimum_exclusive: bool = False
    choices: tuple[str, ...] | None = None

    @property
    def node(self) -> str:
        """The node owning the key, or ``/**`` for keys every node shares."""
        head = self.key.split(".", 1)[0]
        return head if head in NODE_NAMES else GLOBAL_SECTION

    @property
    def name(self) -> str:
        """The ROS parameter name inside its node."""
        return self.key if self.node == GLOBAL_SECTION else self.key.split(".", 1)[1]

    @property
    def kind(self) -> type:
        """Python type of the value (for lists, of each element)."""
        value = self.default[0] if isinstance(self.default, list) else self.default
        return type(value)

    @property
    def is_list(self) -> bool:
        """Whether the value is an array parameter."""
        return isinstance(self.default, list)

    def _shown(self, bound: float) -> str:
        return str(int(bound)) if self.kind is int else f"{bound:g}"

    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        if self.choices is not None:
            return "one of " + ", ".join(self.choices)
        kind = {float: "float", int: "integer", str: "string", bool: "boolean"}[self.kind]
        article = "an" if kind == "integer" else "a"
        if self.minimum is None and self.maximum is None:
            bounds = ""
        else:
            low = "(" if self.minimum_exclusive else "["
            lo = "-inf" if self.minimum is None else self._shown(self.minimum)
            hi = "inf" if self.maximum is None else self._shown(self.maximum)
            bounds = f" in {low}{lo}, {hi}]"
        return f"a list of {kind}s{bounds}" if self.is_list else f"{article} {kind}{bounds}"


_GRADE_CHOICES = tuple(GRADES)

SCHEMA: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "sim.rate_hz",
        1000.0,
        "Hz",
        "Fixed exchange rate: every block steps and every topic publishes once per period.",
        50.0,
        64000.0,
    ),
    ParameterSpec(
        "sim.duration_s", 60.0, "s", "Simulated time of a run.", 0.0, 1.0e6, minimum_exclusive=True
    ),
    ParameterSpec(
        "road_profile.profile",
        RoadProfile.ISO8608.value,
        "",
        "Road excitation; `recorded` replays the road of `road_profile.recorded_bag`.",
        choices=tuple(RoadProfile),
    ),
    ParameterSpec(
        "road_profile.recorded_bag",
        "",
        "",
        "Bag (directory or .mcap) whose road/profile a `recorded` road replays; recorded at"
        " sim.rate_hz, at least as long as the run.",
    ),
    ParameterSpec(
        "road_profile.grade",
        "B",
        "",
        "ISO 8608 grade of an `iso8608` road (nominal Gq(n0), Table 1).",
        choices=_GRADE_CHOICES,
    ),
    ParameterSpec(
        "road_profile.speed_kmh",
        40.0,
        "km/h",
        "Vehicle speed on `iso8608`, `bump` and `pothole` roads (distance only on `sine`,"
        " `sweep`).",
        0.1,
        250.0,
    ),
    ParameterSpec(
        "road_profile.seed",
        1,
        "",
        "Seed of the random road; the same seed gives the same road.",
        0,
        2**63 - 1,
    ),
    ParameterSpec(
        "road_profile.cutoff_spatial_frequency_per_m",
        0.011,
        "1/m",
        "Low cut-off n_c of the filtered white noise (f0 = n_c v); the road's height variance"
        " grows as 1 / n_c, so it stays above 1/1000 m (waves up to a kilometre long).",
        0.001,
        0.05,
    ),
    ParameterSpec(
        "road_profile.contact_length_m",
        0.15,
        "m",
        "Length of the tyre's contact patch, over which it averages a random road (its upper"
        " band limit: waves shorter than this barely reach the wheel); 0: a point follower.",
        0.0,
        1.0,
    ),
    ParameterSpec(
        "road_profile.wheel",
        "",
        "",
        "The wheel of a car whose track an `iso8608` road is (a two-track road: left and right"
        " tracks with the isotropic coherence, the rear wheels a wheelbase behind); empty: the"
        " single corner's own road. `run --vehicle` and `simulate --vehicle` set it.",
        choices=("", *CORNERS),
    ),
    ParameterSpec(
        "road_profile.wheelbase_m",
        2.7,
        "m",
        "Distance from the front wheels to the rear ones on a two-track road.",
        WHEELBASE_RANGE_M[0],
        WHEELBASE_RANGE_M[1],
    ),
    ParameterSpec(
        "road_profile.track_width_m",
        1.5,
        "m",
        "Distance between the left and right tracks of a two-track road.",
        TRACK_WIDTH_RANGE_M[0],
        TRACK_WIDTH_RANGE_M[1],
    ),
    ParameterSpec(
        "road_profile.sine_frequency_hz",
        1.49,
        "Hz",
        "Frequency of a `sine` road; below half of `sim.rate_hz`.",
        0.01,
        1000.0,
    ),
    ParameterSpec(
        "road_profile.sine_amplitude_m",
        0.01,
        "m",
        "Amplitude of `sine` and `sweep` roads.",
        0.0,
        0.5,
    ),
    ParameterSpec(
        "road_profile.sweep_start_frequency_hz",
        0.5,
        "Hz",
        "Start frequency of a linear `sweep` spanning `sim.duration_s`.",
        0.01,
        1000.0,
    ),
    ParameterSpec(
        "road_profile.sweep_end_frequency_hz",
        25.0,
        "Hz",
        "End frequency of a `sweep`; below half of `sim.rate_hz`.",
        0.01,
        1000.0,
    ),
    ParameterSpec(
        "road_profile.event_height_m",
        0.05,
        "m",
        "Height of a `bump`, depth of a `pothole` (raised-cosine shape).",
        0.0,
        0.3,
        minimum_exclusive=True,
    ),
    ParameterSpec(
        "road_profile.event_length_m",
        0.5,
        "m",
        "Length of the bump or pothole along the road.",
        0.01,
        20.0,
    ),
    ParameterSpec(
        "road_profile.event_position_m",
        10.0,
        "m",
        "Distance from the start at which the event begins.",
        0.0,
        1.0e5,
    ),
    ParameterSpec(
        "road_profile.segment_grades",
        ["B", "C", "D"],
        "",
        "ISO 8608 grade of each segment of a `variable` road; the last segment extends to the end.",
        choices=_GRADE_CHOICES,
    ),
    ParameterSpec(
        "road_profile.segment_lengths_m",
        [200.0, 200.0, 200.0],
        "m",
        "Length of each segment of a `variable` road.",
        0.0,
        1.0e6,
        minimum_exclusive=True,
    ),
    ParameterSpec(
        "road_profile.segment_speeds_kmh",
        [40.0, 60.0, 30.0],
        "km/h",
        "Speed on each segment of a `variable` road.",
        0.0,
        250.0,
        minimum_exclusive=True,
    ),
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
        0.5,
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
        Clutch.ONE_WAY.value,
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
        0.1,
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
        0.01,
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
        " a whole number of periods per exchange step, at least one.",
        100.0,
        1000000.0,
    ),
    ParameterSpec(
        "rectifier_supercap.capacitance_f",
        10.0,
        "F",
        "Supercapacitor capacitance; 0 means no storage (the load alone, as on the bench).",
        0.0,
        1.0e5,
    ),
    ParameterSpec(
        "rectifier_supercap.esr_ohm",
        0.05,
        "ohm",
        "Equivalent series resistance of the supercapacitor.",
        1.0e-6,
        100.0,
    ),
    ParameterSpec(
        "rectifier_supercap.leakage_resistance_ohm",
        1.0e4,
        "ohm",
        "Self-discharge (leakage) resistance across the capacitor.",
        1.0,
        1.0e12,
    ),
    ParameterSpec(
        "rectifier_supercap.rated_voltage_v",
        32.0,
        "V",
        "Rated voltage the capacitor never exceeds; charge beyond it is shunted.",
        1.0,
        1000.0,
    ),
    ParameterSpec(
        "rectifier_supercap.initial_voltage_v",
        12.0,
        "V",
        "Capacitor voltage at the start of a run.",
        0.0,
        1000.0,
    ),
    ParameterSpec(
        "rectifier_supercap.load_resistance_ohm",
        100.0,
        "ohm",
        "Resistive load across the bus (the consumers; 50 ohm on the paper's bench).",
        0.01,
        1.0e9,
    ),
    ParameterSpec(
        "active_controller.mode",
        ControllerMode.PASSIVE.value,
        "",
        "`passive`: conventional damper; `regen`: diode-bridge harvesting; `semi_skyhook`,"
        " `semi_groundhook`: load modulation, never draws energy; `active_skyhook`, `active_lqr`:"
        " the machine motors where the law asks (clutch `locked`); `energy_aware`: active while the"
        " supercapacitor holds energy, semi-active otherwise.",
        choices=MODES,
    ),
    ParameterSpec(
        "active_controller.skyhook_damping_n_s_per_m",
        3000.0,
        "N s/m",
        "Skyhook gain c_sky: force per body velocity.",
        0.0,
        1.0e6,
    ),
    ParameterSpec(
        "active_controller.groundhook_damping_n_s_per_m",
        1000.0,
        "N s/m",
        "Groundhook gain c_gnd: force per wheel velocity.",
        0.0,
        1.0e6,
    ),
    ParameterSpec(
        "active_controller.passive_damping_n_s_per_m",
        300.0,
        "N s/m",
        "Relative-velocity damping c_p added to the skyhook and groundhook laws.",
        0.0,
        1.0e6,
    ),
    ParameterSpec(
        "active_controller.lqr_body_accel_weight",
        1.0,
        "",
        "LQR weight of body acceleration squared.",
        0.0,
        1.0e12,
    ),
    ParameterSpec(
        "active_controller.lqr_travel_weight_per_s4",
        1000.0,
        "1/s^4",
        "LQR weight of suspension travel squared (per body acceleration squared).",
        0.0,
        1.0e12,
    ),
    ParameterSpec(
        "active_controller.lqr_tire_weight_per_s4",
        10000.0,
        "1/s^4",
        "LQR weight of tyre deflection squared.",
        0.0,
        1.0e12,
    ),
    ParameterSpec(
        "active_controller.lqr_force_weight_per_kg2",
        1.0e-6,
        "1/kg^2",
        "LQR weight of actuator force squared.",
        1.0e-12,
        1.0e6,
    ),
    ParameterSpec(
        "active_controller.force_limit_n",
        2000.0,
        "N",
        "Largest force any law commands.",
        0.0,
        1.0e6,
    ),
    ParameterSpec(
        "active_controller.energy_aware_law",
        ControlLaw.SKYHOOK.value,
        "",
        "Law the `energy_aware` mode runs.",
        choices=ENERGY_AWARE_LAWS,
    ),
    ParameterSpec(
        "active_controller.spend_above_voltage_v",
        20.0,
        "V",
        "`energy_aware` starts spending stored energy when the supercapacitor reaches this"
        " voltage.",
        0.0,
        1000.0,
    ),
    ParameterSpec(
        "active_controller.harvest_below_voltage_v",
        12.0,
        "V",
        "`energy_aware` stops spending and harvests when the supercapacitor falls to this voltage.",
        0.0,
        1000.0,
    ),
    ParameterSpec(
        "active_controller.sample_rate_hz",
        1000.0,
        "Hz",
        "Rate at which the digital controller samples the plant and holds its command, its own"
        " clock (a whole number of exchange steps per sample, at least one), so its results do"
        " not change with sim.rate_hz; 0: every exchange step, a controller as fast as the"
        " exchange.",
        0.0,
        64000.0,
    ),
)

SPECS: dict[str, ParameterSpec] = {spec.key: spec for spec in SCHEMA}
LIVE_KEYS = frozenset(
    {
        "road_profile.grade",
        "road_profile.speed_kmh",
        "rectifier_supercap.load_resistance_ohm",
        *(spec.key for spec in SCHEMA if spec.key.startswith("active_controller.")),
    }
)
"""Keys a running node takes on a live parameter change (the rest are read once, at the start):
the road's grade and speed, the bus's load, and every key of the controller."""

HARVEST_ONLY_CAR: tuple[str, ...] = (
    "active_controller.mode=regen",
    "linkage_generator.clutch=one_way",
    "linkage_generator.stroke_ratio=0.5",
    "rectifier_supercap.rated_voltage_v=32.0",
    "rectifier_supercap.initial_voltage_v=12.0",
    "rectifier_supercap.load_resistance_ohm=100.0",
)
"""Overrides of the default config that make the harvest-only car: the paper's one-way clutch at a
0.5 lever, a 32 V supercapacitor starting at 12 V.
"""


@dataclass(frozen=True)
class Config:
    """A complete, validated set of parameter values (defaults filled in)."""

    values: Mapping[str, Value]
    source: str = "defaults"
    overrides: tuple[str, ...] = field(default=())

    def __getitem__(self, key: str) -> Any:
        return self.values[key]

    def to_params_file(self) -> dict[str, Any]:
        """The config as a ROS 2 params-file mapping, nested per node; ``/**/NODE`` sections match
        the node in any namespace.
        """
        document: dict[str, Any] = {}
        for spec in SCHEMA:
            section_name = (
                spec.node if spec.node == GLOBAL_SECTION else f"{GLOBAL_SECTION}/{spec.node}"
            )
            section = document.setdefault(section_name, {"ros__parameters": {}})["ros__parameters"]
            *parents, leaf = spec.name.split(".")
            for part in parents:
                section = section.setdefault(part, {})
            section[leaf] = self.values[spec.key]
        return document


def default_config_path(name: str = "default.yaml") -> Path:
    """``config/NAME`` of the installed package (its ament share, under the environment's prefix,
    an ament prefix, or beside the package for ``pip install --target``), else of the source
    tree.
    """
    relative = Path("share") / "suspension_regen" / "config" / name
    beside = Path(__file__).resolve().parent.parent
    prefixes = [
        Path(sys.prefix),
        *(Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p),
        beside,
    ]
    candidates = [prefix / relative for prefix in prefixes] + [beside / "config" / name]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    raise ConfigError(f"cannot find the package's config/{name}; pass --config FILE")


def _describe(value: Any) -> str:
    return f"{type(value).__name__} {value!r}"


def check_value(spec: ParameterSpec, value: Any) -> Value:
    """Return ``value`` if ``spec`` allows it.

    Raises:
        ConfigError: wrong type, NaN or infinity, out of range, or not a choice.
    """
    if spec.is_list:
        if not isinstance(value, list) or not value:
            raise ConfigError(
                f"{spec.key}: {_describe(value)} is not allowed; expected {spec.allowed()}"
                " (non-empty)"
            )
        items = [
            _check_scalar(spec, item, f"{spec.key}[{index}]") for index, item in enumerate(value)
        ]
        return cast(Value, items)
    return _check_scalar(spec, value, spec.key)


def _check_scalar(spec: ParameterSpec, value: Any, where: str) -> bool | int | float | str:
    kind = spec.kind
    wrong_type = type(value) is not kind
    if wrong_type:
        hint = f" (write {float(value)!r})" if kind is float and type(value) is int else ""
        raise ConfigError(
            f"{where}: {_describe(value)} has the wrong type; expected {spec.allowed()}{hint}"
        )
    if spec.choices is not None and value not in spec.choices:
        raise ConfigError(f"{where}: {value!r} is not allowed; expected {spec.allowed()}")
    if kind in (int, float):
        if not math.isfinite(value):
            raise ConfigError(
                f"{where}: {value!r} is not a finite number; expected {spec.allowed()}"
            )
        below = spec.minimum is not None and (
            value <= spec.minimum if spec.minimum_exclusive else value < spec.minimum
        )
        above = spec.maximum is not None and value > spec.maximum
        if below or above:
            raise ConfigError(f"{where}: {value!r} is out of range; expected {spec.allowed()}")
    return cast(bool | int | float | str, value)


_RULES: list[tuple[tuple[str, ...], Callable[[Mapping[str, Any]], None]]] = []


def _rule(
    *keys: str,
) -> Callable[[Callable[[Mapping[str, Any]], None]], Callable[[Mapping[str, Any]], None]]:
    """Register a cross-key check over ``keys`` (a node checks the rules whose keys it holds)."""

    def register(
        check: Callable[[Mapping[str, Any]], None],
    ) -> Callable[[Mapping[str, Any]], None]:
        _RULES.append((keys, check))
        return check

    return register


@_rule(
    "sim.rate_hz",
    "road_profile.sine_frequency_hz",
    "road_profile.sweep_end_frequency_hz",
    "road_profile.sweep_start_frequency_hz",
)
def _below_nyquist(values: Mapping[str, Any]) -> None:
    nyquist_hz = 0.5 * values["sim.rate_hz"]
    for key in (
        "road_profile.sine_frequency_hz",
        "road_profile.sweep_end_frequency_hz",
        "road_profile.sweep_start_frequency_hz",
    ):
        if values[key] >= nyquist_hz:
            raise ConfigError(
                f"{key}: {values[key]!r} Hz is not below half of sim.rate_hz ({nyquist_hz:g} Hz)"
            )


@_rule(
    "linkage_generator.min_angle_deg",
    "linkage_generator.max_angle_deg",
    "linkage_generator.operating_angle_deg",
    "linkage_generator.anchor_radius_m",
    "linkage_generator.rod_length_m",
    "linkage_generator.rod_diameter_m",
)
def _linkage_geometry(values: Mapping[str, Any]) -> None:
    if values["linkage_generator.min_angle_deg"] >= values["linkage_generator.operating_angle_deg"]:
        raise ConfigError(
            f"linkage_generator.min_angle_deg: {values['linkage_generator.min_angle_deg']!r} must"
            " be below linkage_generator.operating_angle_deg"
            f" ({values['linkage_generator.operating_angle_deg']!r})"
        )
    if (
        2.0 * values["linkage_generator.anchor_radius_m"]
        >= values["linkage_generator.rod_length_m"]
    ):
        raise ConfigError(
            f"linkage_generator.anchor_radius_m: {values['linkage_generator.anchor_radius_m']!r} m"
            " must be below half of linkage_generator.rod_length_m"
            f" ({values['linkage_generator.rod_length_m']!r} m)"
        )
    if values["linkage_generator.max_angle_deg"] <= values["linkage_generator.operating_angle_deg"]:
        raise ConfigError(
            f"linkage_generator.max_angle_deg: {values['linkage_generator.max_angle_deg']!r} must"
            " be above linkage_generator.operating_angle_deg"
            f" ({values['linkage_generator.operating_angle_deg']!r})"
        )
    interference_deg = math.degrees(
        2.0
        * math.acos(
            min(
                1.0,
                values["linkage_generator.rod_diameter_m"]
                / (math.sqrt(3.0) * values["linkage_generator.anchor_radius_m"]),
            )
        )
    )
    if values["linkage_generator.max_angle_deg"] > interference_deg:
        raise ConfigError(
            f"linkage_generator.max_angle_deg: {values['linkage_generator.max_angle_deg']!r} is"
            f" beyond the rod-interference angle {interference_deg:.2f} deg of this rod diameter"
            " and anchor radius"
        )


@_rule(
    "linkage_generator.torsion_inner_diameter_m",
    "linkage_generator.torsion_outer_diameter_m",
    "linkage_generator.torsion_model",
    "linkage_generator.clutch",
    "linkage_generator.rotor_inertia_kg_m2",
)
def _torsion(values: Mapping[str, Any]) -> None:
    if (
        values["linkage_generator.torsion_inner_diameter_m"]
        >= values["linkage_generator.torsion_outer_diameter_m"]
    ):
        raise ConfigError(
            "linkage_generator.torsion_inner_diameter_m:"
            f" {values['linkage_generator.torsion_inner_diameter_m']!r} m must be below"
            " linkage_generator.torsion_outer_diameter_m"
            f" ({values['linkage_generator.torsion_outer_diameter_m']!r} m)"
        )
    if (
        values["linkage_generator.torsion_model"] != TorsionModel.RIGID
        and values["linkage_generator.clutch"] == Clutch.LOCKED
    ):
        raise ConfigError(
            "linkage_generator.torsion_model: 'thin_walled_cylinder' is not supported with"
            " linkage_generator.clutch 'locked': the undamped twist mode against the rotor is"
            " unstable under the fixed-rate exchange below about 8 kHz; use clutch one_way or dual,"
            " or torsion_model rigid"
        )
    if (
        values["linkage_generator.torsion_model"] != TorsionModel.RIGID
        and values["linkage_generator.rotor_inertia_kg_m2"] <= 0.0
    ):
        raise ConfigError(
            "linkage_generator.rotor_inertia_kg_m2: 0.0 is not allowed with a compliant"
            " torsion_model; the twist needs the rotor's inertia behind it (give a positive"
            " inertia, or torsion_model rigid)"
        )


@_rule(
    "rectifier_supercap.capacitance_f",
    "rectifier_supercap.initial_voltage_v",
    "rectifier_supercap.rated_voltage_v",
)
def _storage_voltage(values: Mapping[str, Any]) -> None:
    if (
        values["rectifier_supercap.capacitance_f"] > 0.0
        and values["rectifier_supercap.initial_voltage_v"]
        > values["rectifier_supercap.rated_voltage_v"]
    ):
        raise ConfigError(
            "rectifier_supercap.initial_voltage_v:"
            f" {values['rectifier_supercap.initial_voltage_v']!r} V is above"
            " rectifier_supercap.rated_voltage_v"
            f" ({values['rectifier_supercap.rated_voltage_v']!r} V)"
        )


@_rule("active_controller.mode", "linkage_generator.clutch")
def _motoring_needs_locked_clutch(values: Mapping[str, Any]) -> None:
    mode = values["active_controller.mode"]
    if mode in MOTORING_MODES and values["linkage_generator.clutch"] != Clutch.LOCKED:
        raise ConfigError(
            f"active_controller.mode: {mode!r} motors the machine, which needs"
            f" linkage_generator.clutch 'locked'; a {values['linkage_generator.clutch']!r} clutch"
            " carries torque one way only and can only brake (MODEL.md section 5); use a semi_*"
            " mode with it"
        )


@_rule(
    "active_controller.mode",
    "linkage_generator.torsion_model",
    "linkage_generator.electrical_model",
    "linkage_generator.emf_shape",
)
def _inverter_needs(values: Mapping[str, Any]) -> None:
    mode = values["active_controller.mode"]
    if mode in INVERTER_MODES:
        for key, needed in (
            ("linkage_generator.torsion_model", TorsionModel.RIGID),
            ("linkage_generator.electrical_model", ElectricalModel.PHASE_RESOLVED),
            ("linkage_generator.emf_shape", EmfShape.SINUSOIDAL),
        ):
            if values[key] != needed:
                raise ConfigError(
                    f"{key}: {values[key]!r} is not supported with active_controller.mode {mode!r};"
                    f" the inverter drive needs {needed!r}"
                )


@_rule("active_controller.harvest_below_voltage_v", "active_controller.spend_above_voltage_v")
def _hysteresis(values: Mapping[str, Any]) -> None:
    if (
        values["active_controller.harvest_below_voltage_v"]
        > values["active_controller.spend_above_voltage_v"]
    ):
        raise ConfigError(
            "active_controller.harvest_below_voltage_v:"
            f" {values['active_controller.harvest_below_voltage_v']!r} V must not exceed"
            " active_controller.spend_above_voltage_v"
            f" ({values['active_controller.spend_above_voltage_v']!r} V)"
        )


@_rule("road_profile.profile", "road_profile.recorded_bag")
def _recorded_road(values: Mapping[str, Any]) -> None:
    if (
        values["road_profile.profile"] == RoadProfile.RECORDED
        and not values["road_profile.recorded_bag"]
    ):
        raise ConfigError(
            "road_profile.recorded_bag: a 'recorded' road needs the bag to replay; give its path"
            " (run --road-from BAG)"
        )


@_rule(
    "road_profile.segment_grades",
    "road_profile.segment_lengths_m",
    "road_profile.segment_speeds_kmh",
)
def _segments(values: Mapping[str, Any]) -> None:
    lengths = {
        key: len(values[key])
        for key in (
            "road_profile.segment_grades",
            "road_profile.segment_lengths_m",
            "road_profile.segment_speeds_kmh",
        )
    }
    if len(set(lengths.values())) != 1:
        listed = ", ".join(f"{key} has {count}" for key, count in lengths.items())
        raise ConfigError(
            f"variable road segments disagree in number: {listed}; give one entry per segment in"
            " each"
        )


LAW_GAIN_KEYS = {
    "skyhook": "active_controller.skyhook_damping_n_s_per_m",
    "groundhook": "active_controller.groundhook_damping_n_s_per_m",
}
"""The gain that sets each damping law's loop bandwidth."""


@_rule(
    "sim.rate_hz",
    *(spec.key for spec in SCHEMA if spec.key.startswith(("active_controller.", "quarter_car."))),
)
def _sampled_loop_stable(values: Mapping[str, Any]) -> None:
    """The control law, computed from the state at the start of each step and held over it,
    must give a stable sampled loop: a law too stiff for the rate makes the force chatter at
    its limit and the run's figures meaningless (the continuous-time law may be stable)."""
    import numpy as np

    from suspension_regen.model.controller import (
        ControllerSettings,
        feedback_gains,
        hold_steps,
        law_of,
        sampled_loop_radius,
    )
    from suspension_regen.model.quarter_car import QuarterCarParameters

    def section(prefix: str) -> dict[str, Any]:
        return {
            key[len(prefix) :]: value for key, value in values.items() if key.startswith(prefix)
        }

    settings_values = {
        name: value
        for name, value in section("active_controller.").items()
        if name in ControllerSettings.__dataclass_fields__
    }
    settings = ControllerSettings(**settings_values)
    law = law_of(settings)
    plant_values = section("quarter_car.")
    plant = QuarterCarParameters(
        plant_values["body_mass_kg"],
        plant_values["wheel_mass_kg"],
        plant_values["spring_stiffness_n_per_m"],
        plant_values["parasitic_damping_n_s_per_m"],
        plant_values["tire_stiffness_n_per_m"],
    )
    try:
        gains = feedback_gains(settings, plant)
    except (np.linalg.LinAlgError, ValueError) as error:
        raise ConfigError(
            "active_controller.lqr_force_weight_per_kg2: the LQR design has no stabilising"
            " solution for these weights on this quarter car"
            f" ({error}); bring the lqr_* weights closer to each other"
        ) from None
    if law is None or gains is None:
        return
    exchange_rate = float(values["sim.rate_hz"])
    held = hold_steps(settings, 1.0 / exchange_rate)
    # the controller's own clock where it is slower than the exchange, else the exchange's
    rate_key = "active_controller.sample_rate_hz" if held > 1 else "sim.rate_hz"
    rate = exchange_rate / held
    radius = sampled_loop_radius(plant, gains, 1.0 / rate)
    if radius <= 1.0:
        return
    top = SPECS[rate_key].maximum or rate
    needed_rate_hz: int | None = None
    if sampled_loop_radius(plant, gains, 1.0 / top) <= 1.0:
        low, high = rate, top
        while high - low > 0.01 * low:
            middle = 0.5 * (low + high)
            if sampled_loop_radius(plant, gains, 1.0 / middle) > 1.0:
                low = middle
            else:
                high = middle
        needed_rate_hz = math.ceil(high)
    gain_key = LAW_GAIN_KEYS.get(law)
    if gain_key is None:
        lower = "a larger active_controller.lqr_force_weight_per_kg2"
    else:
        scale_low, scale_high = 0.0, 1.0
        for _ in range(40):
            middle = 0.5 * (scale_low + scale_high)
            scaled_values = {
                **settings_values,
                gain_key.split(".", 1)[1]: middle * values[gain_key],
            }
            scaled = feedback_gains(ControllerSettings(**scaled_values), plant)
            if scaled is not None and sampled_loop_radius(plant, scaled, 1.0 / rate) > 1.0:
                scale_high = middle
            else:
                scale_low = middle
        lower = f"{gain_key} <= {scale_low * values[gain_key]:.4g}"
    remedy = (
        f"it needs {rate_key} >= {needed_rate_hz}, or {lower} at this rate"
        if needed_rate_hz is not None
        else f"no rate up to {top:g} Hz is enough; it needs {lower}"
    )
    raise ConfigError(
        f"{rate_key}: at {rate:g} Hz the {law} law of active_controller.mode"
        f" {values['active_controller.mode']} makes the sampled control loop unstable (spectral"
        f" radius {radius:.3g} on this quarter car); {remedy}"
    )


def check_consistency(
    values: Mapping[str, Value], available: Collection[str] | None = None
) -> None:
    """Run every cross-key rule, or only those whose keys are all ``available`` (what one node
    holds).

    Raises:
        ConfigError: the first rule broken, naming the keys and what is allowed.
    """
    for keys, check in _RULES:
        if available is None or all(key in available for key in keys):
            check(values)


def _flatten(section: Mapping[str, Any], prefix: str, where: str) -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for name, value in section.items():
        if not isinstance(name, str):
            raise ConfigError(f"{where}: parameter name {name!r} is not a string")
        dotted = f"{prefix}{name}"
        if isinstance(value, dict):
            flat.update(_flatten(value, dotted + ".", where))
        else:
            flat[dotted] = value
    return flat


def _node_of_section(section: str) -> str | None:
    if section == GLOBAL_SECTION:
        return GLOBAL_SECTION
    name = section.removeprefix("/**/").removeprefix("/")
    return name if name in NODE_NAMES else None


def _unknown_key(key: str, where: str) -> ConfigError:
    node = key.split(".", 1)[0]
    same_node = [spec.key for spec in SCHEMA if spec.key.split(".", 1)[0] == node]
    allowed = (
        ", ".join(same_node)
        if same_node
        else ", ".join(sorted({spec.key.split(".", 1)[0] for spec in SCHEMA}))
    )
    return ConfigError(f"{where}: unknown key {key!r}; allowed: {allowed}")


def parse_params_document(document: Any, where: str) -> dict[str, Value]:
    """Flatten and validate a ROS params-file mapping into ``{key: value}`` (no defaults)."""
    if document is None:
        return {}
    if not isinstance(document, dict):
        raise ConfigError(
            f"{where}: expected a mapping of node names to 'ros__parameters', got"
            f" {type(document).__name__}"
        )
    values: dict[str, Value] = {}
    for section, body in document.items():
        node = _node_of_section(str(section))
        if node is None:
            allowed = ", ".join((GLOBAL_SECTION, *NODE_NAMES))
            raise ConfigError(f"{where}: unknown node section {section!r}; allowed: {allowed}")
        if (
            not isinstance(body, dict)
            or set(body) != {"ros__parameters"}
            or not isinstance(body["ros__parameters"], dict)
        ):
            raise ConfigError(
                f"{where}: section {section!r} must hold exactly one mapping, 'ros__parameters'"
            )
        prefix = "" if node == GLOBAL_SECTION else node + "."
        for key, value in _flatten(body["ros__parameters"], prefix, where).items():
            spec = SPECS.get(key)
            if spec is None or (node == GLOBAL_SECTION) != (spec.node == GLOBAL_SECTION):
                raise _unknown_key(key, where)
            try:
                values[key] = check_value(spec, value)
            except ConfigError as error:
                raise ConfigError(f"{where}: {error}") from None
    return values


def load_params_file(path: Path) -> dict[str, Value]:
    """Read and validate a ROS params file (no defaults filled in)."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: config file not found") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as error:
        raise ConfigError(f"{path}: cannot read config file ({error.__class__.__name__})") from None
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{path}: malformed YAML{line}; expected a ROS 2 params file") from None
    return parse_params_document(document, str(path))


def _widen(value: Any) -> Any:
    """An integer, or a number YAML 1.1 reads as text (``2e-6``, ``nan``, ``inf``), as the float a
    ``--set`` user meant.
    """
    if type(value) is int:
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def parse_override(text: str) -> tuple[str, Value]:
    """Parse one ``--set key=value`` (value in YAML syntax; integers widen to floats where a float
    is declared).
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError(f"--set {text!r}: expected KEY=VALUE, for example road_profile.grade=C")
    spec = SPECS.get(key)
    if spec is None:
        raise _unknown_key(key, "--set")
    try:
        value = yaml.safe_load(raw) if raw.strip() else raw
    except yaml.YAMLError:
        raise ConfigError(
            f"--set {key}: cannot parse value {raw!r}; expected {spec.allowed()}"
        ) from None
    if spec.kind is float:
        value = [_widen(v) for v in value] if isinstance(value, list) else _widen(value)
    if spec.kind is str and not isinstance(value, (str, list)):
        value = str(raw.strip())
    try:
        return key, check_value(spec, value)
    except ConfigError as error:
        raise ConfigError(f"--set {error}") from None


def with_values(config: Config, values: Mapping[str, Value]) -> Config:
    """A copy of ``config`` with ``values`` set, each checked against the schema and all together
    for consistency.
    """
    merged = dict(config.values)
    for key, value in values.items():
        if key not in SPECS:
            raise _unknown_key(key, "with_values")
        merged[key] = check_value(SPECS[key], value)
    check_consistency(merged)
    return Config(values=merged, source=config.source, overrides=config.overrides)


def resolve(
    path: Path | None = None,
    overrides: list[str] | tuple[str, ...] = (),
    duration_s: float | None = None,
) -> Config:
    """Defaults, then the params file, then ``--set`` overrides, then ``--duration``; all
    validated.
    """
    source = path if path is not None else default_config_path()
    values: dict[str, Value] = {spec.key: spec.default for spec in SCHEMA}
    values.update(load_params_file(source))
    for text in overrides:
        key, value = parse_override(text)
        values[key] = value
    if duration_s is not None:
        values["sim.duration_s"] = check_value(SPECS["sim.duration_s"], float(duration_s))
    check_consistency(values)
    return Config(values=values, source=str(source), overrides=tuple(overrides))
