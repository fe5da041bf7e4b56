"""Road excitation: ISO 8608 random roads (fixed or variable), sine, sweep and events.

Every road is stepped at the exchange period: ``step()`` returns the sample at the
current time and advances one period. Random roads are filtered white noise in the
spatial domain (paper Eq. 10 with ``f0 = n_c v``),

    dx_g/ds = -2 pi n_c x_g + 2 pi n0 sqrt(Gq(n0)) w(s),

discretised exactly (an Ornstein-Uhlenbeck step over the distance travelled in one
period) with ``w`` of one-sided unit PSD, so the profile's one-sided PSD is
``Gq(n0) n0^2 / (n^2 + n_c^2)``: ISO 8608 above the cut-off (see MODEL.md section 2,
the convention trap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from suspension_regen.model.iso8608 import REFERENCE_SPATIAL_FREQUENCY_PER_M

_NOISE_CHUNK = 8192


class RoadSample(NamedTuple):
    """Road under the tyre at one exchange step."""

    time_s: float
    distance_m: float
    height_m: float
    speed_mps: float


class Road(Protocol):
    """What every road block offers the runner and the road node."""

    def step(self) -> RoadSample:
        """Return the sample at the current step and advance one exchange period."""
        ...


@dataclass(frozen=True)
class RoadSegment:
    """A stretch of random road of one roughness, driven at one speed.

    The last segment of a road extends without end.
    """

    roughness_m3: float
    length_m: float
    speed_mps: float


def stationary_height_variance_m2(
    roughness_m3: float, cutoff_spatial_frequency_per_m: float
) -> float:
    """Variance of the filtered-white-noise profile, ``pi n0^2 Gq(n0) / (2 n_c)``."""
    n0 = REFERENCE_SPATIAL_FREQUENCY_PER_M
    return math.pi * n0 * n0 * roughness_m3 / (2.0 * cutoff_spatial_frequency_per_m)


class RandomRoad:
    """ISO 8608 random road made of one or more segments, seeded and reproducible."""

    def __init__(
        self,
        segments: list[RoadSegment],
        cutoff_spatial_frequency_per_m: float,
        seed: int,
        period_s: float,
    ) -> None:
        if not segments:
            raise ValueError("a random road needs at least one segment")
        self._segments = list(segments)
        self._ends_m = [*list(np.cumsum([s.length_m for s in segments[:-1]])), math.inf]
        self._cutoff = cutoff_spatial_frequency_per_m
        self._period_s = period_s
        self._rng = np.random.default_rng(seed)
        self._noise: list[float] = []
        self._noise_index = 0
        self._step_index = 0
        self._distance_m = 0.0
        self._segment_index = 0
        self._decay = 0.0
        self._innovation_m = 0.0
        self._configure_segment()
        first = self._segments[0]
        self._height_m = (
            math.sqrt(stationary_height_variance_m2(first.roughness_m3, self._cutoff))
            * self._next_noise()
        )

    @property
    def segment(self) -> RoadSegment:
        """The segment under the tyre now."""
        return self._segments[self._segment_index]

    def _configure_segment(self) -> None:
        segment = self.segment
        travel_m = segment.speed_mps * self._period_s
        self._decay = math.exp(-2.0 * math.pi * self._cutoff * travel_m)
        variance = stationary_height_variance_m2(segment.roughness_m3, self._cutoff)
        self._innovation_m = math.sqrt(variance * (1.0 - self._decay * self._decay))

    def _next_noise(self) -> float:
        if self._noise_index == len(self._noise):
            self._noise = self._rng.standard_normal(_NOISE_CHUNK).tolist()
            self._noise_index = 0
        value = self._noise[self._noise_index]
        self._noise_index += 1
        return value

    def retune(self, roughness_m3: float, speed_mps: float) -> None:
        """Change the roughness and speed of the segment under the tyre from the next step on.

        The height carries on from where it is, so the profile stays continuous.
        """
        current = self._segments[self._segment_index]
        self._segments[self._segment_index] = RoadSegment(roughness_m3, current.length_m, speed_mps)
        self._configure_segment()

    def step(self) -> RoadSample:
        """Return the sample at the current step and advance one exchange period."""
        segment = self._segments[self._segment_index]
        sample = RoadSample(
            self._step_index * self._period_s, self._distance_m, self._height_m, segment.speed_mps
        )
        self._step_index += 1
        self._distance_m += segment.speed_mps * self._period_s
        self._height_m = self._decay * self._height_m + self._innovation_m * self._next_noise()
        if self._distance_m >= self._ends_m[self._segment_index]:
            self._segment_index += 1
            self._configure_segment()
        return sample


class _SteadyRoad:
    """A road driven at constant speed whose height is a function of time and distance."""

    def __init__(self, speed_mps: float, period_s: float) -> None:
        self._speed_mps = speed_mps
        self._period_s = period_s
        self._step_index = 0

    def height_m(self, time_s: float, distance_m: float) -> float:
        """Road height under the tyre at ``time_s``, ``distance_m`` along the road."""
        raise NotImplementedError

    def step(self) -> RoadSample:
        """Return the sample at the current step and advance one exchange period."""
        time_s = self._step_index * self._period_s
        self._step_index += 1
        distance_m = self._speed_mps * time_s
        return RoadSample(time_s, distance_m, self.height_m(time_s, distance_m), self._speed_mps)


class SineRoad(_SteadyRoad):
    """Sine excitation ``A sin(2 pi f t)``: the bench test's crank input."""

    def __init__(
        self, amplitude_m: float, frequency_hz: float, speed_mps: float, period_s: float
    ) -> None:
        super().__init__(speed_mps, period_s)
        self._amplitude_m = amplitude_m
        self._omega = 2.0 * math.pi * frequency_hz

    def height_m(self, time_s: float, distance_m: float) -> float:
        return self._amplitude_m * math.sin(self._omega * time_s)


class SweepRoad(_SteadyRoad):
    """Linear sine sweep from ``start_frequency_hz`` to ``end_frequency_hz`` over
    ``sweep_duration_s``.
    """

    def __init__(
        self,
        amplitude_m: float,
        start_frequency_hz: float,
        end_frequency_hz: float,
        sweep_duration_s: float,
        speed_mps: float,
        period_s: float,
    ) -> None:
        super().__init__(speed_mps, period_s)
        self._amplitude_m = amplitude_m
        self._start_hz = start_frequency_hz
        self._rate_hz_per_s = (end_frequency_hz - start_frequency_hz) / sweep_duration_s

    def height_m(self, time_s: float, distance_m: float) -> float:
        phase = (
            2.0 * math.pi * (self._start_hz * time_s + 0.5 * self._rate_hz_per_s * time_s * time_s)
        )
        return self._amplitude_m * math.sin(phase)


class RecordedRoad:
    """A road driven before: the heights and distances of a recording, one sample per exchange
    step.
    """

    def __init__(self, distances_m: list[float], heights_m: list[float], period_s: float) -> None:
        if len(distances_m) != len(heights_m) or len(distances_m) < 2:
            raise ValueError("a recorded road needs at least two samples of distance and height")
        self._distances_m = distances_m
        self._heights_m = heights_m
        self._period_s = period_s
        self._step_index = 0

    @property
    def samples(self) -> int:
        """Samples recorded (the instants t_0 .. t_N of the recorded run)."""
        return len(self._heights_m)

    def step(self) -> RoadSample:
        """Return the recorded sample at the current step and advance one exchange period."""
        index = self._step_index
        if index >= len(self._heights_m):
            raise ValueError(f"the recorded road ends after {len(self._heights_m)} samples")
        self._step_index += 1
        following = min(index + 1, len(self._distances_m) - 1)
        previous = following - 1
        speed = (self._distances_m[following] - self._distances_m[previous]) / self._period_s
        return RoadSample(
            index * self._period_s, self._distances_m[index], self._heights_m[index], speed
        )


class EventRoad(_SteadyRoad):
    """Flat road with one raised-cosine event: a bump (up) or a pothole (down).

    The tyre is a point follower: no enveloping and no loss of contact is modelled
    in the road; lift-off shows in the quarter car's dynamic tyre load.
    """

    def __init__(
        self,
        event_height_m: float,
        event_length_m: float,
        event_position_m: float,
        speed_mps: float,
        period_s: float,
    ) -> None:
        super().__init__(speed_mps, period_s)
        self._event_height_m = event_height_m
        self._length_m = event_length_m
        self._position_m = event_position_m

    def height_at(self, distance_m: float) -> float:
        """Road height at ``distance_m`` from the start."""
        along = distance_m - self._position_m
        if 0.0 <= along <= self._length_m:
            return (
                0.5
                * self._event_height_m
                * (1.0 - math.cos(2.0 * math.pi * along / self._length_m))
            )
        return 0.0

    def height_m(self, time_s: float, distance_m: float) -> float:
        return self.height_at(distance_m)
