"""Run metrics accumulated step by step: the same steps give the same metrics however they are
cut into blocks (the monitor gets one message at a time, ``simulate`` thousands, ``evaluate``
whatever the bag holds), and each running figure is the one its definition gives."""

import math

import numpy as np
import pytest

from suspension_regen.config import resolve
from suspension_regen.metrics import (
    BODY_METRICS,
    BodyRide,
    MetricsAccumulator,
    Moments,
    ProfileEstimate,
    flat_metrics,
    uniform_profile,
)
from suspension_regen.model.full_car import BodyParameters
from suspension_regen.simulation import simulate


def test_moments_of_pieces_are_the_moments_of_the_whole():
    values = np.random.default_rng(3).normal(0.4, 2.0, 1001)
    whole, pieces = Moments(), Moments()
    whole.add_array(values)
    for piece in np.array_split(values, 7):
        pieces.add_array(piece)
    pieces.add_array(np.zeros(0))
    assert pieces.count == 1001
    assert pieces.mean == pytest.approx(np.mean(values), rel=1e-12)
    assert pieces.rms == pytest.approx(math.sqrt(np.mean(values**2)), rel=1e-12)
    assert (pieces.largest, pieces.smallest) == (np.max(values), np.min(values))
    assert whole.rms == pytest.approx(pieces.rms, rel=1e-12)
    assert math.isnan(Moments().mean) and math.isnan(Moments().rms)


def _road(samples: int) -> tuple[np.ndarray, np.ndarray]:
    distances = np.arange(samples) * 0.05
    heights = np.cumsum(np.random.default_rng(5).normal(0.0, 1e-4, samples))
    return distances, heights


def test_the_road_estimate_does_not_depend_on_how_the_road_comes():
    distances, heights = _road(60_000)
    at_once, in_pieces = ProfileEstimate(60_000), ProfileEstimate(60_000)
    at_once.add_arrays(distances, heights)
    for start in range(0, 60_000, 997):
        in_pieces.add_arrays(distances[start : start + 997], heights[start : start + 997])
    roughness = at_once.roughness_m3()
    assert roughness is not None and roughness > 0.0
    assert in_pieces.roughness_m3() == pytest.approx(roughness, rel=1e-9)


def test_a_road_that_stops_has_no_estimate_and_no_uniform_profile():
    distances, heights = _road(20_000)
    distances[10_000:] = distances[10_000]
    estimate = ProfileEstimate(20_000)
    estimate.add_arrays(distances, heights)
    assert estimate.roughness_m3() is None
    assert uniform_profile({"distance_m": distances, "height_m": heights}) is None
    moving = uniform_profile({"distance_m": distances[:100], "height_m": heights[:100]})
    assert moving is not None and moving[1] == pytest.approx(0.05)


@pytest.mark.parametrize("mode", ["passive", "semi_skyhook"])
def test_a_run_fed_in_blocks_of_any_size_gives_simulates_metrics(mode):
    config = resolve(None, ["sim.duration_s=3.0", f"active_controller.mode={mode}"])
    result = simulate(config)
    accumulator = MetricsAccumulator(config)
    steps = len(result.trace["distance_m"])
    for start in range(0, steps, 333):
        accumulator.add_trace(
            {name: column[start : start + 333] for name, column in result.trace.items()}
        )
    metrics = accumulator.metrics(result.audit, None, None)
    for key, value in result.metrics.items():
        if isinstance(value, float) and key not in ("wheel_air_time_s", "end_stop_time_s"):
            assert metrics[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key


def test_the_accelerations_judged_are_each_steps_mean():
    """``rms_body_accel_mps2`` and ``rms_wheel_accel_mps2`` are the RMS of ``(v[k+1] - v[k]) f_s``
    over a run's ``n - 1`` steps, not of the trace's accelerations at the steps' starts (which
    the last step's force gives)."""
    config = resolve(None, ["sim.duration_s=3.0", "active_controller.mode=regen"])
    result = simulate(config)
    rate_hz = float(config["sim.rate_hz"])
    for metric, velocity, sampled in (
        ("rms_body_accel_mps2", "body_velocity_mps", "body_accel_mps2"),
        ("rms_wheel_accel_mps2", "wheel_velocity_mps", "wheel_accel_mps2"),
    ):
        means = np.diff(result.trace[velocity]) * rate_hz
        assert result.metrics[metric] == pytest.approx(math.sqrt(np.mean(means**2)), rel=1e-12)
        at_starts = math.sqrt(np.mean(result.trace[sampled] ** 2))
        assert abs(result.metrics[metric] / at_starts - 1.0) > 1e-6, metric


def test_nested_metrics_flatten_to_dotted_keys():
    flat = flat_metrics({"a": 1.0, "energy_audit_j": {"input": 2.0, "residual": 0.5}})
    assert flat == {"a": 1.0, "energy_audit_j.input": 2.0, "energy_audit_j.residual": 0.5}


def test_the_seat_feels_heave_plus_the_pitch_and_roll_at_its_place():
    body = BodyParameters(1400.0, 2000.0, 500.0, 2.6, 1.2, 1.5, 0.4, 0.35)
    ride = BodyRide(body, 1000.0)
    accelerations = np.tile([0.5, 0.2, -0.1], (2000, 1))
    ride.add(accelerations[:700])
    ride.add(accelerations[700:])
    metrics = ride.metrics()
    assert list(metrics) == [f"vehicle.{key}" for key in BODY_METRICS]
    seat = 0.5 + 0.2 * body.seat_ahead_of_cg_m - 0.1 * body.seat_left_of_cg_m
    assert metrics["vehicle.rms_heave_accel_mps2"] == pytest.approx(0.5)
    assert metrics["vehicle.rms_pitch_accel_radps2"] == pytest.approx(0.2)
    assert metrics["vehicle.rms_roll_accel_radps2"] == pytest.approx(0.1)
    assert metrics["vehicle.rms_seat_accel_mps2"] == pytest.approx(abs(seat))
