"""Full-car plant (seven degrees of freedom): a rigid body in heave, pitch and roll on four
corners, each with its wheel, tyre, spring, damper, end stops and actuator force.

The body's heave ``z`` is that of its centre of mass, its pitch ``theta`` positive nose up and its
roll ``phi`` positive left side up, all from static equilibrium. Corner ``i``, ``x_i`` ahead of
the centre of mass (``a`` for the front corners, ``-b`` for the rear ones, ``a + b`` the
wheelbase) and ``y_i`` to its left (half the track width, either way), moves the body's point
above it by ``z_i = z + x_i theta + y_i phi`` (small angles). With ``p_i = z_i - z_wi`` the
suspension travel, the strut pushes the body up with

    S_i = -k_i p_i - c_i p_i' + F_i   (- k_e (p_i - e) - c_e p_i' beyond an end stop ``e``),

and the equations of motion are

    M z''           = sum S_i
    I_theta theta'' = sum x_i S_i
    I_phi phi''     = sum y_i S_i
    m_wi z_wi''     = -S_i + k_t,i (h_i - z_wi)       (tyre on the road)
    m_wi z_wi''     = -S_i - F_s,i                    (wheel in the air)

``F_s,i`` the corner's static tyre load (its share of the body's weight, ``M g b / (2 (a+b))`` at
the front, ``M g a / (2 (a+b))`` at the rear, and its wheel's weight). Each corner is the quarter
car of ``model.quarter_car`` with the body point ``z_i`` in place of its body mass: with
``I_theta = M a b``, ``a = b``, ``I_phi = M t^2 / 4`` and the same road under the left and right
wheels, every corner moves as that quarter car with a body of ``M / 4`` (the decoupled limit).

The plant is stepped as the quarter car is: the actuator forces held and the roads ramping over
each exchange period, every phase (each tyre on or off the road, each travel free or against a
stop) linear and integrated exactly through the matrix exponential, the moments a step changes
phase located on the exact solution, and the stops' damping heat from Van Loan's integral. Both
paths are compiled (:func:`full_car_observe`, :func:`full_car_advance`): the free phase (every
tyre on the road, every travel clear of its stops), where a step is one product with the
period's cached propagator, and the phased one, which builds each phase's propagator of order
27 by a scaled and squared Pade approximant and caches it by phase code. ``model.full_car_chain``
runs them in one loop with the corners' chains, and the ``full_car`` node calls the same steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import eigh

from suspension_regen.model.arrays import FloatArray
from suspension_regen.model.compiled import kernel
from suspension_regen.model.matrix_exponential import expm
from suspension_regen.model.matrix_exponential import product as _product
from suspension_regen.model.quarter_car import (
    CHORD_ACCEL_BOUND_MPS2,
    COMPRESSION_STOP,
    CONTACT_CLEARANCE,
    EXTENSION_STOP,
    FREE,
    GRAVITY_MPS2,
    MAX_PHASE_CHANGES,
    PHASE_SAMPLES,
    EndStops,
    QuarterCarParameters,
    illinois_guess,
    illinois_narrowed,
)

CORNER_COUNT = 4
BODY_DOF = 3
DOF = BODY_DOF + CORNER_COUNT
V = 0
"""Velocities ``[z', theta', phi', z_w1' .. z_w4']`` start here in the augmented state."""
X = DOF
"""Positions ``[z, theta, phi, z_w1 .. z_w4]``."""
H = 2 * DOF
"""Road heights under the four wheels."""
HD = H + CORNER_COUNT
"""Their rates (the ramp over the step)."""
F = HD + CORNER_COUNT
"""Actuator forces (held over the step)."""
ONE = F + CORNER_COUNT
SIZE = ONE + 1
"""Size of the augmented state ``z`` of ``z' = M z``: velocities, positions, roads, their rates,
forces, and 1."""
CORNER_OUTPUTS = 9
"""Per corner, the quarter car's observed state (``QuarterCarState``'s fields)."""
FullCarArrays = tuple[FloatArray, FloatArray, FloatArray, FloatArray]
"""The plant's constants as its compiled steps read them (``FullCar.arrays``): the corner
Jacobian (4 x 3), the corner table (``CORNER_COLUMNS``), the body's inverse mass and inertias,
and the exchange period (one element)."""
FullCarKernelState = tuple[
    FloatArray,
    FloatArray,
    NDArray[np.bool_],
    NDArray[np.int64],
    FloatArray,
    FullCarArrays,
    Any,
    FloatArray,
]
"""``FullCar.kernel_state``: the plant as its compiled steps take it."""


@dataclass(frozen=True)
class BodyParameters:
    """The rigid body: mass, inertias about its centre of mass, where the axles and the driver's
    seat are."""

    mass_kg: float
    pitch_inertia_kg_m2: float
    roll_inertia_kg_m2: float
    wheelbase_m: float
    cg_behind_front_axle_m: float
    """``a``: the rear axle is ``b = wheelbase - a`` behind the centre of mass."""
    track_width_m: float
    seat_ahead_of_cg_m: float = 0.0
    seat_left_of_cg_m: float = 0.0

    @property
    def lever_arms_m(self) -> tuple[FloatArray, FloatArray]:
        """``(x_i, y_i)`` of the corners (``kinds.CORNERS`` order) from the centre of mass."""
        a = self.cg_behind_front_axle_m
        b = self.wheelbase_m - a
        half = 0.5 * self.track_width_m
        return np.array([a, a, -b, -b]), np.array([half, -half, half, -half])

    @property
    def static_share_kg(self) -> FloatArray:
        """The body's mass each corner carries at rest: ``M b / (2 L)`` front, ``M a / (2 L)``
        rear."""
        a = self.cg_behind_front_axle_m
        b = self.wheelbase_m - a
        front = self.mass_kg * b / (2.0 * self.wheelbase_m)
        rear = self.mass_kg * a / (2.0 * self.wheelbase_m)
        return np.array([front, front, rear, rear])

    def corner_jacobian(self) -> FloatArray:
        """``J`` (4 x 3): the corners' body points ``J [z, theta, phi]``."""
        x, y = self.lever_arms_m
        return np.column_stack([np.ones(CORNER_COUNT), x, y])


def mass_and_stiffness(
    body: BodyParameters, corners: list[QuarterCarParameters]
) -> tuple[FloatArray, FloatArray]:
    """The undamped linear system ``M x'' + K x = 0`` of ``x = [z, theta, phi, z_w1 .. z_w4]``
    (every tyre on the road, every travel free), from the kinetic and potential energies:
    ``K`` is the Hessian of ``sum k_i (J_i q - z_wi)^2 / 2 + k_t,i z_wi^2 / 2``."""
    jacobian = body.corner_jacobian()
    mass = np.diag(
        [
            body.mass_kg,
            body.pitch_inertia_kg_m2,
            body.roll_inertia_kg_m2,
            *(corner.wheel_mass_kg for corner in corners),
        ]
    )
    stiffness = np.zeros((DOF, DOF))
    for i, corner in enumerate(corners):
        gradient = np.zeros(DOF)
        gradient[:BODY_DOF] = jacobian[i]
        gradient[BODY_DOF + i] = -1.0
        stiffness += corner.spring_stiffness_n_per_m * np.outer(gradient, gradient)
        stiffness[BODY_DOF + i, BODY_DOF + i] += corner.tire_stiffness_n_per_m
    return mass, stiffness


def natural_modes(
    body: BodyParameters, corners: list[QuarterCarParameters]
) -> tuple[FloatArray, FloatArray]:
    """Undamped natural frequencies (Hz, ascending) and mode shapes (columns, mass-normalised) of
    the linearised full car."""
    mass, stiffness = mass_and_stiffness(body, corners)
    eigenvalues, shapes = eigh(stiffness, mass)
    return np.sqrt(np.maximum(eigenvalues, 0.0)) / (2.0 * math.pi), shapes


class FullCar:
    """The seven-degree-of-freedom plant, stepped exactly at a fixed exchange period.

    Each corner reports what a quarter car reports (``observe``), with its body point in place of
    the quarter car's body, so each corner's energy chain and controller step as on a quarter car.
    Its steps are compiled (:func:`full_car_observe`, :func:`full_car_advance`); this class holds
    their state, constants and caches.

    Attributes:
        air_time_s, end_stop_time_s, end_stop_j: per corner, as ``QuarterCar``'s.
        body_accel: ``[z'', theta'', phi'']`` observed at the start of this step: the body's
            mean accelerations over the last step, ``(v[k] - v[k-1]) f_s`` (zero before the
            first). The acceleration at a step's start is the one the last step's held forces
            give, half a step old, and its RMS was first order in the step (issue 29: the
            shipped car's RMS pitch acceleration on grade B at 40 km/h 2.6 % above 8 kHz's at
            1 kHz).
        contact, zone: each corner's phase (its tyre on the road; its travel ``FREE`` or on a
            stop).
    """

    def __init__(
        self,
        body: BodyParameters,
        corners: list[QuarterCarParameters],
        stops: list[EndStops | None],
        period_s: float,
        initial_road_heights_m: FloatArray,
    ) -> None:
        self.body = body
        self.corners = corners
        shares = body.static_share_kg
        table = np.zeros((CORNER_COUNT, CORNER_COLUMNS))
        chord = CHORD_ACCEL_BOUND_MPS2 * period_s * period_s / 8.0
        for i, (corner, stop) in enumerate(zip(corners, stops, strict=True)):
            static_load = (shares[i] + corner.wheel_mass_kg) * GRAVITY_MPS2
            table[i, C_SPRING] = corner.spring_stiffness_n_per_m
            table[i, C_DAMPING] = corner.damping_n_s_per_m
            table[i, C_WHEEL_MASS] = corner.wheel_mass_kg
            table[i, C_TIRE] = corner.tire_stiffness_n_per_m
            table[i, C_STATIC_LOAD] = static_load
            table[i, C_CLEARANCE] = max(
                CONTACT_CLEARANCE * static_load, corner.tire_stiffness_n_per_m * chord
            )
            table[i, C_FREE_LOW] = -np.inf if stop is None else stop.compression_travel_m + chord
            table[i, C_FREE_HIGH] = np.inf if stop is None else stop.extension_travel_m - chord
            if stop is not None:
                table[i, C_HAS_STOP] = 1.0
                table[i, C_STOP_STIFFNESS] = stop.stiffness_n_per_m
                table[i, C_STOP_DAMPING] = stop.damping_n_s_per_m
                table[i, C_COMPRESSION] = stop.compression_travel_m
                table[i, C_EXTENSION] = stop.extension_travel_m
        inverse_body_mass = np.array(
            [1.0 / body.mass_kg, 1.0 / body.pitch_inertia_kg_m2, 1.0 / body.roll_inertia_kg_m2]
        )
        self.arrays: FullCarArrays = (
            np.ascontiguousarray(body.corner_jacobian()),
            table,
            inverse_body_mass,
            np.array([period_s]),
        )
        self.caches = _phase_caches()
        self.contact = np.ones(CORNER_COUNT, dtype=np.bool_)
        self.zone = np.full(CORNER_COUNT, FREE, dtype=np.int64)
        self.held_force_n = np.zeros(CORNER_COUNT)
        self.tallies: FloatArray = np.zeros((3, CORNER_COUNT))
        """Per corner: the air time, the time on a stop and the stops' energy."""
        self.body_accel = np.zeros(BODY_DOF)
        self.mean_body_accel = np.zeros(BODY_DOF)
        """The body's mean accelerations over the last step, which the next observation gives."""
        self.state = np.zeros(2 * DOF)
        self.state[DOF:] = self.equilibrium_m(np.asarray(initial_road_heights_m, dtype=float))
        self.kernel_state: FullCarKernelState = (
            self.state,
            self.held_force_n,
            self.contact,
            self.zone,
            self.tallies,
            self.arrays,
            self.caches,
            self.mean_body_accel,
        )
        """What the compiled steps take and update, in place: the state, the held forces, the
        phase, the tallies, the constants, the caches and the body's last mean accelerations."""

    @property
    def air_time_s(self) -> FloatArray:
        """Each tyre's time off the road (s)."""
        row: FloatArray = self.tallies[0]
        return row

    @property
    def end_stop_time_s(self) -> FloatArray:
        """Each travel's time on a stop (s)."""
        row: FloatArray = self.tallies[1]
        return row

    @property
    def end_stop_j(self) -> FloatArray:
        """The energy each corner's stops took (J): their damping's heat and the elastic energy
        they hold at the end."""
        row: FloatArray = self.tallies[2]
        return row

    def equilibrium_m(self, road_heights_m: FloatArray) -> FloatArray:
        """Positions at rest on these road heights with no actuator force (``K x = K_t h``)."""
        _, stiffness = mass_and_stiffness(self.body, self.corners)
        load = np.zeros(DOF)
        load[BODY_DOF:] = self.arrays[1][:, C_TIRE] * road_heights_m
        return np.asarray(np.linalg.solve(stiffness, load), dtype=np.float64)

    def observe(self, road_heights_m: FloatArray) -> FloatArray:
        """Each corner's state at the start of this step (4 x ``CORNER_OUTPUTS``, the fields of
        ``QuarterCarState``), with this step's road heights; sets ``body_accel``."""
        observed = np.zeros((CORNER_COUNT, CORNER_OUTPUTS))
        full_car_observe(
            self.kernel_state,
            np.ascontiguousarray(road_heights_m, dtype=np.float64),
            observed,
            self.body_accel,
        )
        return observed

    def advance(
        self,
        road_heights_m: FloatArray,
        next_road_heights_m: FloatArray,
        actuator_forces_n: FloatArray,
    ) -> FloatArray:
        """Move the plant one period on: roads ramping to the next heights, forces held.

        Returns:
            The work each corner's actuator force did on the plant in the step (J): its force
            times the change of its travel.
        """
        works = np.zeros(CORNER_COUNT)
        full_car_advance(
            self.kernel_state,
            np.ascontiguousarray(road_heights_m, dtype=np.float64),
            np.ascontiguousarray(next_road_heights_m, dtype=np.float64),
            np.ascontiguousarray(actuator_forces_n, dtype=np.float64),
            works,
        )
        return works

    def predict(
        self,
        road_heights_m: FloatArray,
        next_road_heights_m: FloatArray,
        probes_n: FloatArray,
    ) -> tuple[FloatArray, FloatArray]:
        """The corners' states at the next step under the forces held now (4 x
        ``CORNER_OUTPUTS``), and corner ``i``'s change per newton of corner ``j``'s force over
        the step, over ``probes_n`` (4 x 4 x ``CORNER_OUTPUTS``; :func:`full_car_predict`); the
        plant does not move."""
        prediction = np.zeros((CORNER_COUNT, CORNER_OUTPUTS))
        sensitivity = np.zeros((CORNER_COUNT, CORNER_COUNT, CORNER_OUTPUTS))
        full_car_predict(
            self.kernel_state,
            np.ascontiguousarray(road_heights_m, dtype=np.float64),
            np.ascontiguousarray(next_road_heights_m, dtype=np.float64),
            np.ascontiguousarray(probes_n, dtype=np.float64),
            prediction,
            sensitivity,
        )
        return prediction, sensitivity


(
    C_SPRING,
    C_DAMPING,
    C_WHEEL_MASS,
    C_TIRE,
    C_STATIC_LOAD,
    C_CLEARANCE,
    C_FREE_LOW,
    C_FREE_HIGH,
    C_HAS_STOP,
    C_STOP_STIFFNESS,
    C_STOP_DAMPING,
    C_COMPRESSION,
    C_EXTENSION,
) = range(13)
CORNER_COLUMNS = 13
"""Columns of the plant's corner table (``FullCarArrays``' second): each corner's spring,
damper, wheel mass, tyre stiffness, static tyre load, contact clearance, the free travel's bounds
(its stops less a step's chord), and its stops (whether it has them, their stiffness and damping,
the compression and extension travels at which they begin)."""
PHASE_CODES = 2**CORNER_COUNT * 3**CORNER_COUNT
"""How many phases the plant has: each tyre on or off, each travel free or on either stop."""
WHOLE_PERIOD, SAMPLE_INTERVAL = 1, 2
"""The durations whose propagators are kept: the whole period, the phase search's sample
interval of it (0: a duration not kept)."""


def _phase_caches() -> tuple[Any, Any, Any]:
    """The plant's caches, filled as its phases are met: each phase's matrix, and the
    propagators and stop heat matrices of the kept durations (keyed by phase code and duration
    kind)."""
    from numba import types
    from numba.typed import Dict

    matrix = types.float64[:, :]
    return (
        Dict.empty(key_type=types.int64, value_type=matrix),
        Dict.empty(key_type=types.int64, value_type=matrix),
        Dict.empty(key_type=types.int64, value_type=types.float64[:, :, :]),
    )


@kernel
def _phase_code(contact: NDArray[np.bool_], zone: NDArray[np.int64]) -> int:
    """The phase's index below ``PHASE_CODES``: per corner, its tyre (on or off) and its travel
    (free or on either stop)."""
    code = 0
    for i in range(CORNER_COUNT):
        code = code * 6 + (3 if contact[i] else 0) + zone[i] + 1
    return code


@kernel
def _edge_m(table: FloatArray, i: int, zone: int) -> float:
    if zone == EXTENSION_STOP:
        return float(table[i, C_EXTENSION])
    if zone == COMPRESSION_STOP:
        return float(table[i, C_COMPRESSION])
    return 0.0


@kernel
def _zone_of(table: FloatArray, i: int, travel_m: float) -> int:
    if table[i, C_HAS_STOP] == 0.0:
        return FREE
    if travel_m > table[i, C_EXTENSION]:
        return EXTENSION_STOP
    if travel_m < table[i, C_COMPRESSION]:
        return COMPRESSION_STOP
    return FREE


@kernel
def _potential_j(table: FloatArray, i: int, travel_m: float) -> float:
    """Elastic energy corner ``i``'s stops hold at this travel (``EndStops.potential_j``)."""
    zone = _zone_of(table, i, travel_m)
    if zone == FREE:
        return 0.0
    beyond = travel_m - _edge_m(table, i, zone)
    return float(0.5 * table[i, C_STOP_STIFFNESS] * beyond * beyond)


@kernel
def _strut_row(arrays: FullCarArrays, i: int, zone: int) -> FloatArray:
    """``S_i`` (the strut's force up on the body at corner ``i``) as a row on ``z``."""
    jacobian, table = arrays[0], arrays[1]
    row = np.zeros(SIZE)
    ks, cs = table[i, C_SPRING], table[i, C_DAMPING]
    constant = 0.0
    if zone != FREE and table[i, C_HAS_STOP] != 0.0:
        ks += table[i, C_STOP_STIFFNESS]
        cs += table[i, C_STOP_DAMPING]
        constant = table[i, C_STOP_STIFFNESS] * _edge_m(table, i, zone)
    for j in range(BODY_DOF):
        row[X + j] = -ks * jacobian[i, j]
        row[V + j] = -cs * jacobian[i, j]
    row[X + BODY_DOF + i] = ks
    row[V + BODY_DOF + i] = cs
    row[F + i] = 1.0
    row[ONE] = constant
    return row


@kernel
def _rate_row(jacobian: FloatArray, i: int) -> FloatArray:
    """The travel rate ``p_i'`` as a row on ``z``."""
    row = np.zeros(SIZE)
    for j in range(BODY_DOF):
        row[V + j] = jacobian[i, j]
    row[V + BODY_DOF + i] = -1.0
    return row


@kernel
def _phase_matrix(
    arrays: FullCarArrays, caches: Any, contact: NDArray[np.bool_], zone: NDArray[np.int64]
) -> FloatArray:
    """``z' = M z`` in one phase (each tyre on or off, each travel free or on a stop)."""
    code = _phase_code(contact, zone)
    if code in caches[0]:
        kept: FloatArray = caches[0][code]
        return kept
    jacobian, table, inverse_body_mass = arrays[0], arrays[1], arrays[2]
    matrix = np.zeros((SIZE, SIZE))
    for j in range(DOF):
        matrix[X + j, V + j] = 1.0
    for j in range(CORNER_COUNT):
        matrix[H + j, HD + j] = 1.0
    for i in range(CORNER_COUNT):
        strut = _strut_row(arrays, i, zone[i])
        for a in range(BODY_DOF):
            weight = inverse_body_mass[a] * jacobian[i, a]
            for b in range(SIZE):
                matrix[V + a, b] += weight * strut[b]
        tire = np.zeros(SIZE)
        if contact[i]:
            tire[H + i] = table[i, C_TIRE]
            tire[X + BODY_DOF + i] = -table[i, C_TIRE]
        else:
            tire[ONE] = -table[i, C_STATIC_LOAD]
        for b in range(SIZE):
            matrix[V + BODY_DOF + i, b] = (tire[b] - strut[b]) / table[i, C_WHEEL_MASS]
    caches[0][code] = matrix
    return matrix


@kernel
def _propagator(
    arrays: FullCarArrays,
    caches: Any,
    contact: NDArray[np.bool_],
    zone: NDArray[np.int64],
    duration_s: float,
    kept: int,
) -> tuple[FloatArray, FloatArray]:
    """``exp(M t)`` and, per corner on a stop, Van Loan's ``G_i`` (``z0' G_i z0`` is the heat
    its damping makes over ``t``); ``kept``: a duration whose propagator is kept
    (``WHOLE_PERIOD``, ``SAMPLE_INTERVAL``; 0 for none)."""
    key = _phase_code(contact, zone) * 3 + kept
    if kept != 0 and key in caches[1]:
        return caches[1][key], caches[2][key]
    table = arrays[1]
    matrix = _phase_matrix(arrays, caches, contact, zone)
    propagator = expm(matrix * duration_s)
    heat = np.zeros((CORNER_COUNT, SIZE, SIZE))
    for i in range(CORNER_COUNT):
        if zone[i] == FREE or table[i, C_HAS_STOP] == 0.0:
            continue
        rate = _rate_row(arrays[0], i)
        block = np.zeros((2 * SIZE, 2 * SIZE))
        for a in range(SIZE):
            for b in range(SIZE):
                block[a, b] = -matrix[b, a]
                block[a, SIZE + b] = table[i, C_STOP_DAMPING] * (rate[a] * rate[b])
                block[SIZE + a, SIZE + b] = matrix[a, b]
        exponential = expm(block * duration_s)
        heat[i] = _product(
            np.ascontiguousarray(propagator.T), np.ascontiguousarray(exponential[:SIZE, SIZE:])
        )
    if kept != 0:
        caches[1][key] = propagator
        caches[2][key] = heat
    return propagator, heat


@kernel
def _augmented_state(
    state: FloatArray, heights: FloatArray, rates: FloatArray, forces: FloatArray
) -> FloatArray:
    z = np.zeros(SIZE)
    z[: 2 * DOF] = state
    z[H : H + CORNER_COUNT] = heights
    z[HD : HD + CORNER_COUNT] = rates
    z[F : F + CORNER_COUNT] = forces
    z[ONE] = 1.0
    return z


@kernel
def _apply(matrix: FloatArray, z: FloatArray) -> FloatArray:
    """``matrix @ z`` through BLAS, as numpy computes it: a discontinuity at rest (a clutch or
    a stop deciding on a sign) turns a different rounding into a different drive."""
    out: FloatArray = np.dot(np.ascontiguousarray(matrix), np.ascontiguousarray(z))
    return out


@kernel
def _travels(jacobian: FloatArray, z: FloatArray) -> FloatArray:
    """The suspension travels ``p_i`` of an augmented state."""
    travel: FloatArray = _apply(jacobian, z[X : X + BODY_DOF]) - z[X + BODY_DOF : X + DOF]
    return travel


@kernel
def _tire_force_n(table: FloatArray, z: FloatArray, i: int) -> float:
    """``F_s,i + k_t,i (h_i - z_wi)``: the contact force tyre ``i`` would carry."""
    return float(table[i, C_STATIC_LOAD] + table[i, C_TIRE] * (z[H + i] - z[X + BODY_DOF + i]))


@kernel
def _clear(arrays: FullCarArrays, z: FloatArray) -> bool:
    """Whether every tyre pushes with margin and every travel is clear of its stops (by the
    chord a step's curvature may take), so that the free phase holds there."""
    table = arrays[1]
    travel = _travels(arrays[0], z)
    for i in range(CORNER_COUNT):
        if not (
            _tire_force_n(table, z, i) >= table[i, C_CLEARANCE]
            and table[i, C_FREE_LOW] < travel[i]
            and travel[i] < table[i, C_FREE_HIGH]
        ):
            return False
    return True


@kernel
def full_car_observe(
    plant: FullCarKernelState, heights: FloatArray, out: FloatArray, body_accel: FloatArray
) -> None:
    """Each corner's state at the start of this step into the rows of ``out`` (the fields of
    ``QuarterCarState``), the body's mean accelerations over the last step into ``body_accel``
    (``FullCar.body_accel``)."""
    state, held_force_n, contact, zone, _, arrays, caches, mean_body_accel = plant
    jacobian, table = arrays[0], arrays[1]
    z = _augmented_state(state, heights, np.zeros(CORNER_COUNT), held_force_n)
    rates = _apply(_phase_matrix(arrays, caches, contact, zone), z)
    for j in range(BODY_DOF):
        body_accel[j] = mean_body_accel[j]
    velocity = _apply(jacobian, z[V : V + BODY_DOF])
    position = _apply(jacobian, z[X : X + BODY_DOF])
    acceleration = _apply(jacobian, rates[V : V + BODY_DOF])
    for i in range(CORNER_COUNT):
        wheel = z[X + BODY_DOF + i]
        out[i, 0] = velocity[i]
        out[i, 1] = z[V + BODY_DOF + i]
        out[i, 2] = position[i]
        out[i, 3] = wheel
        out[i, 4] = acceleration[i]
        out[i, 5] = rates[V + BODY_DOF + i]
        out[i, 6] = position[i] - wheel
        out[i, 7] = wheel - heights[i]
        load = -table[i, C_TIRE] * (wheel - heights[i])
        out[i, 8] = load if contact[i] else -table[i, C_STATIC_LOAD]


@kernel
def _phase_at(
    arrays: FullCarArrays,
    z: FloatArray,
    previous_contact: NDArray[np.bool_],
) -> tuple[NDArray[np.bool_], NDArray[np.int64]]:
    """Each corner's phase, decided as ``quarter_car``'s is: the tyre on the road while it
    pushes (or, at exactly zero force, while it closes or was on it), the travel on a stop
    beyond its edge (or at the edge and moving onto it)."""
    jacobian, table = arrays[0], arrays[1]
    travel = _travels(jacobian, z)
    contact = np.zeros(CORNER_COUNT, dtype=np.bool_)
    zone = np.zeros(CORNER_COUNT, dtype=np.int64)
    for i in range(CORNER_COUNT):
        force = _tire_force_n(table, z, i)
        if force != 0.0:
            contact[i] = force > 0.0
        else:
            closing = z[HD + i] - z[V + BODY_DOF + i]
            contact[i] = closing >= 0.0 if closing != 0.0 else previous_contact[i]
        where = _zone_of(table, i, travel[i])
        if table[i, C_HAS_STOP] != 0.0 and where == FREE:
            rate = np.dot(np.ascontiguousarray(_rate_row(jacobian, i)), np.ascontiguousarray(z))
            if travel[i] == table[i, C_EXTENSION] and rate > 0.0:
                where = EXTENSION_STOP
            elif travel[i] == table[i, C_COMPRESSION] and rate < 0.0:
                where = COMPRESSION_STOP
        zone[i] = where
    return contact, zone


@kernel
def _margins(
    arrays: FullCarArrays, z: FloatArray, contact: NDArray[np.bool_], zone: NDArray[np.int64]
) -> FloatArray:
    """How far ``z`` is from leaving its phase, per corner and way out (tyre; either edge or
    the stop's edge): all at least zero in the phase, ``inf`` where there is no way out."""
    table = arrays[1]
    margins = np.full((CORNER_COUNT, 3), np.inf)
    travel = _travels(arrays[0], z)
    for i in range(CORNER_COUNT):
        force = _tire_force_n(table, z, i)
        margins[i, 0] = force if contact[i] else -force
        if table[i, C_HAS_STOP] == 0.0:
            continue
        if zone[i] == FREE:
            margins[i, 1] = table[i, C_EXTENSION] - travel[i]
            margins[i, 2] = travel[i] - table[i, C_COMPRESSION]
        elif zone[i] == EXTENSION_STOP:
            margins[i, 1] = travel[i] - table[i, C_EXTENSION]
        else:
            margins[i, 1] = table[i, C_COMPRESSION] - travel[i]
    return margins


@kernel
def _crossing(
    arrays: FullCarArrays,
    matrix: FloatArray,
    z: FloatArray,
    contact: NDArray[np.bool_],
    zone: NDArray[np.int64],
    corner: int,
    way: int,
    low_s: float,
    high_s: float,
    low_value: float,
    high_value: float,
) -> float:
    """The first time past which margin ``(corner, way)`` is negative (regula falsi, Illinois),
    as ``quarter_car``'s."""
    tolerance = 1e-12 * arrays[3][0]
    moved = count = 0
    while high_s - low_s > tolerance:
        guess = illinois_guess(low_s, high_s, low_value, high_value, count)
        count += 1
        value = _margins(arrays, _apply(expm(matrix * guess), z), contact, zone)[corner, way]
        low_s, high_s, low_value, high_value, moved = illinois_narrowed(
            low_s, high_s, low_value, high_value, moved, guess, value
        )
    return high_s


@kernel
def _first_change(
    arrays: FullCarArrays,
    caches: Any,
    z: FloatArray,
    contact: NDArray[np.bool_],
    zone: NDArray[np.int64],
    duration_s: float,
    end: FloatArray,
    whole: bool,
) -> float:
    """When inside ``duration_s`` the state first leaves its phase (to within 1e-12 of the
    period), or -1: sampled at ``PHASE_SAMPLES`` points, then located on the exact solution."""
    kept = SAMPLE_INTERVAL if whole else 0
    step, _ = _propagator(arrays, caches, contact, zone, duration_s / PHASE_SAMPLES, kept)
    low_margins = _margins(arrays, z, contact, zone)
    previous, state = 0.0, z
    for sample in range(1, PHASE_SAMPLES + 1):
        at = duration_s * sample / PHASE_SAMPLES
        state = end if sample == PHASE_SAMPLES else _apply(step, state)
        margins = _margins(arrays, state, contact, zone)
        if np.min(margins) < 0.0:
            matrix = _phase_matrix(arrays, caches, contact, zone)
            first = np.inf
            for i in range(CORNER_COUNT):
                for way in range(3):
                    if margins[i, way] < 0.0:
                        first = min(
                            first,
                            _crossing(
                                arrays,
                                matrix,
                                z,
                                contact,
                                zone,
                                i,
                                way,
                                previous,
                                at,
                                low_margins[i, way],
                                margins[i, way],
                            ),
                        )
            return first
        previous, low_margins = at, margins
    return -1.0


@kernel
def _advance_in_phases(
    arrays: FullCarArrays,
    caches: Any,
    contact: NDArray[np.bool_],
    zone: NDArray[np.int64],
    tallies: FloatArray,
    z: FloatArray,
) -> FloatArray:
    """One step near or across a change of phase of any corner: each phase's exact solution,
    switched at every lift-off, touchdown, and arrival at or departure from a stop; the phase
    and the tallies (air time, time on a stop, the stops' energy) updated."""
    table, period = arrays[1], arrays[3][0]
    travel = _travels(arrays[0], z)
    start = np.zeros(CORNER_COUNT)
    for i in range(CORNER_COUNT):
        start[i] = _potential_j(table, i, travel[i])
    now_contact, now_zone = _phase_at(arrays, z, contact)
    elapsed = 0.0
    heat = np.zeros(CORNER_COUNT)
    for changes in range(MAX_PHASE_CHANGES + 1):
        remaining = period - elapsed
        whole = elapsed == 0.0
        kept = WHOLE_PERIOD if whole else 0
        propagator, heats = _propagator(arrays, caches, now_contact, now_zone, remaining, kept)
        end = _apply(propagator, z)
        change = -1.0
        if changes < MAX_PHASE_CHANGES:
            change = _first_change(arrays, caches, z, now_contact, now_zone, remaining, end, whole)
        duration = remaining if change < 0.0 else change
        if change >= 0.0:
            propagator, heats = _propagator(arrays, caches, now_contact, now_zone, change, 0)
            end = _apply(propagator, z)
        for i in range(CORNER_COUNT):
            if not now_contact[i]:
                tallies[0, i] += duration
            if now_zone[i] != FREE:
                tallies[1, i] += duration
                heat[i] += np.sum(_apply(np.ascontiguousarray(heats[i]), z) * z)
        z = end
        elapsed += duration
        if change < 0.0:
            break
        now_contact, now_zone = _phase_at(arrays, z, now_contact)
    contact[:] = now_contact
    zone[:] = now_zone
    travel = _travels(arrays[0], z)
    for i in range(CORNER_COUNT):
        if table[i, C_HAS_STOP] != 0.0:
            tallies[2, i] += _potential_j(table, i, travel[i]) - start[i] + heat[i]
    return z


@kernel
def full_car_advance(
    plant: FullCarKernelState,
    heights: FloatArray,
    next_heights: FloatArray,
    forces: FloatArray,
    works: FloatArray,
) -> None:
    """Move the plant one period on: roads ramping to the next heights, forces held; each
    actuator's work over the step (its force times the change of its travel) into ``works``.
    A period that starts and ends clear of every change of phase is one product with the free
    phase's propagator; any other, each phase's exact solution (:func:`_advance_in_phases`)."""
    state, held_force_n, contact, zone, tallies, arrays, caches, mean_body_accel = plant
    period = arrays[3][0]
    rates = (next_heights - heights) / period
    z = _augmented_state(state, heights, rates, forces)
    start_travel = _travels(arrays[0], z)
    free = True
    for i in range(CORNER_COUNT):
        free = free and contact[i] and zone[i] == FREE
    end = z
    advanced = False
    if free and _clear(arrays, z):
        propagator, _ = _propagator(arrays, caches, contact, zone, period, WHOLE_PERIOD)
        end = _apply(propagator, z)
        advanced = _clear(arrays, end)
    if not advanced:
        end = _advance_in_phases(arrays, caches, contact, zone, tallies, z)
    for j in range(BODY_DOF):
        mean_body_accel[j] = (end[V + j] - z[V + j]) / period
    state[:] = end[: 2 * DOF]
    held_force_n[:] = forces
    end_travel = _travels(arrays[0], end)
    for i in range(CORNER_COUNT):
        works[i] = forces[i] * (end_travel[i] - start_travel[i])


@kernel
def _predicted_corners(
    plant: FullCarKernelState,
    heights: FloatArray,
    next_heights: FloatArray,
    forces: FloatArray,
    out: FloatArray,
) -> None:
    """Each corner's state at the next step were the plant advanced under ``forces`` (the rows
    of ``out``, as :func:`full_car_observe` gives them); the plant is left as it was."""
    state, held_force_n, contact, zone, tallies, arrays, caches, mean_body_accel = plant
    ahead = (
        state.copy(),
        held_force_n.copy(),
        contact.copy(),
        zone.copy(),
        tallies.copy(),
        arrays,
        caches,
        mean_body_accel.copy(),
    )
    full_car_advance(ahead, heights, next_heights, forces, np.zeros(CORNER_COUNT))
    full_car_observe(ahead, next_heights, out, np.zeros(BODY_DOF))


@kernel
def full_car_predict(
    plant: FullCarKernelState,
    heights: FloatArray,
    next_heights: FloatArray,
    probes_n: FloatArray,
    prediction: FloatArray,
    sensitivity: FloatArray,
) -> None:
    """The corners' states at the next step if the forces the plant holds now are held over this
    one too (the rows of ``prediction``), and corner ``i``'s change per newton of corner ``j``'s
    force over the step (``sensitivity[i, j]``), each from a prediction with that force
    ``probes_n[j]`` apart; the plant is left as it was. The full car's coupling in the
    pipelined exchange, as :func:`quarter_car.plant_predict` is a corner's: through the body,
    every corner's force moves every corner, and a corner corrects its prediction with all four
    forces' changes, exactly wherever the plant stays in one phase over the step."""
    held = plant[1]
    _predicted_corners(plant, heights, next_heights, held.copy(), prediction)
    probed = np.zeros((CORNER_COUNT, CORNER_OUTPUTS))
    for j in range(CORNER_COUNT):
        forces = held.copy()
        forces[j] += probes_n[j]
        _predicted_corners(plant, heights, next_heights, forces, probed)
        for i in range(CORNER_COUNT):
            for field in range(CORNER_OUTPUTS):
                sensitivity[i, j, field] = (probed[i, field] - prediction[i, field]) / probes_n[j]


@kernel
def corrected_corner_state(
    prediction: FloatArray, sensitivity: FloatArray, force_changes_n: FloatArray, out: FloatArray
) -> None:
    """A corner's predicted state (:func:`full_car_predict`'s row) corrected for every corner's
    force over the step ``force_changes_n`` away from the one the prediction held, with the
    corner's sensitivity to each (its ``4 x CORNER_OUTPUTS`` rows), into ``out``."""
    for field in range(len(out)):
        value = prediction[field]
        for other in range(CORNER_COUNT):
            value += sensitivity[other, field] * force_changes_n[other]
        out[field] = value


__all__ = [
    "BodyParameters",
    "FullCar",
    "FullCarKernelState",
    "corrected_corner_state",
    "full_car_advance",
    "full_car_observe",
    "full_car_predict",
    "mass_and_stiffness",
    "natural_modes",
]
