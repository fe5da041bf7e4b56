"""Two-degree-of-freedom quarter car (paper Eq. 1; MODEL.md section 1).

    m_b x_b'' = -k_s (x_b - x_w) - c_s (x_b' - x_w') + F
    m_w x_w'' =  k_s (x_b - x_w) + c_s (x_b' - x_w') - k_t (x_w - x_g) - F

``F`` is the actuator force between body and wheel, positive pushing the body up and
the wheel down. Positions are measured from static equilibrium. The plant is linear
and is stepped exactly through the matrix exponential: over each exchange period the
actuator force is held (zero-order hold) and the road is the straight line between
this step's height and the next one's (first-order hold: the road ahead of the tyre
is known, and a held road would lag it by half a period, which shows in the tyre
deflection, a small difference of two large heights).

Each exchange step has two halves, so that the blocks that act on the plant can see
its state before they act: ``observe(road_height)`` reports the state at the start of
the step, ``advance(road_height, next_road_height, force)`` moves it to the next.

The tyre pushes and never pulls: its force is ``F_s + k_t (x_g - x_w)`` with the static
load ``F_s = (m_b + m_w) g`` while that is positive, and zero while the wheel is in the
air (``m_w x_w'' = k_s (x_b - x_w) + c_s (x_b' - x_w') - F_s - F``). The linkage's end
stops (``EndStops``) act between body and wheel as well: beyond the travel at which the
linkage reaches an end stop, a bump stop pushes back with ``-k_e p - c_e (x_b' - x_w')``,
``p`` the travel beyond the stop. Every phase (tyre on or off; free travel or either
stop) is linear and is integrated exactly; where a step changes phase inside it, the
moment (lift-off, touchdown, reaching or leaving a stop) is found on the exact solution
and the step goes on from there in the next phase. The stops' energy, elastic and
damped, comes from the same exact solution (the damping's ``c_e \\int (x_b' - x_w')^2 dt``
as Van Loan's integral of the matrix exponential). A step that stays clear of every
change of phase takes the free phase's precomputed propagator, so runs that never lift
off or reach a stop give exactly the results of the linear plant.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from suspension_regen.model.arrays import FloatArray, Slot
from suspension_regen.model.compiled import kernel
from suspension_regen.model.matrix_exponential import expm
from suspension_regen.model.matrix_exponential import product as _product

GRAVITY_MPS2 = 9.80665
CHORD_ACCEL_BOUND_MPS2 = 500.0
"""An acceleration no free-phase motion of a corner reaches (the wheel hop of a 45 kg wheel on a
200 kN/m tyre over a 5 cm step is about 50 m/s^2): the tyre force and the travel depart from the
straight line between their values at a step's two ends by at most ``a T^2 / 8`` times their
gain, so a step that is clearer than that of a change of phase at both ends cannot change phase
within it."""
CONTACT_CLEARANCE = 0.01
"""A step whose tyre force stays above this share of the static load (or the chord bound, if
larger) at both ends cannot leave the road within it."""
PHASE_SAMPLES = 16
"""Points per step at which a step near a change of phase looks for one before locating it."""
MAX_PHASE_CHANGES = 8
"""Changes of phase located within one step; the rest of a step that chatters more than this
stays in the phase it is in."""
FREE, EXTENSION_STOP, COMPRESSION_STOP = 0, 1, -1
"""Where the travel is: between the end stops, beyond the extension stop, beyond the
compression stop."""


@dataclass(frozen=True)
class QuarterCarParameters:
    """Masses, stiffnesses and the conventional damper of one corner."""

    body_mass_kg: float
    wheel_mass_kg: float
    spring_stiffness_n_per_m: float
    damping_n_s_per_m: float
    tire_stiffness_n_per_m: float

    @property
    def static_tire_load_n(self) -> float:
        """Weight of the corner on its tyre, ``(m_b + m_w) g``."""
        return (self.body_mass_kg + self.wheel_mass_kg) * GRAVITY_MPS2

    def symbols(self) -> tuple[float, float, float, float, float]:
        """``(m_b, m_w, k_s, c_s, k_t)``, the parameters under the names the equations use."""
        return (
            self.body_mass_kg,
            self.wheel_mass_kg,
            self.spring_stiffness_n_per_m,
            self.damping_n_s_per_m,
            self.tire_stiffness_n_per_m,
        )


@dataclass(frozen=True)
class EndStops:
    """The bump stops beyond the linkage's end stops, acting on the suspension travel.

    Attributes:
        compression_travel_m: travel (negative) at which the linkage reaches its compression
            stop.
        extension_travel_m: travel (positive) at which it reaches its extension stop.
        stiffness_n_per_m: bump-stop stiffness beyond either.
        damping_n_s_per_m: bump-stop damping while one is pressed.
    """

    compression_travel_m: float
    extension_travel_m: float
    stiffness_n_per_m: float
    damping_n_s_per_m: float

    def zone(self, suspension_travel_m: float) -> int:
        """``FREE``, ``EXTENSION_STOP`` or ``COMPRESSION_STOP`` for this travel."""
        if suspension_travel_m > self.extension_travel_m:
            return EXTENSION_STOP
        if suspension_travel_m < self.compression_travel_m:
            return COMPRESSION_STOP
        return FREE

    def edge_m(self, zone: int) -> float:
        """The travel at which ``zone``'s stop begins (zero for the free zone)."""
        if zone == EXTENSION_STOP:
            return self.extension_travel_m
        if zone == COMPRESSION_STOP:
            return self.compression_travel_m
        return 0.0

    def potential_j(self, suspension_travel_m: float) -> float:
        """Elastic energy the stops hold at this travel."""
        zone = self.zone(suspension_travel_m)
        if zone == FREE:
            return 0.0
        beyond = suspension_travel_m - self.edge_m(zone)
        return 0.5 * self.stiffness_n_per_m * beyond * beyond


def continuous_matrices(params: QuarterCarParameters) -> tuple[np.ndarray, np.ndarray]:
    """State matrices of ``X' = A X + B u`` with ``X = [x_b', x_w', x_b, x_w]``,
    ``u = [x_g, F]``.
    """
    mb, mw, ks, cs, kt = params.symbols()
    a = np.array(
        [
            [-cs / mb, cs / mb, -ks / mb, ks / mb],
            [cs / mw, -cs / mw, ks / mw, -(ks + kt) / mw],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
        ]
    )
    b = np.array([[0.0, 1.0 / mb], [kt / mw, -1.0 / mw], [0.0, 0.0], [0.0, 0.0]])
    return a, b


def zero_order_hold(a: np.ndarray, b: np.ndarray, period_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretisation of ``X' = A X + B u`` with ``u`` held over ``period_s``."""
    n, m = b.shape
    augmented = np.zeros((n + m, n + m))
    augmented[:n, :n] = a
    augmented[:n, n:] = b
    from scipy.linalg import expm  # loaded by the plant alone, not by every block

    exponential = expm(augmented * period_s)
    return exponential[:n, :n], exponential[:n, n:]


def phase_matrix(
    params: QuarterCarParameters,
    in_contact: bool,
    zone: int = FREE,
    stops: EndStops | None = None,
) -> np.ndarray:
    """``z' = M z`` for ``z = [x_b', x_w', x_b, x_w, x_g, x_g', F, 1]``: the plant in contact
    (linear tyre) or in flight (no tyre force), free or against a stop, with the road ramping
    and the force held.
    """
    mb, mw, ks, cs, kt = params.symbols()
    static = params.static_tire_load_n
    m = np.zeros((8, 8))
    m[0, :4] = [-cs / mb, cs / mb, -ks / mb, ks / mb]
    m[0, 6] = 1.0 / mb
    if in_contact:
        m[1, :5] = [cs / mw, -cs / mw, ks / mw, -(ks + kt) / mw, kt / mw]
    else:
        m[1, :4] = [cs / mw, -cs / mw, ks / mw, -ks / mw]
        m[1, 7] = -static / mw
    m[1, 6] = -1.0 / mw
    if zone != FREE and stops is not None:
        ke, ce, edge = stops.stiffness_n_per_m, stops.damping_n_s_per_m, stops.edge_m(zone)
        stop_row = np.array([-ce, ce, -ke, ke, 0.0, 0.0, 0.0, ke * edge])
        m[0] += stop_row / mb
        m[1] -= stop_row / mw
    m[2, 0] = m[3, 1] = m[4, 5] = 1.0
    return m


class QuarterCarState(NamedTuple):
    """Plant state and outputs at the start of an exchange step.

    Accelerations are those just before the step, under the previous step's force.
    """

    body_velocity_mps: float
    wheel_velocity_mps: float
    body_position_m: float
    wheel_position_m: float
    body_accel_mps2: float
    wheel_accel_mps2: float
    suspension_travel_m: float
    """x_b - x_w: positive when the suspension extends."""
    tire_deflection_m: float
    """x_w - x_g: negative when the tyre is compressed."""
    dynamic_tire_load_n: float
    """k_t (x_g - x_w): tyre load above the static load; below -static load the wheel lifts off."""


(
    S_BODY_VELOCITY,
    S_WHEEL_VELOCITY,
    S_BODY_POSITION,
    S_WHEEL_POSITION,
    S_HELD_FORCE,
    S_IN_CONTACT,
    S_ZONE,
    S_AIR_TIME,
    S_END_STOP_TIME,
    S_END_STOP_J,
) = range(10)
"""Slots of the plant's state array."""
STATE_SLOTS = 10
(
    C_STATIC_LOAD,
    C_TIRE_STIFFNESS,
    C_CLEARANCE,
    C_FREE_LOW,
    C_FREE_HIGH,
    C_HAS_STOPS,
    C_COMPRESSION,
    C_EXTENSION,
    C_STOP_STIFFNESS,
    C_PERIOD,
) = range(10)
"""Slots of the plant's scalar parameters (the first of its kernel arrays)."""
PHASES = (
    (True, FREE),
    (True, EXTENSION_STOP),
    (True, COMPRESSION_STOP),
    (False, FREE),
    (False, EXTENSION_STOP),
    (False, COMPRESSION_STOP),
)
"""Every phase of the plant, in the order of the kernel arrays' first index."""


class QuarterCar:
    """Quarter car stepped exactly at a fixed exchange period: the compiled :func:`plant_observe`
    and :func:`plant_advance` on the plant's arrays.

    Attributes:
        kernel_arrays: the plant's parameters as the compiled step reads them: scalars, the free
            phase's propagator, its road and force inputs, its acceleration rows, and per phase
            (``PHASES``) the phase matrix, the whole-step propagator and stop heat, the
            propagators to the step's sample points, and the stop damping's weight.
        state: the state array (slots ``S_``).
    """

    air_time_s = Slot(S_AIR_TIME)
    """Time the wheel has spent in the air since the start (lift-off to touchdown, exact)."""
    end_stop_time_s = Slot(S_END_STOP_TIME)
    """Time the travel has spent beyond an end stop (exact)."""
    end_stop_j = Slot(S_END_STOP_J)
    """Energy the stops have taken from the suspension (the elastic energy they hold now and what
    their damping dissipated)."""

    def __init__(
        self,
        params: QuarterCarParameters,
        period_s: float,
        initial_road_height_m: float = 0.0,
        stops: EndStops | None = None,
    ) -> None:
        self.params = params
        self.period_s = period_s
        self.stops = stops
        self.kernel_arrays = kernel_arrays(params, period_s, stops)
        self.state = np.zeros(STATE_SLOTS)
        self.state[S_BODY_POSITION] = self.state[S_WHEEL_POSITION] = initial_road_height_m
        self.state[S_IN_CONTACT] = 1.0
        self._out = np.zeros(len(QuarterCarState._fields))

    @property
    def positions_and_velocities(self) -> tuple[float, float, float, float]:
        """``(x_b', x_w', x_b, x_w)`` now."""
        vb, vw, xb, xw = self.state[:4].tolist()
        return vb, vw, xb, xw

    @property
    def in_contact(self) -> bool:
        """Whether the tyre is on the road."""
        return bool(self.state[S_IN_CONTACT])

    @property
    def zone(self) -> int:
        """``FREE``, ``EXTENSION_STOP`` or ``COMPRESSION_STOP``: where the travel is."""
        return int(self.state[S_ZONE])

    def observe(self, road_height_m: float) -> QuarterCarState:
        """State at the start of this step, with this step's road height."""
        plant_observe(self.state, self.kernel_arrays, road_height_m, self._out)
        return QuarterCarState(*self._out.tolist())

    def predict(
        self, road_height_m: float, next_road_height_m: float, probe_n: float
    ) -> tuple[QuarterCarState, QuarterCarState]:
        """The state at the next step under the force held now, and its change per newton of
        the force over the step, over ``probe_n`` (:func:`plant_predict`); the plant does not
        move."""
        prediction, sensitivity = np.zeros(len(self._out)), np.zeros(len(self._out))
        plant_predict(
            self.state,
            self.kernel_arrays,
            road_height_m,
            next_road_height_m,
            float(self.state[S_HELD_FORCE]),
            probe_n,
            prediction,
            sensitivity,
        )
        return QuarterCarState(*prediction.tolist()), QuarterCarState(*sensitivity.tolist())

    def advance(
        self, road_height_m: float, next_road_height_m: float, actuator_force_n: float
    ) -> float:
        """Move the state one period on: road ramping to ``next_road_height_m``, force held.

        Returns:
            The work the actuator force did on the plant during the step, in J
            (exact under the hold: force times the change of suspension travel).
        """
        return float(
            plant_advance(
                self.state, self.kernel_arrays, road_height_m, next_road_height_m, actuator_force_n
            )
        )


PlantArrays = tuple[
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
]


def kernel_arrays(
    params: QuarterCarParameters, period_s: float, stops: EndStops | None
) -> PlantArrays:
    """The arrays the compiled plant steps read (``QuarterCar.kernel_arrays``)."""
    a, b = continuous_matrices(params)
    road_ramp = np.zeros((5, 5))
    road_ramp[:4, :4] = a
    road_ramp[:4, 4] = b[:, 0]
    ramp_input = np.zeros((5, 2))
    ramp_input[4, 0] = 1.0
    ramp_input[:4, 1] = b[:, 1]
    ad, bd = zero_order_hold(road_ramp, ramp_input, period_s)
    inputs = np.column_stack([ad[:4, 4] - bd[:4, 0] / period_s, bd[:4, 0] / period_s, bd[:4, 1]])
    rows = np.column_stack([a[:2], b[:2]])
    static = params.static_tire_load_n
    chord = CHORD_ACCEL_BOUND_MPS2 * period_s * period_s / 8.0
    scalars = np.zeros(10)
    scalars[C_STATIC_LOAD] = static
    scalars[C_TIRE_STIFFNESS] = params.tire_stiffness_n_per_m
    scalars[C_CLEARANCE] = max(CONTACT_CLEARANCE * static, params.tire_stiffness_n_per_m * chord)
    scalars[C_PERIOD] = period_s
    if stops is None:
        scalars[C_FREE_LOW], scalars[C_FREE_HIGH] = -np.inf, np.inf
    else:
        scalars[C_FREE_LOW] = stops.compression_travel_m + chord
        scalars[C_FREE_HIGH] = stops.extension_travel_m - chord
        scalars[C_HAS_STOPS] = 1.0
        scalars[C_COMPRESSION] = stops.compression_travel_m
        scalars[C_EXTENSION] = stops.extension_travel_m
        scalars[C_STOP_STIFFNESS] = stops.stiffness_n_per_m
    damping = 0.0 if stops is None else stops.damping_n_s_per_m
    rate = np.zeros(8)
    rate[0], rate[1] = 1.0, -1.0
    weight = damping * np.outer(rate, rate)
    matrices = np.array([phase_matrix(params, contact, zone, stops) for contact, zone in PHASES])
    full = np.zeros_like(matrices)
    heat = np.zeros_like(matrices)
    samples = np.zeros((len(PHASES), PHASE_SAMPLES, 8, 8))
    for index, (_, zone) in enumerate(PHASES):
        matrix = matrices[index]
        if zone != FREE:
            full[index], heat[index] = _van_loan(matrix, weight, period_s)
        else:
            full[index] = expm(matrix * period_s)
        for sample in range(PHASE_SAMPLES):
            samples[index, sample] = expm(matrix * period_s * (sample + 1) / PHASE_SAMPLES)
    return (
        scalars,
        np.ascontiguousarray(ad[:4, :4]),
        np.ascontiguousarray(inputs),
        np.ascontiguousarray(rows),
        matrices,
        full,
        heat,
        samples,
        weight,
    )


@kernel
def _apply(matrix: FloatArray, z: FloatArray) -> FloatArray:
    """``M z`` by a plain loop (numba's ``@`` goes through BLAS and is slow to compile)."""
    out = np.zeros(matrix.shape[0])
    for row in range(matrix.shape[0]):
        total = 0.0
        for column in range(z.size):
            total += matrix[row, column] * z[column]
        out[row] = total
    return out


@kernel
def _quadratic(weight: FloatArray, z: FloatArray) -> float:
    """``z' W z``."""
    total = 0.0
    for row in range(z.size):
        for column in range(z.size):
            total += z[row] * weight[row, column] * z[column]
    return total


@kernel
def _phase_index(in_contact: bool, zone: int) -> int:
    return (0 if in_contact else 3) + (0 if zone == FREE else (1 if zone == EXTENSION_STOP else 2))


@kernel
def _motion(s: FloatArray) -> tuple[float, float, float, float]:
    """The body's and wheel's velocities and positions in the plant's state."""
    return s[S_BODY_VELOCITY], s[S_WHEEL_VELOCITY], s[S_BODY_POSITION], s[S_WHEEL_POSITION]


@kernel
def plant_observe(
    s: FloatArray, arrays: PlantArrays, road_height_m: float, out: FloatArray
) -> None:
    """The plant's state at the start of this step, with this step's road height, into ``out``
    (``QuarterCarState``'s fields in order)."""
    scalars, rows, matrices = arrays[0], arrays[3], arrays[4]
    vb, vw, xb, xw = _motion(s)
    held_force = s[S_HELD_FORCE]
    tire_deflection = xw - road_height_m
    tire_load = -scalars[C_TIRE_STIFFNESS] * tire_deflection
    in_contact, zone = s[S_IN_CONTACT] != 0.0, int(s[S_ZONE])
    if in_contact and zone == FREE:
        body_accel = _row_rate(rows, 0, vb, vw, xb, xw, road_height_m, held_force)
        wheel_accel = _row_rate(rows, 1, vb, vw, xb, xw, road_height_m, held_force)
    else:
        matrix = matrices[_phase_index(in_contact, zone)]
        z = np.array([vb, vw, xb, xw, road_height_m, 0.0, held_force, 1.0])
        rates = _apply(matrix, z)
        body_accel, wheel_accel = rates[0], rates[1]
        if not in_contact:
            tire_load = -scalars[C_STATIC_LOAD]
    out[0], out[1], out[2], out[3] = vb, vw, xb, xw
    out[4], out[5], out[6] = body_accel, wheel_accel, xb - xw
    out[7], out[8] = tire_deflection, tire_load


@kernel
def _row_rate(
    rows: FloatArray,
    row: int,
    vb: float,
    vw: float,
    xb: float,
    xw: float,
    road_height_m: float,
    force_n: float,
) -> float:
    """One acceleration of the free plant, row ``row`` of ``[A | B]`` applied to the state, the
    road height and the actuator force (the body's road entry is zero)."""
    return float(
        rows[row, 0] * vb
        + rows[row, 1] * vw
        + rows[row, 2] * xb
        + rows[row, 3] * xw
        + rows[row, 4] * road_height_m
        + rows[row, 5] * force_n
    )


@kernel
def _tire_force_n(scalars: FloatArray, wheel_position_m: float, road_height_m: float) -> float:
    """The contact force the tyre would carry, ``F_s + k_t (x_g - x_w)`` (negative: in air)."""
    return float(
        scalars[C_STATIC_LOAD] + scalars[C_TIRE_STIFFNESS] * (road_height_m - wheel_position_m)
    )


@kernel
def _free_row(
    ad: FloatArray,
    inputs: FloatArray,
    row: int,
    vb: float,
    vw: float,
    xb: float,
    xw: float,
    h0: float,
    h1: float,
    force: float,
) -> float:
    """One state of the free phase's exact step: row ``row`` of the propagator on the state, the
    road's two heights and the held force (summed in that order)."""
    return float(
        ad[row, 0] * vb
        + ad[row, 1] * vw
        + ad[row, 2] * xb
        + ad[row, 3] * xw
        + inputs[row, 0] * h0
        + inputs[row, 1] * h1
        + inputs[row, 2] * force
    )


@kernel
def plant_advance(
    s: FloatArray,
    arrays: PlantArrays,
    road_height_m: float,
    next_road_height_m: float,
    actuator_force_n: float,
) -> float:
    """Move the plant one period on, the road ramping to ``next_road_height_m`` and the force
    held; returns the work the force did on it (see :meth:`QuarterCar.advance`)."""
    scalars, ad, inputs = arrays[0], arrays[1], arrays[2]
    vb, vw, xb, xw = _motion(s)
    low, high, clearance = scalars[C_FREE_LOW], scalars[C_FREE_HIGH], scalars[C_CLEARANCE]
    if (
        s[S_IN_CONTACT] == 0.0
        or s[S_ZONE] != FREE
        or _tire_force_n(scalars, xw, road_height_m) < clearance
        or not low < xb - xw < high
    ):
        return _advance_in_phases(s, arrays, road_height_m, next_road_height_m, actuator_force_n)
    h0, h1, force = road_height_m, next_road_height_m, actuator_force_n
    xb_next = _free_row(ad, inputs, 2, vb, vw, xb, xw, h0, h1, force)
    xw_next = _free_row(ad, inputs, 3, vb, vw, xb, xw, h0, h1, force)
    if _tire_force_n(scalars, xw_next, h1) < clearance or not low < xb_next - xw_next < high:
        return _advance_in_phases(s, arrays, road_height_m, next_road_height_m, actuator_force_n)
    s[S_BODY_VELOCITY] = _free_row(ad, inputs, 0, vb, vw, xb, xw, h0, h1, force)
    s[S_WHEEL_VELOCITY] = _free_row(ad, inputs, 1, vb, vw, xb, xw, h0, h1, force)
    s[S_BODY_POSITION], s[S_WHEEL_POSITION] = xb_next, xw_next
    s[S_HELD_FORCE] = force
    return float(force * (xb_next - xw_next - (xb - xw)))


@kernel
def plant_predict(
    s: FloatArray,
    arrays: PlantArrays,
    road_height_m: float,
    next_road_height_m: float,
    held_force_n: float,
    probe_n: float,
    prediction: FloatArray,
    sensitivity: FloatArray,
) -> None:
    """The state the plant will show at the next step if the force it holds now is held over
    this one too (``prediction``, ``QuarterCarState``'s fields), and that state's change per
    newton of the force over the step (``sensitivity``), from a second prediction 1 N apart;
    ``s`` is left as it was. The pipelined exchange's coupling: a block that learns the step's
    real force corrects the prediction with it (:func:`corrected_state`), exactly wherever the
    plant stays in one phase over the step, since each phase is linear. Where a change of phase
    (a stop reached, the tyre lifting off or landing) falls inside the step the correction is
    the secant over ``probe_n`` (:func:`prediction_probe_n`: the force's last change, the likely
    size of the next)."""
    ahead = s.copy()
    plant_advance(ahead, arrays, road_height_m, next_road_height_m, held_force_n)
    plant_observe(ahead, arrays, next_road_height_m, prediction)
    ahead[:] = s
    plant_advance(ahead, arrays, road_height_m, next_road_height_m, held_force_n + probe_n)
    plant_observe(ahead, arrays, next_road_height_m, sensitivity)
    for index in range(len(sensitivity)):
        sensitivity[index] = (sensitivity[index] - prediction[index]) / probe_n


AT_REST = QuarterCarState(*(0.0,) * len(QuarterCarState._fields))
"""The plant's state at ``t_0`` as the blocks that read it take it: at rest in its static
equilibrium on the first road height, as :class:`QuarterCar` starts (its absolute positions,
which no block reads, apart). The pipelined exchange's first step steps from it."""


@kernel
def prediction_probe_n(held_force_n: float, force_before_n: float) -> float:
    """How far apart :func:`plant_predict`'s two predictions are: the held force's change from
    the one before it, at least 1 N either way."""
    change = held_force_n - force_before_n
    return float(change if abs(change) >= 1.0 else 1.0)


@kernel
def corrected_state(
    prediction: FloatArray, sensitivity: FloatArray, force_change_n: float, out: FloatArray
) -> None:
    """The plant's predicted state corrected for a force over the step ``force_change_n`` away
    from the one the prediction held (:func:`plant_predict`), into ``out``."""
    for index in range(len(out)):
        out[index] = prediction[index] + sensitivity[index] * force_change_n


@kernel
def _zone_of(scalars: FloatArray, travel_m: float) -> int:
    if scalars[C_HAS_STOPS] == 0.0:
        return FREE
    if travel_m > scalars[C_EXTENSION]:
        return EXTENSION_STOP
    if travel_m < scalars[C_COMPRESSION]:
        return COMPRESSION_STOP
    return FREE


@kernel
def _stop_potential_j(scalars: FloatArray, travel_m: float) -> float:
    """Elastic energy the stops hold at this travel (``EndStops.potential_j``)."""
    zone = _zone_of(scalars, travel_m)
    if zone == FREE:
        return 0.0
    edge = scalars[C_EXTENSION] if zone == EXTENSION_STOP else scalars[C_COMPRESSION]
    beyond = travel_m - edge
    return float(0.5 * scalars[C_STOP_STIFFNESS] * beyond * beyond)


@kernel
def _advance_in_phases(
    s: FloatArray,
    arrays: PlantArrays,
    road_height_m: float,
    next_road_height_m: float,
    actuator_force_n: float,
) -> float:
    """One step near or across a change of phase: the exact solution of each phase, switched
    at every lift-off, touchdown, and arrival at or departure from a stop inside the step.
    """
    scalars = arrays[0]
    period = scalars[C_PERIOD]
    vb, vw, xb, xw = _motion(s)
    slope = (next_road_height_m - road_height_m) / period
    z = np.array([vb, vw, xb, xw, road_height_m, slope, actuator_force_n, 1.0])
    start_potential = _stop_potential_j(scalars, xb - xw)
    in_contact, zone = _phase_at(scalars, z, s[S_IN_CONTACT] != 0.0, int(s[S_ZONE]))
    elapsed = 0.0
    dissipated = 0.0
    for changes in range(MAX_PHASE_CHANGES + 1):
        remaining = period - elapsed
        end, heat = _propagate(arrays, z, in_contact, zone, remaining)
        change = (
            _first_change(arrays, z, in_contact, zone, remaining, end)
            if changes < MAX_PHASE_CHANGES
            else -1.0
        )
        duration = remaining if change < 0.0 else change
        if change >= 0.0:
            end, heat = _propagate(arrays, z, in_contact, zone, change)
        if not in_contact:
            s[S_AIR_TIME] += duration
        if zone != FREE:
            s[S_END_STOP_TIME] += duration
        dissipated += heat
        z = end
        elapsed += duration
        if change < 0.0:
            break
        in_contact, zone = _phase_at(scalars, z, in_contact, zone)
    s[S_IN_CONTACT] = 1.0 if in_contact else 0.0
    s[S_ZONE] = zone
    s[S_BODY_VELOCITY], s[S_WHEEL_VELOCITY] = z[0], z[1]
    s[S_BODY_POSITION], s[S_WHEEL_POSITION] = z[2], z[3]
    s[S_HELD_FORCE] = actuator_force_n
    travel = z[2] - z[3]
    if scalars[C_HAS_STOPS] != 0.0:
        s[S_END_STOP_J] += _stop_potential_j(scalars, travel) - start_potential + dissipated
    return float(actuator_force_n * (travel - (xb - xw)))


@kernel
def _phase_at(
    scalars: FloatArray, z: FloatArray, previous_contact: bool, previous_zone: int
) -> tuple[bool, int]:
    """The phase a state is in: the tyre in contact while it would push (or when it just
    touched down and is pressing on), the zone of its travel (on a stop's edge, the zone it
    is moving into). The previous phase decides a state exactly at an edge that is not
    moving."""
    force = _tire_force_n(scalars, z[3], z[4])
    if force != 0.0:
        contact = force > 0.0
    else:
        closing = z[5] - z[1]
        contact = closing >= 0.0 if closing != 0.0 else previous_contact
    zone = FREE
    if scalars[C_HAS_STOPS] != 0.0:
        travel, rate = z[2] - z[3], z[0] - z[1]
        zone = _zone_of(scalars, travel)
        if zone == FREE:
            if travel == scalars[C_EXTENSION] and rate > 0.0:
                zone = EXTENSION_STOP
            elif travel == scalars[C_COMPRESSION] and rate < 0.0:
                zone = COMPRESSION_STOP
    return contact, zone


@kernel
def _margins(
    scalars: FloatArray, state: FloatArray, in_contact: bool, zone: int, out: FloatArray
) -> int:
    """How far ``state`` is from leaving its phase, one value per way out (the tyre force, the
    travel to each edge it can cross), into ``out``; all are at least zero while it is in the
    phase. Returns how many ways out there are."""
    force = _tire_force_n(scalars, state[3], state[4])
    out[0] = force if in_contact else -force
    if scalars[C_HAS_STOPS] == 0.0:
        return 1
    travel = state[2] - state[3]
    if zone == FREE:
        out[1] = scalars[C_EXTENSION] - travel
        out[2] = travel - scalars[C_COMPRESSION]
        return 3
    out[1] = (
        travel - scalars[C_EXTENSION] if zone == EXTENSION_STOP else scalars[C_COMPRESSION] - travel
    )
    return 2


@kernel
def _van_loan(
    matrix: FloatArray, weight: FloatArray, duration_s: float
) -> tuple[FloatArray, FloatArray]:
    """``exp(M t)`` and ``\\int_0^t exp(M' s) W exp(M s) ds`` (Van Loan, 1978), so that the
    integral of ``z' W z`` along the exact solution from ``z0`` is ``z0' G z0``.
    """
    n = matrix.shape[0]
    block = np.zeros((2 * n, 2 * n))
    block[:n, :n] = -matrix.T
    block[:n, n:] = weight
    block[n:, n:] = matrix
    exponential = expm(block * duration_s)
    propagator = np.ascontiguousarray(exponential[n:, n:])
    return propagator, _product(
        np.ascontiguousarray(propagator.T), np.ascontiguousarray(exponential[:n, n:])
    )


@kernel
def _propagate(
    arrays: PlantArrays, z: FloatArray, in_contact: bool, zone: int, duration_s: float
) -> tuple[FloatArray, float]:
    """The exact state ``duration_s`` on in the phase, and the stop damping's heat over it."""
    if duration_s <= 0.0:
        return z, 0.0
    index = _phase_index(in_contact, zone)
    stopped = zone != FREE
    if duration_s == arrays[0][C_PERIOD]:
        end = _apply(arrays[5][index], z)
        return end, _quadratic(arrays[6][index], z) if stopped else 0.0
    if stopped:
        propagator, heat = _van_loan(arrays[4][index], arrays[8], duration_s)
        return _apply(propagator, z), _quadratic(heat, z)
    return _apply(expm(arrays[4][index] * duration_s), z), 0.0


@kernel
def _first_change(
    arrays: PlantArrays,
    z: FloatArray,
    in_contact: bool,
    zone: int,
    duration_s: float,
    end: FloatArray,
) -> float:
    """When inside ``duration_s`` the state first leaves its phase (to within 1e-12 of the
    period), or -1."""
    scalars = arrays[0]
    index = _phase_index(in_contact, zone)
    matrix = arrays[4][index]
    at_low = np.zeros(3)
    at_high = np.zeros(3)
    ways = _margins(scalars, z, in_contact, zone, at_low)
    previous, found = 0.0, -1.0
    whole = duration_s == scalars[C_PERIOD]
    margins = np.zeros(3)
    for sample in range(1, PHASE_SAMPLES + 1):
        at = duration_s * sample / PHASE_SAMPLES
        if sample == PHASE_SAMPLES:
            state = end
        elif whole:
            state = _apply(arrays[7][index, sample - 1], z)
        else:
            state = _apply(expm(matrix * at), z)
        _margins(scalars, state, in_contact, zone, margins)
        if _lowest(margins, ways) < 0.0:
            found = at
            at_high[:] = margins
            break
        previous = at
        at_low[:] = margins
    if found < 0.0:
        return -1.0
    first = np.inf
    for way in range(ways):
        if at_high[way] < 0.0:
            first = min(
                first,
                _crossing(
                    scalars,
                    matrix,
                    z,
                    in_contact,
                    zone,
                    way,
                    previous,
                    found,
                    at_low[way],
                    at_high[way],
                ),
            )
    return float(first)


@kernel
def _lowest(margins: FloatArray, ways: int) -> float:
    lowest = margins[0]
    for way in range(1, ways):
        lowest = min(lowest, margins[way])
    return float(lowest)


@kernel
def _crossing(
    scalars: FloatArray,
    matrix: FloatArray,
    z: FloatArray,
    in_contact: bool,
    zone: int,
    way: int,
    low_s: float,
    high_s: float,
    low_value: float,
    high_value: float,
) -> float:
    """The first time past which margin ``way`` (at least zero at ``low_s``, negative at
    ``high_s``) is negative, to within 1e-12 of the period: regula falsi with the Illinois
    modification, so that both ends of the bracket close in a few evaluations."""
    tolerance = 1e-12 * scalars[C_PERIOD]
    margins = np.zeros(3)
    moved = 0
    count = 0
    while high_s - low_s > tolerance:
        guess = illinois_guess(low_s, high_s, low_value, high_value, count)
        count += 1
        _margins(scalars, _apply(expm(matrix * guess), z), in_contact, zone, margins)
        low_s, high_s, low_value, high_value, moved = illinois_narrowed(
            low_s, high_s, low_value, high_value, moved, guess, margins[way]
        )
    return float(high_s)


@kernel
def illinois_guess(
    low_s: float, high_s: float, low_value: float, high_value: float, count: int
) -> float:
    """The next point of a regula falsi on the bracket ``[low_s, high_s]``: the secant's root,
    or the midpoint every fourth try and wherever the secant leaves the bracket."""
    guess = (low_s * high_value - high_s * low_value) / (high_value - low_value)
    if count % 4 == 3 or not low_s < guess < high_s:
        guess = 0.5 * (low_s + high_s)
    return guess


@kernel
def illinois_narrowed(
    low_s: float,
    high_s: float,
    low_value: float,
    high_value: float,
    moved: int,
    guess: float,
    value: float,
) -> tuple[float, float, float, float, int]:
    """The bracket after the function took ``value`` at ``guess`` (negative: the root lies
    before it): the Illinois modification halves the value kept at an end that has not moved
    twice running, so both ends close in a few evaluations; ``moved`` is -1 when the high end
    moved last, 1 when the low one did."""
    if value < 0.0:
        if moved == -1:
            low_value *= 0.5
        return low_s, guess, low_value, value, -1
    if moved == 1:
        high_value *= 0.5
    return guess, high_s, value, high_value, 1
