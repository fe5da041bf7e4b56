"""The two-track road: each track's PSD, the tracks' coherence against the isotropic-road model,
and the rear wheels on the front wheels' tracks."""

import itertools
import math

import numpy as np
import pytest
from scipy import signal

from suspension_regen.model import iso8608
from suspension_regen.model.two_track import (
    LEFT,
    RIGHT,
    corner_heights_m,
    isotropic_coherence,
    track_psd_m3,
    two_track_road,
)

ROUGHNESS_M3 = iso8608.grade("C").nominal_m3
CUTOFF_PER_M = 0.011
TRACK_M = 1.5
SPACING_M = 0.02


@pytest.fixture(scope="module")
def road():
    return two_track_road(ROUGHNESS_M3, CUTOFF_PER_M, TRACK_M, 10000.0, seed=4, spacing_m=SPACING_M)


def octave_bands(low, high):
    edges = low * 2.0 ** np.arange(0, math.log2(high / low) + 1)
    return list(itertools.pairwise(edges))


def test_each_track_has_the_iso_8608_psd(road):
    for track in (LEFT, RIGHT):
        n, measured = signal.welch(road.heights_m[track], fs=1.0 / SPACING_M, nperseg=1 << 14)
        for low, high in octave_bands(0.04, 10.0):
            band = (n >= low) & (n < high)
            ratio = measured[band].mean() / track_psd_m3(n[band], ROUGHNESS_M3, CUTOFF_PER_M).mean()
            assert 0.8 < ratio < 1.25, (track, low, ratio)


def test_the_tracks_coherence_is_the_isotropic_roads(road):
    n, measured = signal.coherence(
        road.heights_m[LEFT], road.heights_m[RIGHT], fs=1.0 / SPACING_M, nperseg=1 << 13
    )
    model = isotropic_coherence(n, TRACK_M, CUTOFF_PER_M) ** 2
    compared = 0
    for low, high in octave_bands(0.02, 1.28):
        band = (n >= low) & (n < high)
        assert measured[band].mean() == pytest.approx(model[band].mean(), abs=0.06), low
        compared += 1
    assert compared >= 6
    assert model[n > 2.0].max() < 1e-3 and measured[n > 2.0].mean() < 0.02


def test_the_coherence_model_has_its_limits():
    n = np.array([0.0, 1e-4, 0.05, 0.2, 1.0])
    rho = isotropic_coherence(n, TRACK_M, 0.0)
    assert rho[0] == 1.0 and rho[1] == pytest.approx(1.0, abs=1e-3)
    assert np.all(np.diff(rho) < 0.0) and rho[-1] < 1e-3
    u = 2.0 * math.pi * TRACK_M * 0.2
    from scipy.special import k1

    assert rho[3] == pytest.approx(u * k1(u), rel=1e-12)


def test_a_rear_wheel_reads_the_front_wheels_track_a_wheelbase_later():
    """Under a speed that changes every step the rear wheels meet the front wheels' heights
    exactly when they reach the front wheels' distance, a wheelbase later."""
    wheelbase_m, step_m = 2.7, 0.01
    road = two_track_road(ROUGHNESS_M3, CUTOFF_PER_M, TRACK_M, 200.0, 2, behind_m=wheelbase_m)
    advance = 1 + np.arange(3000) % 7
    travelled = np.cumsum(advance)
    heights = corner_heights_m(road, travelled * step_m, wheelbase_m)
    at = {int(k): index for index, k in enumerate(travelled)}
    behind = round(wheelbase_m / step_m)
    matched = 0
    for index, k in enumerate(travelled):
        earlier = at.get(int(k) - behind)
        if earlier is None:
            continue
        matched += 1
        assert heights[2, index] == pytest.approx(heights[0, earlier], abs=1e-12)
        assert heights[3, index] == pytest.approx(heights[1, earlier], abs=1e-12)
    assert matched > 500
    assert not np.allclose(heights[0], heights[1])


def test_the_same_seed_gives_the_same_road_and_bad_sizes_are_refused():
    a = two_track_road(ROUGHNESS_M3, CUTOFF_PER_M, TRACK_M, 50.0, 3)
    b = two_track_road(ROUGHNESS_M3, CUTOFF_PER_M, TRACK_M, 50.0, 3)
    assert np.array_equal(a.heights_m, b.heights_m)
    with pytest.raises(ValueError, match="track width"):
        two_track_road(ROUGHNESS_M3, CUTOFF_PER_M, 0.0, 50.0, 3)
    with pytest.raises(ValueError, match="outside the road"):
        a.height_m(LEFT, 60.0)
