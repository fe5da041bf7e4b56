"""Road excitation: ISO 8608 random roads (fixed or variable), sine, sweep and events.

Every road is stepped at the exchange period: ``step()`` returns the sample at the
current time and advances one period. Random roads are functions of distance, not of
time: filtered white noise in the spatial domain (paper Eq. 10 with ``f0 = n_c v``),

    dx_g/ds = -2 pi n_c x_g + 2 pi n0 sqrt(Gq(n0)) w(s),

laid on a fixed grid of ``GRID_SPACING_M`` (an exact Ornstein-Uhlenbeck step from one
grid point to the next, one seeded draw per point) with ``w`` of one-sided unit PSD, so
the profile's one-sided PSD is ``Gq(n0) n0^2 / (n^2 + n_c^2)``: ISO 8608 above the
cut-off (see MODEL.md section 2, the convention trap). The tyre then averages the
profile over its contact length ``L`` (a rigid tread band, the simplest enveloping
model), which multiplies that PSD by ``sinc^2(n L)`` and is the road's physical upper
band limit. A step reads the averaged profile at its own distance, linearly
interpolated between grid points: the same seed gives the same road at any
``sim.rate_hz`` and any speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from suspension_regen.model.arrays import FloatArray
from suspension_regen.model.compiled import kernel
from suspension_regen.model.iso8608 import REFERENCE_SPATIAL_FREQUENCY_PER_M

GRID_SPACING_M = 0.01
"""Spacing of a random road's grid: a fifteenth of a passenger car's contact length, and finer
than the distance a step covers up to 36 km/h at 1 kHz."""
_GRID_CHUNK = 8192


class RoadSample(NamedTuple):
    """Road under the tyre at one exchange step."""

    time_s: float
    distance_m: float
    height_m: float
    speed_mps: float


@dataclass(frozen=True)
class RoadSegment:
    """A stretch of random road of one roughness, driven at one speed.

    The last segment of a road extends without end.
    """

    roughness_m3: float
    length_m: float
    speed_mps: float


def contact_points(contact_length_m: float) -> int:
    """Grid points a contact length averages: the odd count nearest ``L / GRID_SPACING_M``, at
    least one (a point follower)."""
    half = round(0.5 * (contact_length_m / GRID_SPACING_M - 1.0))
    return 2 * max(half, 0) + 1


def contact_gain(spatial_frequency_per_m: np.ndarray, contact_length_m: float) -> np.ndarray:
    """Amplitude gain of the contact-length average at spatial frequency ``n``:
    ``sin(pi n L) / (pi n L)``."""
    return np.asarray(np.sinc(np.asarray(spatial_frequency_per_m) * contact_length_m))


@kernel
def stationary_height_variance_m2(
    roughness_m3: float, cutoff_spatial_frequency_per_m: float
) -> float:
    """Variance of the filtered-white-noise profile, ``pi n0^2 Gq(n0) / (2 n_c)``."""
    n0 = REFERENCE_SPATIAL_FREQUENCY_PER_M
    return float(math.pi * n0 * n0 * roughness_m3 / (2.0 * cutoff_spatial_frequency_per_m))


RANDOM, SINE, SWEEP, EVENT, RECORDED = 0.0, 1.0, 2.0, 3.0, 4.0
"""Kinds of road, as the compiled step tells them apart."""
(
    R_KIND,
    R_PERIOD,
    R_SPEED,
    R_AMPLITUDE,
    R_FREQUENCY,
    R_SWEEP_RATE,
    R_EVENT_LENGTH,
    R_EVENT_POSITION,
    R_CUTOFF,
) = range(9)
"""Slots of a road's scalar parameters (the first of its kernel arrays); a sine's and a sweep's
amplitude and (start) frequency, an event's height in ``R_AMPLITUDE``."""
(
    RS_STEP,
    RS_DISTANCE,
    RS_SEGMENT,
    RS_GRID_START,
) = range(4)
"""Slots of a road's state array; ``RS_GRID_START`` is the grid index of a random road's first
laid point."""
RoadArrays = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


class Road:
    """A road block, as the runner and the road node use it: its step is the compiled
    :func:`road_step` on its arrays.

    Attributes:
        state: the state array (slots ``RS_``).
        kernel_arrays: scalars (slots ``R_``), random segments (roughness, length, speed per row),
            where each segment ends, the averaged profile laid ahead (one height per grid point
            from ``RS_GRID_START``), and a recording's distances and heights.
    """

    def __init__(
        self,
        scalars: dict[int, float],
        segments: FloatArray | None = None,
        recorded: FloatArray | None = None,
    ) -> None:
        values = np.zeros(9)
        for slot, value in scalars.items():
            values[slot] = value
        no_segments = np.zeros((1, 3))
        segments = no_segments if segments is None else segments
        ends = np.append(np.cumsum(segments[:-1, 1]), math.inf)
        self.kernel_arrays: RoadArrays = (
            values,
            segments,
            ends,
            np.zeros(0),
            np.zeros((2, 0)) if recorded is None else recorded,
        )
        self.state = np.zeros(4)
        self._out = np.zeros(len(RoadSample._fields))

    def reserve(self, steps: int) -> None:
        """Make ready for ``steps`` more steps (a random road draws its noise ahead)."""

    def step(self) -> RoadSample:
        """Return the sample at the current step and advance one exchange period."""
        self.reserve(1)
        road_step(self.state, self.kernel_arrays, self._out)
        return RoadSample(*self._out.tolist())


class RandomRoad(Road):
    """ISO 8608 random road made of one or more segments, seeded and reproducible, laid over
    distance ahead of the tyre as the steps need it (see the module docstring)."""

    def __init__(
        self,
        segments: list[RoadSegment],
        cutoff_spatial_frequency_per_m: float,
        seed: int,
        period_s: float,
        contact_length_m: float = 0.0,
    ) -> None:
        if not segments:
            raise ValueError("a random road needs at least one segment")
        super().__init__(
            {
                R_KIND: RANDOM,
                R_PERIOD: period_s,
                R_CUTOFF: cutoff_spatial_frequency_per_m,
            },
            segments=np.array(
                [[s.roughness_m3, s.length_m, s.speed_mps] for s in segments], dtype=float
            ),
        )
        self._rng = np.random.default_rng(seed)
        self._top_speed_mps = max(s.speed_mps for s in segments)
        self._half = contact_points(contact_length_m) // 2
        first = -self._half
        self._first_raw = first
        self._noise = self._rng.standard_normal(_GRID_CHUNK)
        self._raw = np.zeros(0)
        self._lay(first)
        self.reserve(1)

    def _segment_at(self, indices: np.ndarray) -> np.ndarray:
        ends = self.kernel_arrays[2]
        distance = np.maximum(indices, 0) * GRID_SPACING_M
        return np.asarray(np.searchsorted(ends, distance, side="right"), dtype=np.int64)

    def _lay(self, until: int) -> None:
        """Lay the raw profile up to grid index ``until`` (from the last laid point, or from the
        first with its stationary draw), and the averaged profile as far as it reaches."""
        scalars, segments, ends, _, recorded = self.kernel_arrays
        laid = self._first_raw + self._raw.size
        if until < laid:
            return
        indices = np.arange(laid, until + 1)
        while self._noise.size < indices[-1] - self._first_raw + 1:
            self._noise = np.concatenate([self._noise, self._rng.standard_normal(_GRID_CHUNK)])
        draws = self._noise[indices - self._first_raw]
        roughness = segments[self._segment_at(indices), 0]
        cutoff = scalars[R_CUTOFF]
        decay = math.exp(-2.0 * math.pi * cutoff * GRID_SPACING_M)
        variance = stationary_height_variance_m2(1.0, cutoff) * roughness
        innovation = np.sqrt(variance * (1.0 - decay * decay))
        if self._raw.size == 0:
            innovation[0] = math.sqrt(variance[0])
            previous = 0.0
        else:
            previous = float(self._raw[-1])
        raw = _ornstein_uhlenbeck(previous, decay, innovation, draws)
        self._raw = np.concatenate([self._raw, raw])
        width = 2 * self._half + 1
        sums = np.concatenate([[0.0], np.cumsum(self._raw)])
        averaged = (sums[width:] - sums[:-width]) / width
        start = self._first_raw + self._half
        offset = int(self.state[RS_GRID_START]) if self.kernel_arrays[3].size else start
        self.kernel_arrays = (scalars, segments, ends, averaged[offset - start :], recorded)
        self.state[RS_GRID_START] = offset

    def reserve(self, steps: int) -> None:
        """Lay the road ahead until ``steps`` more steps (and the step ahead) have theirs, and let
        go of what the tyre has passed (the draws are the same whatever the blocks the steps
        come in)."""
        ahead_m = (steps + 2) * self.kernel_arrays[0][R_PERIOD] * self._top_speed_mps
        distance = self.state[RS_DISTANCE]
        needed = math.ceil((distance + ahead_m) / GRID_SPACING_M) + 1 + self._half
        if needed > self._first_raw + self._raw.size - 1:
            self._lay(needed + _GRID_CHUNK)
        passed = math.floor(distance / GRID_SPACING_M) - 1
        drop = passed - int(self.state[RS_GRID_START])
        if drop > 4 * _GRID_CHUNK:
            self._release(passed)

    def _release(self, index: int) -> None:
        """Forget the raw and averaged profile before grid index ``index``."""
        scalars, segments, ends, averaged, recorded = self.kernel_arrays
        start = int(self.state[RS_GRID_START])
        keep_raw = index - self._half - self._first_raw
        self._raw = self._raw[keep_raw:]
        self._noise = self._noise[keep_raw:]
        self._first_raw += keep_raw
        self.kernel_arrays = (scalars, segments, ends, averaged[index - start :], recorded)
        self.state[RS_GRID_START] = index

    @property
    def segment(self) -> RoadSegment:
        """The segment under the tyre now."""
        roughness, length, speed = self.kernel_arrays[1][int(self.state[RS_SEGMENT])].tolist()
        return RoadSegment(roughness, length, speed)

    def retune(self, roughness_m3: float, speed_mps: float) -> None:
        """Change the roughness and speed of the segment under the tyre from the next step on.

        The road already under the tyre stays, so the profile stays continuous; the road ahead
        is laid anew with the new roughness from the same draws.
        """
        row = self.kernel_arrays[1][int(self.state[RS_SEGMENT])]
        row[0], row[2] = roughness_m3, speed_mps
        self._top_speed_mps = max(self._top_speed_mps, speed_mps)
        keep = math.floor(self.state[RS_DISTANCE] / GRID_SPACING_M) + 1 + self._half
        self._raw = self._raw[: keep - self._first_raw + 1]
        scalars, segments, ends, averaged, recorded = self.kernel_arrays
        self.kernel_arrays = (
            scalars,
            segments,
            ends,
            averaged[: keep - self._half - int(self.state[RS_GRID_START]) + 1],
            recorded,
        )
        self.reserve(1)


@kernel
def _ornstein_uhlenbeck(
    previous: float, decay: float, innovation: FloatArray, draws: FloatArray
) -> FloatArray:
    """The exact Ornstein-Uhlenbeck recursion ``x_j = decay x_(j-1) + innovation_j w_j`` from
    ``previous``."""
    out = np.empty(draws.size)
    x = previous
    for j in range(draws.size):
        x = decay * x + innovation[j] * draws[j]
        out[j] = x
    return out


class SineRoad(Road):
    """Sine excitation ``A sin(2 pi f t)``: the bench test's crank input."""

    def __init__(
        self, amplitude_m: float, frequency_hz: float, speed_mps: float, period_s: float
    ) -> None:
        super().__init__(
            {
                R_KIND: SINE,
                R_PERIOD: period_s,
                R_SPEED: speed_mps,
                R_AMPLITUDE: amplitude_m,
                R_FREQUENCY: frequency_hz,
            }
        )


class SweepRoad(Road):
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
        super().__init__(
            {
                R_KIND: SWEEP,
                R_PERIOD: period_s,
                R_SPEED: speed_mps,
                R_AMPLITUDE: amplitude_m,
                R_FREQUENCY: start_frequency_hz,
                R_SWEEP_RATE: (end_frequency_hz - start_frequency_hz) / sweep_duration_s,
            }
        )


class RecordedRoad(Road):
    """A road driven before: the heights and distances of a recording, one sample per exchange
    step.
    """

    def __init__(self, distances_m: list[float], heights_m: list[float], period_s: float) -> None:
        if len(distances_m) != len(heights_m) or len(distances_m) < 2:
            raise ValueError("a recorded road needs at least two samples of distance and height")
        super().__init__(
            {R_KIND: RECORDED, R_PERIOD: period_s},
            recorded=np.array([distances_m, heights_m], dtype=float),
        )

    @property
    def samples(self) -> int:
        """Samples recorded (the instants t_0 .. t_N of the recorded run)."""
        return int(self.kernel_arrays[4].shape[1])


class EventRoad(Road):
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
        super().__init__(
            {
                R_KIND: EVENT,
                R_PERIOD: period_s,
                R_SPEED: speed_mps,
                R_AMPLITUDE: event_height_m,
                R_EVENT_LENGTH: event_length_m,
                R_EVENT_POSITION: event_position_m,
            }
        )


@kernel
def _event_height_m(scalars: FloatArray, distance_m: float) -> float:
    along = distance_m - scalars[R_EVENT_POSITION]
    length = scalars[R_EVENT_LENGTH]
    if 0.0 <= along <= length:
        return float(0.5 * scalars[R_AMPLITUDE] * (1.0 - math.cos(2.0 * math.pi * along / length)))
    return 0.0


@kernel
def road_step(s: FloatArray, arrays: RoadArrays, out: FloatArray) -> None:
    """The sample at the current step into ``out`` (``RoadSample``'s fields), and one exchange
    period on (compiled; a random road's noise must have been drawn ahead)."""
    scalars = arrays[0]
    kind, period = scalars[R_KIND], scalars[R_PERIOD]
    index = int(s[RS_STEP])
    if kind == RANDOM:
        segments, ends, averaged = arrays[1], arrays[2], arrays[3]
        segment = int(s[RS_SEGMENT])
        speed = segments[segment, 2]
        distance = s[RS_DISTANCE]
        place = distance / GRID_SPACING_M - s[RS_GRID_START]
        below = math.floor(place)
        if below < 0 or below + 1 >= averaged.size:
            raise ValueError("the random road was not laid this far ahead")
        fraction = place - below
        height = averaged[below] + fraction * (averaged[below + 1] - averaged[below])
        out[0], out[1], out[2], out[3] = index * period, distance, height, speed
        s[RS_STEP] = index + 1
        s[RS_DISTANCE] = distance + speed * period
        if s[RS_DISTANCE] >= ends[segment]:
            s[RS_SEGMENT] = segment + 1
        return
    if kind == RECORDED:
        recorded = arrays[4]
        count = recorded.shape[1]
        if index >= count:
            raise ValueError("the recorded road has ended: it has fewer samples than the run")
        s[RS_STEP] = index + 1
        following = min(index + 1, count - 1)
        previous = following - 1
        speed = (recorded[0, following] - recorded[0, previous]) / period
        out[0], out[1], out[2], out[3] = (
            index * period,
            recorded[0, index],
            recorded[1, index],
            speed,
        )
        return
    time_s = index * period
    s[RS_STEP] = index + 1
    speed = scalars[R_SPEED]
    distance_m = speed * time_s
    amplitude = scalars[R_AMPLITUDE]
    if kind == SINE:
        height = amplitude * math.sin(2.0 * math.pi * scalars[R_FREQUENCY] * time_s)
    elif kind == SWEEP:
        phase = (
            2.0
            * math.pi
            * (scalars[R_FREQUENCY] * time_s + 0.5 * scalars[R_SWEEP_RATE] * time_s * time_s)
        )
        height = amplitude * math.sin(phase)
    else:
        height = _event_height_m(scalars, distance_m)
    out[0], out[1], out[2], out[3] = time_s, distance_m, height, speed
