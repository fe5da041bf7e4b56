"""The controller: its mode, law, gains and clock."""

from __future__ import annotations

from suspension_regen.config.parameter import ParameterSpec
from suspension_regen.model.kinds import (
    ENERGY_AWARE_LAWS,
    MODES,
    ControlLaw,
    ControllerMode,
)

SECTION: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "active_controller.mode",
        ControllerMode.ENERGY_AWARE.value,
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
        1000.0,
        "1/s^4",
        "LQR weight of tyre deflection squared.",
        0.0,
        1.0e12,
    ),
    ParameterSpec(
        "active_controller.lqr_force_weight_per_kg2",
        3e-07,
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
        ControlLaw.LQR.value,
        "",
        "Law the `energy_aware` mode runs.",
        choices=ENERGY_AWARE_LAWS,
    ),
    ParameterSpec(
        "active_controller.spend_above_voltage_v",
        42.0,
        "V",
        "`energy_aware` starts spending stored energy when the supercapacitor reaches this"
        " voltage.",
        0.0,
        1000.0,
    ),
    ParameterSpec(
        "active_controller.harvest_below_voltage_v",
        36.0,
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
