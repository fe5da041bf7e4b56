"""A two-track ISO 8608 road: the same road under every wheel of a car.

The left and right tracks, a track width ``B`` apart, each have the single-corner road's
one-sided PSD (``model.road``, paper Eq. 10 with the low-frequency cut-off ``n_c``),

    G(n) = Gq(n0) n0^2 / (n^2 + n_c^2),

and they are two parallel lines across one isotropic random surface: a surface whose
two-dimensional spectrum depends on the wavenumber's magnitude only (Robson, "Road surface
description and vehicle response", 1979; Cebon, "Handbook of vehicle-road interaction",
1999). For this PSD (waviness 2) that surface's spectrum is ``S(k) = A (k^2 + n_c^2)^(-3/2)``,
and integrating it across the road gives each track's PSD and the tracks' cross-spectrum,
which is real (no phase) with the coherence

    rho(n) = u K_1(u),    u = 2 pi B sqrt(n^2 + n_c^2),

``K_1`` the modified Bessel function of the second kind: the tracks move together in long
waves (``rho -> 1`` as ``u -> 0``) and independently in waves shorter than the track width.

The profile is synthesised over distance by the spectral method on a fine grid: the left track
from white noise shaped to ``G``, the right one as ``rho`` times the left one's spectrum plus
``sqrt(1 - rho^2)`` times an independent one's, so that both have ``G`` and their coherence is
``rho^2`` (magnitude squared, as ``scipy.signal.coherence`` measures it). A wheel reads its track
at its own distance, linearly interpolated: a rear wheel a wheelbase behind reads the front
wheel's height of a wheelbase earlier, exactly, whatever the speed does in between.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.special import k1

from suspension_regen.model.arrays import FloatArray
from suspension_regen.model.iso8608 import REFERENCE_SPATIAL_FREQUENCY_PER_M
from suspension_regen.model.road import contact_gain

LEFT, RIGHT = 0, 1
"""Tracks of a two-track road."""


def isotropic_coherence(
    spatial_frequency_per_m: npt.ArrayLike, track_width_m: float, cutoff_per_m: float
) -> FloatArray:
    """``rho(n) = u K_1(u)``, the cross-spectrum of two tracks ``track_width_m`` apart over each
    one's PSD (see the module docstring); 1 where ``u = 0``."""
    n = np.asarray(spatial_frequency_per_m, dtype=float)
    u = 2.0 * math.pi * track_width_m * np.sqrt(n * n + cutoff_per_m**2)
    with np.errstate(invalid="ignore", over="ignore"):
        rho = np.where(u > 0.0, u * k1(np.maximum(u, 1e-300)), 1.0)
    return np.asarray(np.clip(np.nan_to_num(rho, nan=0.0), 0.0, 1.0), dtype=np.float64)


def track_psd_m3(
    spatial_frequency_per_m: npt.ArrayLike, roughness_m3: float, cutoff_per_m: float
) -> FloatArray:
    """Each track's one-sided PSD, ``Gq(n0) n0^2 / (n^2 + n_c^2)``."""
    n = np.asarray(spatial_frequency_per_m, dtype=float)
    n0 = REFERENCE_SPATIAL_FREQUENCY_PER_M
    return np.asarray(roughness_m3 * n0 * n0 / (n * n + cutoff_per_m**2), dtype=np.float64)


@dataclass(frozen=True)
class TwoTrackRoad:
    """Heights of both tracks on a grid of distance from ``start_m`` (behind the start, for the
    rear wheels) with spacing ``spacing_m``.

    Attributes:
        start_m: distance of the grid's first point.
        spacing_m: grid spacing.
        heights_m: ``(2, points)``: the left track, the right track.
    """

    start_m: float
    spacing_m: float
    heights_m: FloatArray

    @property
    def end_m(self) -> float:
        """Distance of the grid's last point."""
        return float(self.start_m + self.spacing_m * (self.heights_m.shape[1] - 1))

    def height_m(self, track: int, distance_m: npt.ArrayLike) -> FloatArray:
        """Height of ``track`` (``LEFT`` or ``RIGHT``) at ``distance_m``, linearly interpolated.

        Raises:
            ValueError: a distance outside the grid.
        """
        distance = np.asarray(distance_m, dtype=float)
        if np.any(distance < self.start_m - 1e-9) or np.any(distance > self.end_m + 1e-9):
            raise ValueError(
                f"distance outside the road: it covers {self.start_m:g} to {self.end_m:g} m"
            )
        grid = self.start_m + self.spacing_m * np.arange(self.heights_m.shape[1])
        return np.asarray(np.interp(distance, grid, self.heights_m[track]), dtype=np.float64)


def two_track_road(
    roughness_m3: float,
    cutoff_per_m: float,
    track_width_m: float,
    length_m: float,
    seed: int,
    spacing_m: float = 0.01,
    behind_m: float = 0.0,
    contact_length_m: float = 0.0,
) -> TwoTrackRoad:
    """Synthesise a two-track road ``length_m`` long ahead of the start and ``behind_m`` behind it
    (see the module docstring), as the tyres feel it: averaged over ``contact_length_m``
    (``model.road.contact_gain``, as the single-corner road); the same ``seed`` gives the same
    road.

    Raises:
        ValueError: a length, spacing or track width that is not positive.
    """
    if not (length_m > 0.0 and spacing_m > 0.0 and track_width_m > 0.0 and behind_m >= 0.0):
        raise ValueError(
            "a two-track road needs a positive length, spacing and track width (and a distance"
            " behind the start of zero or more)"
        )
    total = length_m + behind_m
    points = math.ceil(total / spacing_m) + 1
    size = 1 << max(4, math.ceil(math.log2(2 * points)))
    n = np.fft.rfftfreq(size, d=spacing_m)
    density = track_psd_m3(n, roughness_m3, cutoff_per_m)
    density[0] = 0.0
    amplitude = np.sqrt(density * size / (2.0 * spacing_m)) * contact_gain(n, contact_length_m)
    generator = np.random.default_rng(seed)
    shape = (len(n),)

    def white() -> FloatArray:
        spectrum = generator.standard_normal(shape) + 1j * generator.standard_normal(shape)
        return spectrum / math.sqrt(2.0)

    own, other = white(), white()
    rho = isotropic_coherence(n, track_width_m, cutoff_per_m)
    left = amplitude * own
    right = amplitude * (rho * own + np.sqrt(1.0 - rho * rho) * other)
    heights = np.stack([np.fft.irfft(left, size), np.fft.irfft(right, size)])[:, :points]
    return TwoTrackRoad(-behind_m, spacing_m, heights)


def corner_heights_m(
    road: TwoTrackRoad, front_axle_distance_m: npt.ArrayLike, wheelbase_m: float
) -> FloatArray:
    """Heights under the four wheels (``kinds.CORNERS`` order) when the front axle has travelled
    ``front_axle_distance_m``: the left wheels on the left track, the rear ones a wheelbase
    behind the front ones."""
    front = np.asarray(front_axle_distance_m, dtype=float)
    rear = front - wheelbase_m
    return np.stack(
        [
            road.height_m(LEFT, front),
            road.height_m(RIGHT, front),
            road.height_m(LEFT, rear),
            road.height_m(RIGHT, rear),
        ]
    )
