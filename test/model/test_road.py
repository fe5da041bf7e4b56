"""Road generators: ISO 8608 PSD (the convention trap), reproducibility, shapes."""

import math

import numpy as np
import pytest
from scipy.signal import welch

from suspension_regen.model import iso8608
from suspension_regen.model.road import (
    GRID_SPACING_M,
    EventRoad,
    RandomRoad,
    RoadSegment,
    SineRoad,
    SweepRoad,
    contact_gain,
    contact_points,
    stationary_height_variance_m2,
)

CUTOFF = 0.011


def drive(road, steps):
    samples = [road.step() for _ in range(steps)]
    return np.array([s.height_m for s in samples]), samples


@pytest.mark.parametrize(
    ("letter", "speed_mps", "period_s"),
    [("A", 10.0, 0.002), ("C", 20.0, 0.001), ("E", 30.0, 0.002)],
)
def test_generated_psd_recovers_requested_grade(letter, speed_mps, period_s):
    """Welch estimate of a long profile, mapped to spatial frequency, gives Gq(n0) within 15 %."""
    roughness = iso8608.grade(letter).nominal_m3
    road = RandomRoad(
        [RoadSegment(roughness, math.inf, speed_mps)], CUTOFF, seed=11, period_s=period_s
    )
    heights, _ = drive(road, 400_000)
    estimate = iso8608.estimate_roughness_m3(heights, speed_mps * period_s)
    assert estimate == pytest.approx(roughness, rel=0.15)
    assert iso8608.classify(estimate) == letter


def test_height_variance_is_the_filters_stationary_variance():
    roughness = iso8608.grade("C").nominal_m3
    road = RandomRoad([RoadSegment(roughness, math.inf, 20.0)], CUTOFF, seed=5, period_s=0.01)
    heights, _ = drive(road, 400_000)
    assert np.var(heights) == pytest.approx(
        stationary_height_variance_m2(roughness, CUTOFF), rel=0.1
    )


def test_same_seed_same_road_other_seed_other_road():
    def heights(seed):
        road = RandomRoad([RoadSegment(64e-6, math.inf, 11.0)], CUTOFF, seed=seed, period_s=0.001)
        return drive(road, 20_000)[0]

    first, again, other = heights(7), heights(7), heights(8)
    assert np.array_equal(first, again)
    assert not np.allclose(first, other)
    assert np.corrcoef(first, other)[0, 1] < 0.5


def test_variable_road_switches_grade_and_speed_at_segment_ends():
    segments = [
        RoadSegment(16e-6, 100.0, 10.0),
        RoadSegment(4096e-6, 200.0, 20.0),
        RoadSegment(256e-6, 50.0, 5.0),
    ]
    road = RandomRoad(segments, CUTOFF, seed=2, period_s=0.01)
    _, samples = drive(road, 5000)
    speeds = np.array([s.speed_mps for s in samples])
    distance = np.array([s.distance_m for s in samples])
    assert np.all(speeds[distance < 100.0] == 10.0)
    assert np.all(speeds[(distance >= 100.0 + 0.2) & (distance < 300.0)] == 20.0)
    assert np.all(speeds[distance >= 300.0 + 0.2] == 5.0)
    assert np.all(np.diff(distance) > 0)
    times = np.array([s.time_s for s in samples])
    assert times[-1] == pytest.approx(4999 * 0.01)


def test_variable_road_roughness_follows_segments():
    smooth, rough = iso8608.grade("B").nominal_m3, iso8608.grade("E").nominal_m3
    road = RandomRoad(
        [RoadSegment(smooth, 4000.0, 20.0), RoadSegment(rough, math.inf, 20.0)],
        CUTOFF,
        seed=4,
        period_s=0.005,
    )
    heights, samples = drive(road, 100_000)
    distance = np.array([s.distance_m for s in samples])
    spacing = 20.0 * 0.005
    first = iso8608.estimate_roughness_m3(heights[distance < 4000.0], spacing)
    second = iso8608.estimate_roughness_m3(heights[distance > 4500.0], spacing)
    assert iso8608.classify(first) == "B"
    assert iso8608.classify(second) == "E"


def test_sine_road():
    road = SineRoad(0.02, 2.0, 0.0, 0.001)
    heights, samples = drive(road, 1000)
    t = np.arange(1000) * 0.001
    assert np.allclose(heights, 0.02 * np.sin(2 * np.pi * 2.0 * t))
    assert samples[-1].distance_m == 0.0


def test_sweep_road_frequency_rises_linearly():
    road = SweepRoad(0.01, 1.0, 11.0, 10.0, 1.0, 0.0005)
    heights, _ = drive(road, 20_000)
    crossings = np.flatnonzero(np.diff(np.signbit(heights)))
    t = crossings * 0.0005
    instantaneous_hz = 0.5 / np.diff(t)
    expected_hz = 1.0 + (t[:-1] + t[1:]) / 2.0
    assert np.allclose(instantaneous_hz, expected_hz, rtol=0.02)
    assert np.max(np.abs(heights)) == pytest.approx(0.01, rel=1e-3)


@pytest.mark.parametrize("height", [0.05, -0.08])
def test_event_road_is_a_raised_cosine_at_its_position(height):
    road = EventRoad(height, 0.5, 10.0, 5.0, 0.001)
    heights, samples = drive(road, 4000)
    distance = np.array([s.distance_m for s in samples])
    assert np.all(heights[(distance < 10.0) | (distance > 10.5)] == 0.0)
    assert heights[np.argmin(np.abs(distance - 10.25))] == pytest.approx(height, rel=1e-3)
    assert np.all(np.sign(heights[heights != 0.0]) == np.sign(height))


def _road_over_distance(period_s, speed_mps, steps, contact_length_m=0.15, seed=42):
    road = RandomRoad(
        [RoadSegment(iso8608.grade("C").nominal_m3, math.inf, speed_mps)],
        CUTOFF,
        seed=seed,
        period_s=period_s,
        contact_length_m=contact_length_m,
    )
    _, samples = drive(road, steps)
    return np.array([s.distance_m for s in samples]), np.array([s.height_m for s in samples])


def test_a_random_road_is_a_function_of_distance_whatever_the_rate_and_speed():
    """The same seed gives the same road at 1 kHz and 8 kHz, and at 60 and 36 km/h: the heights
    at the same distances agree to rounding (issue 29: the road used to be filtered in time)."""
    coarse_m, coarse = _road_over_distance(0.001, 16.7, 20_000)
    fine_m, fine = _road_over_distance(0.000125, 16.7, 160_000)
    slow_m, slow = _road_over_distance(0.001, 10.0, 33_000)
    scale = np.std(coarse)
    assert scale > 0.005
    assert np.max(np.abs(np.interp(coarse_m, fine_m, fine) - coarse)) < 1e-9 * scale
    reach = coarse_m < slow_m[-1]
    assert np.max(np.abs(np.interp(coarse_m[reach], slow_m, slow) - coarse[reach])) < 1e-9 * scale


def test_the_contact_length_averages_the_road_as_a_rigid_tread_band():
    """From the same draws, the PSD of the averaged road over the point follower's is
    ``sinc^2(n L)`` (the tyre's enveloping, the road's upper band limit), within 10 % where it is
    above a tenth."""
    spacing = 0.02
    _, point = _road_over_distance(0.001, 20.0, 400_000, contact_length_m=0.0)
    _, averaged = _road_over_distance(0.001, 20.0, 400_000, contact_length_m=0.15)
    n, point_psd = welch(point, fs=1.0 / spacing, nperseg=4096)
    _, averaged_psd = welch(averaged, fs=1.0 / spacing, nperseg=4096)
    band = (n > 0.3) & (contact_gain(n, 0.15) ** 2 > 0.1)
    assert np.count_nonzero(band) > 50
    ratio = averaged_psd[band] / point_psd[band]
    assert ratio == pytest.approx(contact_gain(n[band], 0.15) ** 2, rel=0.1)
    assert contact_points(0.15) * GRID_SPACING_M == pytest.approx(0.15)


def test_a_retuned_road_carries_on_from_where_it_is():
    """A live change of grade keeps the road already under the tyre and lays the one ahead
    anew: the heights before the change are those of the untouched road, the profile stays
    continuous, and the road ahead is rougher."""
    steps = 20_000
    untouched = RandomRoad(
        [RoadSegment(iso8608.grade("B").nominal_m3, math.inf, 20.0)], CUTOFF, 3, 0.001, 0.15
    )
    heights_before = drive(untouched, steps)[0]
    road = RandomRoad(
        [RoadSegment(iso8608.grade("B").nominal_m3, math.inf, 20.0)], CUTOFF, 3, 0.001, 0.15
    )
    first = drive(road, steps // 2)[0]
    road.retune(iso8608.grade("E").nominal_m3, 20.0)
    second = drive(road, steps // 2)[0]
    assert np.array_equal(first, heights_before[: steps // 2])
    assert abs(second[0] - first[-1]) < 0.002
    assert np.std(np.diff(second)) > 4.0 * np.std(np.diff(first))
