"""Three-bar hyperboloid linkage: platform height against disc angle (paper section 3, Eq. 18-31).

Three rods of length ``l`` join anchors at radius ``r`` on a rotating disc to anchors
at the same radius on the lifting platform. With a disc anchor straight below its
platform anchor at angle zero, turning the disc by ``alpha`` sets the platform height

    H(alpha) = sqrt(l^2 - 4 r^2 sin^2(alpha / 2)),

so the platform drops by ``delta_h = l - H`` (18.76 mm at ``alpha = pi`` for the
prototype, l = 140 mm, r = 35 mm). The rods' waist, ``r |cos(alpha / 2)|``, may not
shrink below the circle on which three rods of diameter D touch, ``D / sqrt(3)``
(paper Fig. 11), which bounds the angle below pi (the "with rod diameter" curve of
Fig. 10). Force and torque are related by virtual work, ``F dH = T d(alpha)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from suspension_regen.model.compiled import kernel


@kernel
def platform_height_m(rod_length_m: float, anchor_radius_m: float, angle_rad: float) -> float:
    """``H(alpha) = sqrt(l^2 - 4 r^2 sin^2(alpha / 2))`` (compiled)."""
    return math.sqrt(
        rod_length_m * rod_length_m
        - 4.0 * anchor_radius_m * anchor_radius_m * math.sin(0.5 * angle_rad) ** 2
    )


@kernel
def disc_angle_for_height_rad(
    rod_length_m: float, anchor_radius_m: float, height_m: float
) -> float:
    """The disc angle in [0, pi] of a platform height within reach (compiled)."""
    half_chord = math.sqrt(max(rod_length_m * rod_length_m - height_m * height_m, 0.0)) / (
        2.0 * anchor_radius_m
    )
    return 2.0 * math.asin(min(half_chord, 1.0))


@kernel
def angle_per_height_rad_per_m(
    rod_length_m: float, anchor_radius_m: float, angle_rad: float
) -> float:
    """``d(alpha)/dH = -H / (r^2 sin(alpha))`` (compiled)."""
    return -platform_height_m(rod_length_m, anchor_radius_m, angle_rad) / (
        anchor_radius_m * anchor_radius_m * math.sin(angle_rad)
    )


@kernel
def angle_curvature_rad_per_m2(
    rod_length_m: float, anchor_radius_m: float, angle_rad: float
) -> float:
    """``d2(alpha)/dH2`` (compiled)."""
    r2 = anchor_radius_m * anchor_radius_m
    sine = math.sin(angle_rad)
    first = angle_per_height_rad_per_m(rod_length_m, anchor_radius_m, angle_rad)
    height = platform_height_m(rod_length_m, anchor_radius_m, angle_rad)
    return -1.0 / (r2 * sine) + height * math.cos(angle_rad) * first / (r2 * sine * sine)


@dataclass(frozen=True)
class LinkageGeometry:
    """Rod length, anchor radius and rod diameter of the three-bar linkage."""

    rod_length_m: float
    anchor_radius_m: float
    rod_diameter_m: float
    rod_count: int = 3

    def __post_init__(self) -> None:
        if not 0.0 < 2.0 * self.anchor_radius_m < self.rod_length_m:
            raise ValueError(
                f"anchor radius {self.anchor_radius_m} m must be positive and below half the rod"
                f" length {self.rod_length_m} m (the rods would have to stretch)"
            )

    def height_m(self, angle_rad: float) -> float:
        """Platform height above the disc at disc angle ``angle_rad``."""
        return float(platform_height_m(self.rod_length_m, self.anchor_radius_m, angle_rad))

    def drop_m(self, angle_rad: float) -> float:
        """How far the platform has dropped from its highest position, ``l - H``."""
        return self.rod_length_m - self.height_m(angle_rad)

    def angle_rad(self, height_m: float) -> float:
        """Disc angle in [0, pi] that puts the platform at ``height_m`` (inverse of
        :meth:`height_m`).

        Raises:
            ValueError: the height is outside what the rods can reach.
        """
        rod, r = self.rod_length_m, self.anchor_radius_m
        lowest = math.sqrt(rod * rod - 4.0 * r * r)
        if not lowest - 1e-12 <= height_m <= rod + 1e-12:
            raise ValueError(
                f"platform height {height_m} m is outside the linkage's reach [{lowest}, {rod}] m"
            )
        return float(disc_angle_for_height_rad(rod, r, height_m))

    def angle_per_height_rad_per_m(self, angle_rad: float) -> float:
        """Velocity ratio ``d(alpha)/dH = -H / (r^2 sin(alpha))``; singular at 0 and pi (dead
        points).
        """
        return float(angle_per_height_rad_per_m(self.rod_length_m, self.anchor_radius_m, angle_rad))

    def angle_curvature_rad_per_m2(self, angle_rad: float) -> float:
        """``d2(alpha)/dH2``, from ``d/dH (-H / (r^2 sin alpha))``."""
        return float(angle_curvature_rad_per_m2(self.rod_length_m, self.anchor_radius_m, angle_rad))

    def interference_angle_rad(self) -> float:
        """Largest disc angle before the rods touch: waist ``r cos(alpha/2)`` equals
        ``D / sqrt(3)``.
        """
        ratio = self.rod_diameter_m / (math.sqrt(3.0) * self.anchor_radius_m)
        return 2.0 * math.acos(min(ratio, 1.0))

    def stroke_m(self, with_rod_diameter: bool = True) -> float:
        """Full platform travel between the highest position and the angle limit (Fig. 10's two
        curves).
        """
        limit = self.interference_angle_rad() if with_rod_diameter else math.pi
        return self.drop_m(limit)


def force_from_torque_n(torque_n_m: float, angle_per_height_rad_per_m: float) -> float:
    """Platform force balancing a disc torque by virtual work, ``F = T d(alpha)/dH``."""
    return torque_n_m * angle_per_height_rad_per_m


def hollow_shaft_torsional_stiffness_n_m_per_rad(
    youngs_modulus_pa: float,
    poisson_ratio: float,
    outer_diameter_m: float,
    inner_diameter_m: float,
    length_m: float,
) -> float:
    """Torsional stiffness ``G I_p / l`` of the paper's imaginary thin-walled cylinder (section
    4.1).

    ``G = E / (2 (1 + mu))`` and ``I_p = pi D^4 (1 - (d/D)^4) / 32``.
    """
    shear_modulus = youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio))
    polar_moment = (
        math.pi * outer_diameter_m**4 * (1.0 - (inner_diameter_m / outer_diameter_m) ** 4) / 32.0
    )
    return shear_modulus * polar_moment / length_m


@dataclass(frozen=True)
class LinkageInstallation:
    """How the linkage sits in the suspension.

    Attributes:
        geometry: the three-bar linkage.
        operating_angle_rad: disc angle at static equilibrium (pre-rotation away from
            the dead points).
        stroke_ratio: platform travel per unit of suspension travel (lever ratio).
        min_angle_rad: end stop toward the upper dead point (full extension).
        max_angle_rad: end stop toward the lower dead point (full compression); at
            most the rod-interference angle.

    The bump stops beyond the end stops act between body and wheel, and the plant integrates
    them (``model.quarter_car.EndStops``, at ``travel_range_m``).
    """

    geometry: LinkageGeometry
    operating_angle_rad: float
    stroke_ratio: float
    min_angle_rad: float
    max_angle_rad: float

    def __post_init__(self) -> None:
        upper = self.geometry.interference_angle_rad()
        if not 0.0 < self.min_angle_rad < self.operating_angle_rad < self.max_angle_rad <= upper:
            raise ValueError(
                f"angles must satisfy 0 < end stop {math.degrees(self.min_angle_rad):.2f} deg <"
                f" operating {math.degrees(self.operating_angle_rad):.2f} deg < end stop"
                f" {math.degrees(self.max_angle_rad):.2f} deg <= rod interference"
                f" {math.degrees(upper):.2f} deg"
            )

    def travel_m(self, angle_rad: float) -> float:
        """Suspension travel that puts the disc at ``angle_rad``."""
        return (
            self.geometry.height_m(angle_rad) - self.geometry.height_m(self.operating_angle_rad)
        ) / self.stroke_ratio

    @cached_property
    def travel_range_m(self) -> tuple[float, float]:
        """Suspension travel between the end stops: (full compression, full extension)."""
        return self.travel_m(self.max_angle_rad), self.travel_m(self.min_angle_rad)

    def disc_angle_rad(self, suspension_travel_m: float) -> tuple[float, bool]:
        """Disc angle for a suspension travel, and whether an end stop holds it.

        Extension (positive travel) raises the platform and turns the disc toward zero.
        """
        low, high = self.travel_range_m
        if suspension_travel_m >= high:
            return self.min_angle_rad, True
        if suspension_travel_m <= low:
            return self.max_angle_rad, True
        return (
            self.geometry.angle_rad(
                self._operating_height_m + self.stroke_ratio * suspension_travel_m
            ),
            False,
        )

    @cached_property
    def _operating_height_m(self) -> float:
        return self.geometry.height_m(self.operating_angle_rad)

    def angle_per_travel_rad_per_m(self, angle_rad: float) -> float:
        """Disc angle per unit of suspension travel at ``angle_rad``."""
        return self.stroke_ratio * self.geometry.angle_per_height_rad_per_m(angle_rad)

    def angle_curvature_rad_per_m2(self, angle_rad: float) -> float:
        """Second derivative of disc angle with respect to suspension travel at ``angle_rad``."""
        return self.stroke_ratio**2 * self.geometry.angle_curvature_rad_per_m2(angle_rad)
