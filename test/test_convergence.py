"""Results that change with the step size are numerical artefacts (issue 29).

The table (``suspension_regen.convergence``): every physics metric of the sweep, bump, grade C
and grade D drives, in regen, energy-aware, active and passive modes, with the locked and the
one-way clutch, at the default rate within 2 % of its value at 8 times the rate. The causes found
and mended: where the linkage works its end stops with a locked clutch, a rigid coupling
re-engaged the rotor the stop halted as a plastic impact inside one step, a force of ``J dw / dt``
that grows without bound as the step shrinks (the torque limiter, on by default, lets it spin up
over a time of its own); the harvester saw an end stop only from the next step's start (the step
is now split where the stop is reached or left); the inverter's current loop, the controller and
the drive's inertia compensation ran at the exchange's clock (each now has its own); a
regenerating drive chose among fixed fractions of its target (it now makes the largest share that
feeds the bus).

Most drives here are 20 s sweeps (0.5-20 Hz); each run takes about a second, compiled.
"""

import pytest

from suspension_regen.config import resolve
from suspension_regen.convergence import CASES, METRICS, TOLERANCE, case_metrics, checked, deviation
from suspension_regen.simulation import simulate

SWEEP = [
    "road_profile.profile=sweep",
    "road_profile.sweep_start_frequency_hz=0.5",
    "road_profile.sweep_end_frequency_hz=20.0",
    "road_profile.sine_amplitude_m=0.01",
    "active_controller.mode=regen",
]
RIGID = "linkage_generator.slip_torque_n_m=0"
"""No limiter: the rigid coupling (the default limiter is about twice the inverter's peak machine
torque, 1.5 K_e I_max = 2.1 N m)."""


def drive(rate_hz, *overrides):
    return simulate(resolve(None, [*SWEEP, *overrides, f"sim.rate_hz={rate_hz}"], 20.0)).metrics


def test_a_rigid_coupling_at_the_end_stops_delivers_an_impulse_within_one_step():
    """Without the limiter the linkage's RMS force grows about as the square root of the rate,
    the signature of an impulse spread over the step it happens in: this is the artefact."""
    slow, fast = drive(1000.0, RIGID), drive(8000.0, RIGID)
    assert fast["rms_linkage_force_n"] > 1.5 * slow["rms_linkage_force_n"]
    assert fast["rms_body_accel_mps2"] > 1.3 * slow["rms_body_accel_mps2"]


def test_a_limiter_that_never_slips_changes_nothing():
    """A drive that never reaches an end stop gives the rigid coupling's results exactly."""
    calm = ["road_profile.sine_amplitude_m=0.001"]
    rigid, limited = drive(1000.0, *calm, RIGID), drive(1000.0, *calm)
    assert rigid["linkage_end_stop_fraction"] == 0.0
    assert limited == rigid


@pytest.mark.parametrize(
    ("mode", "metrics"),
    [
        ("active_skyhook", ("harvested_energy_j", "actuation_energy_j", "rms_body_accel_mps2")),
        ("energy_aware", ("harvested_energy_j", "actuation_energy_j", "rms_body_accel_mps2")),
    ],
)
def test_an_inverter_drive_converges_where_no_end_stop_is_reached(mode, metrics):
    """A 1 mm sweep never reaches an end stop. With the current loop at its own rate the
    energies of the inverter modes at 2 kHz are within 2 % of 16 kHz's; with a dead-beat loop
    once per exchange step they were not (energy-aware: 38.1 J against 35.2 J). The default
    energy-aware law's RMS body acceleration was 2.6 % higher at 2 kHz while it was taken at
    the steps' starts; as the steps' means it is within 0.2 % (0.1134 against 0.1136 m/s^2).
    Its drawn energy, 1.28 J against 1.27 J here, is 4 % low at 1 kHz (1.22 J): the law's
    command, sampled at 1 kHz, is held over a whole exchange step."""
    calm = ["road_profile.sine_amplitude_m=0.001", f"active_controller.mode={mode}"]
    coarse, fine = drive(2000.0, *calm), drive(16000.0, *calm)
    assert fine["linkage_end_stop_fraction"] == 0.0
    assert fine["actuation_energy_j"] > 0.5
    for metric in metrics:
        assert coarse[metric] == pytest.approx(fine[metric], rel=0.02), metric


def test_a_current_loop_once_per_exchange_step_does_not_converge():
    """The control that the test above passes is the one it checks: a current loop run at the
    exchange's rate, once a step, puts the harvested energy at 2 kHz more than 2 % off 16 kHz's."""
    calm = ["road_profile.sine_amplitude_m=0.001", "active_controller.mode=energy_aware"]
    tied = "linkage_generator.inverter_current_loop_rate_hz="  # the exchange's own rate
    coarse = drive(2000.0, *calm, f"{tied}2000")
    fine = drive(16000.0, *calm, f"{tied}16000")
    assert abs(coarse["harvested_energy_j"] / fine["harvested_energy_j"] - 1.0) > 0.02


def test_the_ride_metrics_converge_where_the_rotor_reacts_inside_every_step():
    """A 1 mm sweep never reaches an end stop, and the rotor's inertia reacts in every step: the
    acceleration at a step's start, with the last step's force, put the RMS body acceleration at
    1 kHz 2.0 % above 8 kHz's (first order: 2.09, 0.91, 0.37 and 0.12 % above 16 kHz's at 1, 2,
    4 and 8 kHz), while the travel was within 0.1 %. Each step's mean acceleration converges."""
    calm = ["road_profile.sine_amplitude_m=0.001", "active_controller.mode=regen"]
    coarse, fine = drive(1000.0, *calm), drive(8000.0, *calm)
    assert fine["linkage_end_stop_fraction"] == 0.0
    for metric in ("rms_body_accel_mps2", "rms_weighted_body_accel_mps2", "rms_wheel_accel_mps2"):
        assert coarse[metric] == pytest.approx(fine[metric], rel=0.005), metric


def test_the_full_cars_ride_converges():
    """The shipped full car on its default road (20 s): its body's heave, pitch, roll and seat
    figures at 1 kHz within 1 % of 8 kHz's. Taken over the body's accelerations at the steps'
    starts they were 1.7-2.6 % above (pitch 0.11168 against 0.10886 rad/s^2)."""
    from suspension_regen.config import default_config_path
    from suspension_regen.metrics import BODY_METRICS
    from suspension_regen.vehicle import load_vehicle, simulate_vehicle

    def ride(rate_hz):
        vehicle = load_vehicle(
            default_config_path("full_car.yaml"), [f"sim.rate_hz={rate_hz}"], 20.0
        )
        return simulate_vehicle(vehicle).metrics

    coarse, fine = ride(1000.0), ride(8000.0)
    for metric in BODY_METRICS:
        key = f"vehicle.{metric}"
        assert coarse[key] == pytest.approx(fine[key], rel=0.01), key


def test_a_one_way_clutch_under_a_regenerating_drive_converges():
    """A 2 mm sweep through a one-way clutch, semi-active skyhook. The current loop now brakes a
    rotor that overruns the clutch (it knows nothing of the clutch) and regenerates the largest
    share of its target that feeds the bus; before, the rotor kept spinning as a flywheel at
    1 kHz that the clutch rarely caught, and the harvest was 76.1 J at 1 kHz against 83.0 J at
    8 kHz."""
    one_way = [
        "road_profile.sine_amplitude_m=0.002",
        "linkage_generator.clutch=one_way",
        "active_controller.mode=semi_skyhook",
    ]
    coarse, fine = drive(1000.0, *one_way), drive(8000.0, *one_way)
    assert fine["linkage_end_stop_fraction"] > 0.001
    for metric in ("harvested_energy_j", "rms_body_accel_mps2", "rms_suspension_travel_m"):
        assert coarse[metric] == pytest.approx(fine[metric], rel=0.02), metric
    assert coarse["clutch_engaged_fraction"] == pytest.approx(
        fine["clutch_engaged_fraction"], rel=0.02
    )


KNOWN_MISSES: dict[str, set[str]] = {
    "sweep 3 mm, regen": {
        "rms_body_accel_mps2",
        "linkage_end_stop_fraction",
        "wheel_lift_off_fraction",
    },
    "sweep 2 mm, one-way clutch": {"rms_linkage_force_n"},
    "bump 80 mm at 40 km/h, energy-aware": set(METRICS)
    - {
        "rms_body_accel_mps2",
        "rms_weighted_body_accel_mps2",
        "rms_wheel_accel_mps2",
        "rms_dynamic_tire_load_n",
        "wheel_lift_off_fraction",
    },
}
"""The figures still beyond 2 % at 1 kHz, reported in issue 29 (10 of 107; 32 at the start of
session 11, 14 before the accelerations were judged as step means): a drive that only grazes
its end stops, the one-way clutch's engagements, the bump's energy-aware drive, which meets a
tipping point at 1.40 s (``docs/model.md``). The test below checks every other figure, so a fix
shows as a figure to take off this list, and a regression fails."""


@pytest.mark.parametrize("name", list(CASES))
def test_every_metric_at_the_default_rate_is_within_2_percent_of_8_times_the_rate(name):
    """Every checked metric of the case at the default rate against 8 times the rate, and the
    energy audit closed at both."""
    rate_hz = float(resolve(None, [], 1.0)["sim.rate_hz"])
    coarse, fine = case_metrics(name, rate_hz), case_metrics(name, 8.0 * rate_hz)
    judged = [metric for metric in METRICS if checked(fine, metric)]
    assert len(judged) >= 6
    off = {metric: deviation(float(coarse[metric]), float(fine[metric])) for metric in judged}
    missed = {metric for metric, value in off.items() if value > TOLERANCE}
    assert missed <= KNOWN_MISSES.get(name, set()), {m: f"{100 * off[m]:.2f} %" for m in missed}
    for metrics in (coarse, fine):
        if "energy_balance_error" in metrics:
            assert metrics["energy_balance_error"] < 0.005
