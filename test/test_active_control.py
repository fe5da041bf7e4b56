"""Active and semi-active control in the offline runner: energy flows by mode, the audit, physical
limits.
"""

import numpy as np
import pytest

from suspension_regen.config import resolve
from suspension_regen.errors import ConfigError
from suspension_regen.model.kinds import Drive
from suspension_regen.simulation import simulate

MIN_BUS_V = 5.0


def run(seconds, *overrides):
    return simulate(resolve(None, [*list(overrides), f"sim.duration_s={seconds}"]))


@pytest.mark.parametrize(
    ("mode", "clutch"),
    [
        ("regen", "locked"),
        ("semi_skyhook", "locked"),
        ("semi_skyhook", "one_way"),
        ("semi_groundhook", "dual"),
        ("semi_groundhook", "locked"),
    ],
)
def test_harvesting_modes_never_draw_energy(mode, clutch):
    result = run(10.0, f"active_controller.mode={mode}", f"linkage_generator.clutch={clutch}")
    assert np.min(result.trace["bus_power_w"]) >= 0.0
    assert result.metrics["actuation_energy_j"] == 0.0
    assert result.metrics["harvested_energy_j"] > 0.0
    assert result.metrics["net_energy_j"] == result.metrics["harvested_energy_j"]


@pytest.mark.parametrize("mode", ["active_skyhook", "active_lqr"])
def test_full_active_cannot_act_on_an_empty_supercapacitor(mode):
    """Below the drive's minimum bus voltage the gates stay off: the machine only rectifies."""
    empty = run(4.0, f"active_controller.mode={mode}", "rectifier_supercap.initial_voltage_v=0.0")
    trace = empty.trace
    assert np.all(trace["drive_mode"] == Drive.MOTOR.code)
    assert np.max(trace["capacitor_voltage_v"]) < MIN_BUS_V
    assert empty.metrics["actuation_energy_j"] == 0.0
    assert np.min(trace["bus_power_w"]) >= 0.0


@pytest.mark.parametrize("mode", ["active_skyhook", "active_lqr"])
def test_full_active_on_a_charged_supercapacitor_pushes_with_stored_energy(mode):
    result = run(10.0, f"active_controller.mode={mode}")
    trace = result.trace
    relative = trace["body_velocity_mps"] - trace["wheel_velocity_mps"]
    pushing = trace["linkage_force_n"] * relative > 0.0
    assert result.metrics["actuation_energy_j"] > 1.0
    assert np.mean(pushing & (trace["bus_power_w"] < 0.0)) > 0.05
    assert (
        result.metrics["rms_body_accel_mps2"]
        < run(10.0, "active_controller.mode=passive").metrics["rms_body_accel_mps2"]
    )


def test_energy_aware_harvests_until_the_capacitor_holds_energy():
    low = run(5.0, "rectifier_supercap.initial_voltage_v=30.0")
    assert set(np.unique(low.trace["drive_mode"])) == {Drive.REGENERATE.code}
    assert low.metrics["actuation_energy_j"] == 0.0
    charged = run(5.0, "rectifier_supercap.initial_voltage_v=46.0")
    assert charged.metrics["actuation_energy_j"] > 0.0


@pytest.mark.parametrize(
    "overrides",
    [
        ["active_controller.mode=active_skyhook", "road_profile.seed=2"],
        ["active_controller.mode=active_lqr", "road_profile.speed_kmh=60.0"],
        ["road_profile.seed=5"],
        ["active_controller.mode=semi_skyhook", "linkage_generator.clutch=one_way"],
        ["active_controller.mode=semi_groundhook", "linkage_generator.clutch=dual"],
        [
            "active_controller.mode=active_skyhook",
            "road_profile.profile=sine",
            "road_profile.sine_frequency_hz=1.5",
            "road_profile.sine_amplitude_m=0.01",
        ],
    ],
)
def test_energy_audit_closes_with_power_both_ways(overrides):
    result = run(20.0, *overrides)
    assert result.audit is not None
    assert result.metrics["energy_balance_error"] < 0.01
    assert result.metrics["energy_audit_j"]["switch_j"] >= 0.0
    assert result.metrics["net_energy_j"] == pytest.approx(
        result.metrics["harvested_energy_j"] - result.metrics["actuation_energy_j"]
    )


@pytest.mark.parametrize("mode", ["active_skyhook", "active_lqr", "energy_aware"])
@pytest.mark.parametrize("clutch", ["one_way", "dual"])
def test_motoring_modes_need_a_locked_clutch(mode, clutch):
    with pytest.raises(
        ConfigError,
        match=rf"'{mode}' motors the machine, which needs linkage_generator.clutch 'locked'",
    ):
        resolve(None, [f"active_controller.mode={mode}", f"linkage_generator.clutch={clutch}"])
