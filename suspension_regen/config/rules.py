"""The cross-key rules: checks that need several keys at once (a rate against a frequency, a
geometry that closes, a law stable at its sampling rate), each naming its keys.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Mapping
from typing import Any

from suspension_regen.config.parameter import Value
from suspension_regen.config.schema import SCHEMA, SPECS
from suspension_regen.errors import ConfigError
from suspension_regen.model.kinds import (
    INVERTER_MODES,
    MOTORING_MODES,
    Clutch,
    ElectricalModel,
    EmfShape,
    RoadProfile,
    TorsionModel,
)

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


@_rule("sim.rate_hz", "linkage_generator.inverter_current_loop_rate_hz", "active_controller.mode")
def _current_loop_not_outrun(values: Mapping[str, Any]) -> None:
    """The inverter's current loop runs a whole number of its periods per exchange step, at least
    one: an exchange faster than the loop would run it once a step, a faster controller, and the
    drive's energies would change with ``sim.rate_hz`` (3-10 % between 16 and 32 kHz, measured)."""
    loop_hz = values["linkage_generator.inverter_current_loop_rate_hz"]
    if values["active_controller.mode"] in INVERTER_MODES and values["sim.rate_hz"] > loop_hz:
        raise ConfigError(
            f"sim.rate_hz: {values['sim.rate_hz']:g} Hz is above the inverter's current loop"
            f" (linkage_generator.inverter_current_loop_rate_hz {loop_hz:g} Hz), which would then"
            f" run once per step, a faster controller; keep sim.rate_hz at or below {loop_hz:g} Hz"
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
        largest_stable_gain,
        law_of,
        lowest_stable_rate_hz,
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
    needed_rate_hz = lowest_stable_rate_hz(plant, gains, rate, top)
    gain_key = LAW_GAIN_KEYS.get(law)
    if gain_key is None:
        lower = "a larger active_controller.lqr_force_weight_per_kg2"
    else:
        largest = largest_stable_gain(settings, plant, gain_key.split(".", 1)[1], rate)
        lower = f"{gain_key} <= {largest:.4g}"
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
