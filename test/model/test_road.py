"""Road generators: ISO 8608 PSD (the convention trap), reproducibility, shapes."""

import math

import numpy as np
import pytest

from suspension_regen.model import iso8608
from suspension_regen.model.road import (
    EventRoad,
    RandomRoad,
    RoadSegment,
    SineRoad,
    SweepRoad,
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
