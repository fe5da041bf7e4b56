"""Results that change with the step size are numerical artefacts (issue 29): where the linkage
works its end stops with a locked clutch, a rigid coupling re-engages the rotor the stop halted
as a plastic impact inside one step, a force of ``J dw / dt`` that grows without bound as the step
shrinks; a torque limiter between gear and rotor (``linkage_generator.slip_torque_n_m``) lets it
spin up over a time of its own, and the drive then converges.

The drive: a 10 mm sweep road (0.5-20 Hz, 20 s) in diode-bridge harvesting, the linkage on its
end stops about 6 % of the time. Each run takes about a second, compiled.
"""

import pytest

from suspension_regen.config import resolve
from suspension_regen.simulation import simulate

SWEEP = [
    "road_profile.profile=sweep",
    "road_profile.sweep_start_frequency_hz=0.5",
    "road_profile.sweep_end_frequency_hz=20.0",
    "road_profile.sine_amplitude_m=0.01",
    "active_controller.mode=regen",
]
CHECKED = (
    "rms_body_accel_mps2",
    "rms_weighted_body_accel_mps2",
    "rms_wheel_accel_mps2",
    "rms_dynamic_tire_load_n",
    "rms_linkage_force_n",
    "rms_suspension_travel_m",
    "harvested_energy_j",
    "net_energy_j",
    "linkage_end_stop_fraction",
    "wheel_lift_off_fraction",
)
LIMITER = "linkage_generator.slip_torque_n_m=4.0"
"""About twice the inverter's peak machine torque (1.5 K_e I_max = 2.1 N m)."""


def drive(rate_hz, *overrides):
    return simulate(resolve(None, [*SWEEP, *overrides, f"sim.rate_hz={rate_hz}"], 20.0)).metrics


def test_a_rigid_coupling_at_the_end_stops_delivers_an_impulse_within_one_step():
    """Without the limiter the linkage's RMS force grows about as the square root of the rate,
    the signature of an impulse spread over the step it happens in: this is the artefact."""
    slow, fast = drive(1000.0), drive(8000.0)
    assert fast["rms_linkage_force_n"] > 1.5 * slow["rms_linkage_force_n"]
    assert fast["rms_body_accel_mps2"] > 1.3 * slow["rms_body_accel_mps2"]


def test_with_a_torque_limiter_every_metric_converges_within_2_percent():
    """The limiter's drive at 2 kHz against 8 times the rate: each checked metric within 2 %,
    and the energy audit closed at both."""
    coarse, fine = drive(2000.0, LIMITER), drive(16000.0, LIMITER)
    assert coarse["linkage_end_stop_fraction"] > 0.03  # the case works the end stops
    for metric in CHECKED:
        assert coarse[metric] == pytest.approx(fine[metric], rel=0.02), metric
    assert max(coarse["energy_balance_error"], fine["energy_balance_error"]) < 0.005


def test_a_limiter_that_never_slips_changes_nothing():
    """A drive that never reaches an end stop gives the rigid coupling's results exactly."""
    calm = ["road_profile.sine_amplitude_m=0.001"]
    rigid, limited = drive(1000.0, *calm), drive(1000.0, *calm, LIMITER)
    assert rigid["linkage_end_stop_fraction"] == 0.0
    assert limited == rigid
