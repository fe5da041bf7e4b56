"""The cross-key rules: each names the keys that disagree and what would be allowed; a sampled
controller is checked for stability at the rate it really runs at."""

import pytest

from suspension_regen.config import resolve
from suspension_regen.errors import ConfigError


def test_cross_key_checks():
    with pytest.raises(
        ConfigError,
        match=(
            r"road_profile.sine_frequency_hz: 300.0 Hz is not below half of sim.rate_hz \(250 Hz\)"
        ),
    ):
        resolve(None, ["sim.rate_hz=500.0", "road_profile.sine_frequency_hz=300.0"])
    with pytest.raises(ConfigError, match="segments disagree in number"):
        resolve(None, ["road_profile.segment_grades=[A, B]"])


def test_a_digital_controller_is_checked_for_stability_at_its_own_sample_rate():
    """A skyhook gain the 1 kHz exchange closes stably becomes unstable when the controller holds
    its command for 10 ms: the check names the controller's rate, not the exchange's."""
    stiff = [
        "active_controller.mode=active_skyhook",
        "active_controller.skyhook_damping_n_s_per_m=100000",
    ]
    resolve(None, [*stiff, "sim.rate_hz=1000"], 1.0)
    with pytest.raises(
        ConfigError, match=r"^active_controller\.sample_rate_hz: at 100 Hz"
    ) as caught:
        resolve(None, [*stiff, "sim.rate_hz=1000", "active_controller.sample_rate_hz=100"], 1.0)
    assert "it needs active_controller.sample_rate_hz >= " in str(caught.value)


def test_a_controller_faster_than_the_exchange_is_checked_at_the_exchanges_rate():
    """The default 1 kHz controller on a 100 Hz exchange samples every step: the loop's rate is
    the exchange's, and the check names ``sim.rate_hz``."""
    stiff = [
        "active_controller.mode=active_skyhook",
        "active_controller.skyhook_damping_n_s_per_m=100000",
    ]
    with pytest.raises(ConfigError, match=r"^sim\.rate_hz: at 100 Hz") as caught:
        resolve(None, [*stiff, "sim.rate_hz=100"], 1.0)
    assert "it needs sim.rate_hz >= " in str(caught.value)


def test_an_exchange_faster_than_the_current_loop_is_refused_with_an_inverter_mode():
    """Above the loop's rate the loop would run once per exchange step, a faster controller."""
    resolve(None, ["sim.rate_hz=16000"], 0.01)
    resolve(None, ["sim.rate_hz=32000", "active_controller.mode=regen"], 0.01)  # no inverter
    with pytest.raises(
        ConfigError, match=r"^sim\.rate_hz: 32000 Hz is above the inverter's current loop"
    ):
        resolve(None, ["sim.rate_hz=32000"], 0.01)
    resolve(
        None, ["sim.rate_hz=32000", "linkage_generator.inverter_current_loop_rate_hz=32000"], 0.01
    )
