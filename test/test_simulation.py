"""The offline runner against theory: damper power, Lyapunov covariance, frequency response."""

import math

import numpy as np
import pytest

from suspension_regen.blocks import KMH_TO_MPS, quarter_car_parameters
from suspension_regen.config import resolve
from suspension_regen.model import iso8608
from suspension_regen.model.theory import (
    damper_power_ceiling_w,
    frequency_response,
    stationary_response,
)
from suspension_regen.simulation import simulate

COMPACT = {
    "body_mass_kg": 250.0,
    "wheel_mass_kg": 35.0,
    "spring_stiffness_n_per_m": 16000.0,
    "damping_n_s_per_m": 1000.0,
    "tire_stiffness_n_per_m": 160000.0,
}
HEAVY = {
    "body_mass_kg": 400.0,
    "wheel_mass_kg": 60.0,
    "spring_stiffness_n_per_m": 30000.0,
    "damping_n_s_per_m": 2000.0,
    "tire_stiffness_n_per_m": 250000.0,
}


def run(car=None, **keys):
    overrides = ["active_controller.mode=passive"] + [
        f"quarter_car.{k}={v!r}" for k, v in (car or {}).items()
    ]
    overrides += [
        f"{k.replace('__', '.')}={v!r}" if not isinstance(v, str) else f"{k.replace('__', '.')}={v}"
        for k, v in keys.items()
    ]
    return simulate(resolve(None, overrides))


@pytest.mark.parametrize(
    ("car", "letter", "speed_kmh"),
    [(COMPACT, "C", 72.0), (HEAVY, "E", 36.0), (HEAVY, "B", 100.0)],
)
def test_passive_damper_power_matches_zuo_zhang(car, letter, speed_kmh):
    """Mean damper power is pi^2 k_t Gq(n0) n0^2 v whatever the car (within 10 %), on the road the
    theory assumes: a point follower (the contact length's averaging takes power off the top)."""
    result = run(
        car,
        road_profile__grade=letter,
        road_profile__speed_kmh=speed_kmh,
        road_profile__contact_length_m=0.0,
        sim__rate_hz=500.0,
        sim__duration_s=400.0,
        road_profile__seed=21,
    )
    expected = damper_power_ceiling_w(
        car["tire_stiffness_n_per_m"], iso8608.grade(letter).nominal_m3, speed_kmh * KMH_TO_MPS
    )
    assert result.metrics["mean_damper_power_w"] == pytest.approx(expected, rel=0.10)
    assert result.metrics["damper_power_ceiling_w"] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("car", "letter", "speed_kmh", "rate_hz"),
    [(COMPACT, "C", 54.0, 1000.0), (HEAVY, "D", 90.0, 500.0)],
)
def test_stationary_rms_matches_lyapunov(car, letter, speed_kmh, rate_hz):
    result = run(
        car,
        road_profile__grade=letter,
        road_profile__speed_kmh=speed_kmh,
        road_profile__contact_length_m=0.0,
        sim__rate_hz=rate_hz,
        sim__duration_s=600.0,
        road_profile__seed=3,
    )
    theory = stationary_response(
        quarter_car_parameters(result.config),
        iso8608.grade(letter).nominal_m3,
        speed_kmh * KMH_TO_MPS,
        0.011,
    )
    metrics = result.metrics
    assert metrics["rms_body_accel_mps2"] == pytest.approx(theory.rms_body_accel_mps2, rel=0.10)
    assert metrics["rms_suspension_travel_m"] == pytest.approx(
        theory.rms_suspension_travel_m, rel=0.10
    )
    assert metrics["rms_tire_deflection_m"] == pytest.approx(theory.rms_tire_deflection_m, rel=0.10)
    assert metrics["mean_damper_power_w"] == pytest.approx(theory.mean_damper_power_w, rel=0.10)
    assert metrics["road_grade_estimate"] == letter


def _amplitude(signal, t, frequency_hz):
    basis = np.column_stack(
        [np.sin(2 * np.pi * frequency_hz * t), np.cos(2 * np.pi * frequency_hz * t)]
    )
    coefficients, *_ = np.linalg.lstsq(basis, signal, rcond=None)
    return math.hypot(*coefficients)


@pytest.mark.parametrize("frequency_hz", [1.0, 1.49, 4.0, 11.0])
def test_sine_steady_state_matches_frequency_response(frequency_hz):
    """The linear response, on a sine small enough that the tyre never leaves the road (at
    wheel hop, 1 cm would throw the wheel into the air; the unilateral tyre is tested apart).
    """
    params = quarter_car_parameters(resolve(None, ["active_controller.mode=passive"]))
    tire_per_m = abs(frequency_response(params, frequency_hz).tire_deflection_per_m)
    amplitude_m = min(
        0.01, 0.5 * params.static_tire_load_n / (params.tire_stiffness_n_per_m * tire_per_m)
    )
    result = run(
        road_profile__profile="sine",
        road_profile__sine_frequency_hz=frequency_hz,
        road_profile__sine_amplitude_m=amplitude_m,
        sim__duration_s=30.0,
    )
    trace = result.trace
    cycles = math.floor(10.0 * frequency_hz)
    steady = trace["time_s"] >= trace["time_s"][-1] - cycles / frequency_hz
    t = trace["time_s"][steady]
    response = frequency_response(quarter_car_parameters(result.config), frequency_hz)
    for column, expected in [
        ("body_accel_mps2", response.body_accel_per_m),
        ("suspension_travel_m", response.suspension_travel_per_m),
        ("tire_deflection_m", response.tire_deflection_per_m),
    ]:
        measured = _amplitude(trace[column][steady], t, frequency_hz)
        assert measured == pytest.approx(abs(expected) * amplitude_m, rel=0.01), column
    assert result.metrics["wheel_lift_off_fraction"] == 0.0


def test_same_seed_same_run_other_seed_other_run():
    first = run(road_profile__seed=5, sim__duration_s=20.0)
    again = run(road_profile__seed=5, sim__duration_s=20.0)
    other = run(road_profile__seed=6, sim__duration_s=20.0)
    for column in ("height_m", "body_accel_mps2", "tire_deflection_m"):
        assert np.array_equal(first.trace[column], again.trace[column])
        assert not np.allclose(first.trace[column], other.trace[column])
    assert first.metrics == again.metrics
    assert first.metrics["rms_body_accel_mps2"] != other.metrics["rms_body_accel_mps2"]


def test_bump_lifts_wheel_then_body_and_settles():
    result = run(
        road_profile__profile="bump",
        road_profile__speed_kmh=18.0,
        road_profile__event_height_m=0.04,
        road_profile__event_length_m=2.0,
        sim__duration_s=8.0,
    )
    trace = result.trace
    assert np.max(trace["height_m"]) == pytest.approx(0.04, rel=1e-3)
    assert (
        np.argmax(trace["height_m"])
        < np.argmax(trace["wheel_position_m"])
        < np.argmax(trace["body_position_m"])
    )
    assert 0.25 * 0.04 < np.max(trace["body_position_m"]) < 1.5 * 0.04
    assert abs(trace["body_position_m"][-1]) < 1e-3
    assert result.metrics["grade"] is None


def test_variable_road_reports_its_segments_and_mean_speed():
    result = run(
        road_profile__profile="variable",
        road_profile__segment_grades="[A, D]",
        road_profile__segment_lengths_m="[100.0, 100.0]",
        road_profile__segment_speeds_kmh="[36.0, 72.0]",
        sim__duration_s=20.0,
    )
    metrics = result.metrics
    assert metrics["grade"] == "A,D"
    assert 36.0 < metrics["speed_kmh"] < 72.0
    assert metrics["distance_m"] == pytest.approx(100.0 + 20.0 * (20.0 - 10.0), rel=1e-3)


def test_a_run_that_does_not_keep_its_trace_gives_the_same_metrics_and_blocks():
    """Metrics accumulated block by block equal those of the kept trace; the blocks handed on are
    the trace, in order."""
    config = resolve(None, ["road_profile.grade=C"], 9.0)
    kept = simulate(config)
    blocks: list[dict[str, np.ndarray]] = []
    streamed = simulate(config, keep_trace=False, on_block=blocks.append)
    assert streamed.trace["time_s"].size == 0 and len(blocks) == 3
    for name, column in kept.trace.items():
        assert np.array_equal(np.concatenate([block[name] for block in blocks]), column)
    for key, value in kept.metrics.items():
        if isinstance(value, float):
            assert streamed.metrics[key] == pytest.approx(value, rel=1e-12, abs=1e-15), key
        else:
            assert streamed.metrics[key] == value, key
