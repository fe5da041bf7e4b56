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
phase located on the exact solution, and the stops' damping heat from Van Loan's integral. The
free phase (every tyre on the road, every travel clear of its stops), where a step is one product
with the period's propagator, is compiled (:func:`full_car_observe`,
:func:`full_car_free_advance`), and ``model.full_car_chain`` runs it in one loop with the
corners' chains; the phased path, a few matrix exponentials of order 27, is numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh, expm

from suspension_regen.model.arrays import FloatArray
from suspension_regen.model.compiled import kernel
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
FullCarArrays = tuple[FloatArray, ...]
"""The plant's constants as its compiled free-phase steps read them (``FullCar.kernel_arrays``):
the corner Jacobian, the static tyre loads, the tyre stiffnesses, the contact clearances, the
free travel's bounds, the free phase's matrix and its propagator over one period."""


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

    Attributes:
        air_time_s, end_stop_time_s, end_stop_j: per corner, as ``QuarterCar``'s.
        body_accel: ``[z'', theta'', phi'']`` observed at the start of this step.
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
        self.stops = stops
        self.period_s = period_s
        self.jacobian = body.corner_jacobian()
        self.inverse_body_mass = np.array(
            [1.0 / body.mass_kg, 1.0 / body.pitch_inertia_kg_m2, 1.0 / body.roll_inertia_kg_m2]
        )
        shares = body.static_share_kg
        self.static_load_n = np.array(
            [(shares[i] + corner.wheel_mass_kg) * GRAVITY_MPS2 for i, corner in enumerate(corners)]
        )
        self.tire_stiffness = np.array([corner.tire_stiffness_n_per_m for corner in corners])
        chord = CHORD_ACCEL_BOUND_MPS2 * period_s * period_s / 8.0
        self.clearance_n = np.maximum(
            CONTACT_CLEARANCE * self.static_load_n, self.tire_stiffness * chord
        )
        self.free_low = np.array(
            [-np.inf if stop is None else stop.compression_travel_m + chord for stop in stops]
        )
        self.free_high = np.array(
            [np.inf if stop is None else stop.extension_travel_m - chord for stop in stops]
        )
        self._matrices: dict[tuple[tuple[bool, ...], tuple[int, ...]], FloatArray] = {}
        self._propagators: dict[tuple[tuple[bool, ...], tuple[int, ...], int], FloatArray] = {}
        self._heat: dict[tuple[tuple[bool, ...], tuple[int, ...], int], FloatArray] = {}
        self._free_arrays: FullCarArrays | None = None
        self.contact = [True] * CORNER_COUNT
        self.zone = [FREE] * CORNER_COUNT
        self.held_force_n = np.zeros(CORNER_COUNT)
        self.air_time_s = np.zeros(CORNER_COUNT)
        self.end_stop_time_s = np.zeros(CORNER_COUNT)
        self.end_stop_j = np.zeros(CORNER_COUNT)
        self.body_accel = np.zeros(BODY_DOF)
        self.state = np.zeros(2 * DOF)
        self.state[DOF:] = self.equilibrium_m(np.asarray(initial_road_heights_m, dtype=float))

    @property
    def free_arrays(self) -> FullCarArrays:
        """The constants of the compiled free-phase steps (:data:`FullCarArrays`), made once."""
        if self._free_arrays is None:
            self._free_arrays = self._kernel_arrays()
        return self._free_arrays

    def _kernel_arrays(self) -> FullCarArrays:
        everywhere = (True,) * CORNER_COUNT, (FREE,) * CORNER_COUNT
        propagator, _ = self._propagator(*everywhere, self.period_s, 1)
        return (
            np.ascontiguousarray(self.jacobian),
            self.static_load_n,
            self.tire_stiffness,
            self.clearance_n,
            self.free_low,
            self.free_high,
            np.ascontiguousarray(self.phase_matrix(*everywhere)),
            np.ascontiguousarray(propagator),
        )

    def all_free(self) -> bool:
        """Whether every tyre is on the road and every travel clear of its stops: the phase the
        compiled steps (``full_car_observe``, ``full_car_free_advance``) take."""
        return all(self.contact) and all(zone == FREE for zone in self.zone)

    # The linear system of each phase -------------------------------------------------------

    def equilibrium_m(self, road_heights_m: FloatArray) -> FloatArray:
        """Positions at rest on these road heights with no actuator force (``K x = K_t h``)."""
        _, stiffness = mass_and_stiffness(self.body, self.corners)
        load = np.zeros(DOF)
        load[BODY_DOF:] = self.tire_stiffness * road_heights_m
        return np.asarray(np.linalg.solve(stiffness, load), dtype=np.float64)

    def _strut_row(self, i: int, zone: int) -> FloatArray:
        """``S_i`` (the strut's force up on the body at corner ``i``) as a row on ``z``."""
        corner = self.corners[i]
        row = np.zeros(SIZE)
        ks, cs = corner.spring_stiffness_n_per_m, corner.damping_n_s_per_m
        stop = self.stops[i]
        constant = 0.0
        if zone != FREE and stop is not None:
            ks += stop.stiffness_n_per_m
            cs += stop.damping_n_s_per_m
            constant = stop.stiffness_n_per_m * stop.edge_m(zone)
        row[X : X + BODY_DOF] = -ks * self.jacobian[i]
        row[X + BODY_DOF + i] = ks
        row[V : V + BODY_DOF] = -cs * self.jacobian[i]
        row[V + BODY_DOF + i] = cs
        row[F + i] = 1.0
        row[ONE] = constant
        return row

    def phase_matrix(self, contact: tuple[bool, ...], zone: tuple[int, ...]) -> FloatArray:
        """``z' = M z`` in one phase (each tyre on or off, each travel free or on a stop)."""
        key = (contact, zone)
        matrix = self._matrices.get(key)
        if matrix is not None:
            return matrix
        matrix = np.zeros((SIZE, SIZE))
        matrix[X : X + DOF, V : V + DOF] = np.eye(DOF)
        matrix[H : H + CORNER_COUNT, HD : HD + CORNER_COUNT] = np.eye(CORNER_COUNT)
        for i in range(CORNER_COUNT):
            strut = self._strut_row(i, zone[i])
            matrix[V : V + BODY_DOF] += np.outer(self.inverse_body_mass * self.jacobian[i], strut)
            tire = np.zeros(SIZE)
            if contact[i]:
                tire[H + i] = self.tire_stiffness[i]
                tire[X + BODY_DOF + i] = -self.tire_stiffness[i]
            else:
                tire[ONE] = -self.static_load_n[i]
            matrix[V + BODY_DOF + i] = (tire - strut) / self.corners[i].wheel_mass_kg
        self._matrices[key] = matrix
        return matrix

    def _rate_row(self, i: int) -> FloatArray:
        """The travel rate ``p_i'`` as a row on ``z``."""
        row = np.zeros(SIZE)
        row[V : V + BODY_DOF] = self.jacobian[i]
        row[V + BODY_DOF + i] = -1.0
        return row

    def _propagator(
        self, contact: tuple[bool, ...], zone: tuple[int, ...], duration_s: float, cached: int
    ) -> tuple[FloatArray, FloatArray]:
        """``exp(M t)`` and, per corner on a stop, Van Loan's ``G_i`` (``z0' G_i z0`` is the heat
        its damping makes over ``t``); ``cached`` names a duration worth keeping (0: none, 1: the
        whole period, 2: a sample interval of it)."""
        key = (contact, zone, cached)
        if cached and key in self._propagators:
            return self._propagators[key], self._heat[key]
        matrix = self.phase_matrix(contact, zone)
        propagator = expm(matrix * duration_s)
        heat = np.zeros((CORNER_COUNT, SIZE, SIZE))
        for i in range(CORNER_COUNT):
            stop = self.stops[i]
            if zone[i] == FREE or stop is None:
                continue
            rate = self._rate_row(i)
            weight = stop.damping_n_s_per_m * np.outer(rate, rate)
            block = np.zeros((2 * SIZE, 2 * SIZE))
            block[:SIZE, :SIZE] = -matrix.T
            block[:SIZE, SIZE:] = weight
            block[SIZE:, SIZE:] = matrix
            exponential = expm(block * duration_s)
            heat[i] = propagator.T @ exponential[:SIZE, SIZE:]
        if cached:
            self._propagators[key], self._heat[key] = propagator, heat
        return propagator, heat

    # Stepping ------------------------------------------------------------------------------

    def _augmented(self, heights: FloatArray, rates: FloatArray, forces: FloatArray) -> FloatArray:
        z = np.zeros(SIZE)
        z[: 2 * DOF] = self.state
        z[H : H + CORNER_COUNT] = heights
        z[HD : HD + CORNER_COUNT] = rates
        z[F : F + CORNER_COUNT] = forces
        z[ONE] = 1.0
        return z

    def travel_m(self, z: FloatArray) -> FloatArray:
        """The suspension travels ``p_i`` of an augmented state."""
        return np.asarray(
            self.jacobian @ z[X : X + BODY_DOF] - z[X + BODY_DOF : X + DOF], dtype=np.float64
        )

    def tire_force_n(self, z: FloatArray) -> FloatArray:
        """``F_s,i + k_t,i (h_i - z_wi)``: the contact force each tyre would carry."""
        return np.asarray(
            self.static_load_n
            + self.tire_stiffness * (z[H : H + CORNER_COUNT] - z[X + BODY_DOF : X + DOF]),
            dtype=np.float64,
        )

    def observe(self, road_heights_m: FloatArray) -> FloatArray:
        """Each corner's state at the start of this step (4 x ``CORNER_OUTPUTS``, the fields of
        ``QuarterCarState``), with this step's road heights; sets ``body_accel``. In the free
        phase, the compiled step's (:func:`full_car_observe`)."""
        heights = np.asarray(road_heights_m, dtype=float)
        if self.all_free():
            observed = np.zeros((CORNER_COUNT, CORNER_OUTPUTS))
            full_car_observe(
                self.state, self.held_force_n, self.free_arrays, heights, observed, self.body_accel
            )
            return observed
        z = self._augmented(heights, np.zeros(CORNER_COUNT), self.held_force_n)
        rates = self.phase_matrix(tuple(self.contact), tuple(self.zone)) @ z
        accel = rates[V : V + DOF]
        self.body_accel = accel[:BODY_DOF].copy()
        out = np.zeros((CORNER_COUNT, CORNER_OUTPUTS))
        velocities, positions = z[V : V + DOF], z[X : X + DOF]
        wheel = positions[BODY_DOF:]
        out[:, 0] = self.jacobian @ velocities[:BODY_DOF]
        out[:, 1] = velocities[BODY_DOF:]
        out[:, 2] = self.jacobian @ positions[:BODY_DOF]
        out[:, 3] = wheel
        out[:, 4] = self.jacobian @ accel[:BODY_DOF]
        out[:, 5] = accel[BODY_DOF:]
        out[:, 6] = out[:, 2] - wheel
        out[:, 7] = wheel - heights
        load = -self.tire_stiffness * (wheel - heights)
        out[:, 8] = np.where(self.contact, load, -self.static_load_n)
        return out

    def advance(
        self,
        road_heights_m: FloatArray,
        next_road_heights_m: FloatArray,
        actuator_forces_n: FloatArray,
    ) -> FloatArray:
        """Move the plant one period on: roads ramping to the next heights, forces held. A
        period that stays in the free phase is the compiled step's
        (:func:`full_car_free_advance`), any other the phased advance's.

        Returns:
            The work each corner's actuator force did on the plant in the step (J): its force
            times the change of its travel.
        """
        heights = np.asarray(road_heights_m, dtype=float)
        forces = np.asarray(actuator_forces_n, dtype=float)
        next_heights = np.asarray(next_road_heights_m, dtype=float)
        works = np.zeros(CORNER_COUNT)
        if self.all_free() and full_car_free_advance(
            self.state,
            self.held_force_n,
            self.free_arrays,
            heights,
            next_heights,
            forces,
            self.period_s,
            works,
        ):
            return works
        rates = (next_heights - heights) / self.period_s
        z = self._augmented(heights, rates, forces)
        start_travel = self.travel_m(z)
        end = self._advance_in_phases(z)
        self.state = end[: 2 * DOF].copy()
        self.held_force_n = forces.copy()
        return np.asarray(forces * (self.travel_m(end) - start_travel), dtype=np.float64)

    def _potential_j(self, i: int, travel_m: float) -> float:
        stop = self.stops[i]
        return 0.0 if stop is None else stop.potential_j(travel_m)

    def _advance_in_phases(self, z: FloatArray) -> FloatArray:
        """One step near or across a change of phase of any corner: each phase's exact solution,
        switched at every lift-off, touchdown, and arrival at or departure from a stop."""
        start = [self._potential_j(i, p) for i, p in enumerate(self.travel_m(z))]
        contact, zone = self._phase_at(z, tuple(self.contact), tuple(self.zone))
        elapsed = 0.0
        heat = np.zeros(CORNER_COUNT)
        for changes in range(MAX_PHASE_CHANGES + 1):
            remaining = self.period_s - elapsed
            whole = elapsed == 0.0
            propagator, heats = self._propagator(contact, zone, remaining, 1 if whole else 0)
            end = propagator @ z
            change = (
                self._first_change(z, contact, zone, remaining, end, whole)
                if changes < MAX_PHASE_CHANGES
                else -1.0
            )
            duration = remaining if change < 0.0 else change
            if change >= 0.0:
                propagator, heats = self._propagator(contact, zone, change, 0)
                end = propagator @ z
            for i in range(CORNER_COUNT):
                if not contact[i]:
                    self.air_time_s[i] += duration
                if zone[i] != FREE:
                    self.end_stop_time_s[i] += duration
                    heat[i] += float(z @ heats[i] @ z)
            z = end
            elapsed += duration
            if change < 0.0:
                break
            contact, zone = self._phase_at(z, contact, zone)
        self.contact, self.zone = list(contact), list(zone)
        for i, travel in enumerate(self.travel_m(z)):
            if self.stops[i] is not None:
                self.end_stop_j[i] += self._potential_j(i, travel) - start[i] + heat[i]
        return z

    def _phase_at(
        self, z: FloatArray, previous_contact: tuple[bool, ...], previous_zone: tuple[int, ...]
    ) -> tuple[tuple[bool, ...], tuple[int, ...]]:
        """Each corner's phase, decided as ``quarter_car._phase_at`` decides it."""
        force = self.tire_force_n(z)
        travel = self.travel_m(z)
        contact: list[bool] = []
        zone: list[int] = []
        for i in range(CORNER_COUNT):
            if force[i] != 0.0:
                contact.append(bool(force[i] > 0.0))
            else:
                closing = z[HD + i] - z[V + BODY_DOF + i]
                contact.append(bool(closing >= 0.0) if closing != 0.0 else previous_contact[i])
            stop = self.stops[i]
            where = FREE if stop is None else stop.zone(float(travel[i]))
            if stop is not None and where == FREE:
                rate = float(self._rate_row(i) @ z)
                if travel[i] == stop.extension_travel_m and rate > 0.0:
                    where = EXTENSION_STOP
                elif travel[i] == stop.compression_travel_m and rate < 0.0:
                    where = COMPRESSION_STOP
            zone.append(where)
        return tuple(contact), tuple(zone)

    def _margins(
        self, z: FloatArray, contact: tuple[bool, ...], zone: tuple[int, ...]
    ) -> FloatArray:
        """How far ``z`` is from leaving its phase, per corner and way out (tyre; either edge or
        the stop's edge): all at least zero in the phase, ``inf`` where there is no way out."""
        margins = np.full((CORNER_COUNT, 3), np.inf)
        force = self.tire_force_n(z)
        travel = self.travel_m(z)
        for i in range(CORNER_COUNT):
            margins[i, 0] = force[i] if contact[i] else -force[i]
            stop = self.stops[i]
            if stop is None:
                continue
            if zone[i] == FREE:
                margins[i, 1] = stop.extension_travel_m - travel[i]
                margins[i, 2] = travel[i] - stop.compression_travel_m
            elif zone[i] == EXTENSION_STOP:
                margins[i, 1] = travel[i] - stop.extension_travel_m
            else:
                margins[i, 1] = stop.compression_travel_m - travel[i]
        return margins

    def _first_change(
        self,
        z: FloatArray,
        contact: tuple[bool, ...],
        zone: tuple[int, ...],
        duration_s: float,
        end: FloatArray,
        whole: bool,
    ) -> float:
        """When inside ``duration_s`` the state first leaves its phase (to within 1e-12 of the
        period), or -1: sampled at ``PHASE_SAMPLES`` points, then located on the exact solution."""
        step, _ = self._propagator(contact, zone, duration_s / PHASE_SAMPLES, 2 if whole else 0)
        low_margins = self._margins(z, contact, zone)
        previous, state = 0.0, z
        for sample in range(1, PHASE_SAMPLES + 1):
            at = duration_s * sample / PHASE_SAMPLES
            state = end if sample == PHASE_SAMPLES else step @ state
            margins = self._margins(state, contact, zone)
            if np.min(margins) < 0.0:
                matrix = self.phase_matrix(contact, zone)
                first = math.inf
                for i, way in zip(*np.nonzero(margins < 0.0), strict=True):
                    first = min(
                        first,
                        self._crossing(
                            matrix,
                            z,
                            contact,
                            zone,
                            (int(i), int(way)),
                            previous,
                            at,
                            float(low_margins[i, way]),
                            float(margins[i, way]),
                        ),
                    )
                return first
            previous, low_margins = at, margins
        return -1.0

    def _crossing(
        self,
        matrix: FloatArray,
        z: FloatArray,
        contact: tuple[bool, ...],
        zone: tuple[int, ...],
        which: tuple[int, int],
        low_s: float,
        high_s: float,
        low_value: float,
        high_value: float,
    ) -> float:
        """The first time past which margin ``which`` is negative (regula falsi, Illinois), as
        ``quarter_car._crossing``."""
        tolerance = 1e-12 * self.period_s
        moved = count = 0
        while high_s - low_s > tolerance:
            guess = illinois_guess(low_s, high_s, low_value, high_value, count)
            count += 1
            value = float(self._margins(expm(matrix * guess) @ z, contact, zone)[which])
            low_s, high_s, low_value, high_value, moved = illinois_narrowed(
                low_s, high_s, low_value, high_value, moved, guess, value
            )
        return high_s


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
def _travels(jacobian: FloatArray, z: FloatArray) -> FloatArray:
    body_points: FloatArray = np.dot(jacobian, np.ascontiguousarray(z[X : X + BODY_DOF]))
    return body_points - z[X + BODY_DOF : X + DOF]


@kernel
def _clear_of_phase_changes(arrays: FullCarArrays, z: FloatArray) -> bool:
    """Whether every tyre pushes with margin and every travel is clear of its stops (by the
    chord a step's curvature may take), so that the free phase holds there."""
    static_load, tire_stiffness, clearance = arrays[1], arrays[2], arrays[3]
    free_low, free_high = arrays[4], arrays[5]
    travel = _travels(arrays[0], z)
    for i in range(CORNER_COUNT):
        force = static_load[i] + tire_stiffness[i] * (z[H + i] - z[X + BODY_DOF + i])
        if not (force >= clearance[i] and free_low[i] < travel[i] and travel[i] < free_high[i]):
            return False
    return True


@kernel
def full_car_observe(
    state: FloatArray,
    held_force_n: FloatArray,
    arrays: FullCarArrays,
    heights: FloatArray,
    out: FloatArray,
    body_accel: FloatArray,
) -> None:
    """``FullCar.observe`` in the free phase (every tyre on the road, every travel free): each
    corner's state into the rows of ``out``, the body's accelerations into ``body_accel``."""
    jacobian, tire_stiffness = arrays[0], arrays[2]
    z = _augmented_state(state, heights, np.zeros(CORNER_COUNT), held_force_n)
    rates = np.dot(arrays[6], z)
    accel = np.ascontiguousarray(rates[V : V + DOF])
    body_accel[:] = accel[:BODY_DOF]
    velocities = np.ascontiguousarray(z[V : V + DOF])
    positions = np.ascontiguousarray(z[X : X + DOF])
    body_velocity = np.dot(jacobian, np.ascontiguousarray(velocities[:BODY_DOF]))
    body_position = np.dot(jacobian, np.ascontiguousarray(positions[:BODY_DOF]))
    body_acceleration = np.dot(jacobian, np.ascontiguousarray(accel[:BODY_DOF]))
    for i in range(CORNER_COUNT):
        wheel = positions[BODY_DOF + i]
        out[i, 0] = body_velocity[i]
        out[i, 1] = velocities[BODY_DOF + i]
        out[i, 2] = body_position[i]
        out[i, 3] = wheel
        out[i, 4] = body_acceleration[i]
        out[i, 5] = accel[BODY_DOF + i]
        out[i, 6] = body_position[i] - wheel
        out[i, 7] = wheel - heights[i]
        out[i, 8] = -tire_stiffness[i] * (wheel - heights[i])


@kernel
def full_car_free_advance(
    state: FloatArray,
    held_force_n: FloatArray,
    arrays: FullCarArrays,
    heights: FloatArray,
    next_heights: FloatArray,
    forces: FloatArray,
    period_s: float,
    works: FloatArray,
) -> bool:
    """``FullCar.advance`` where the whole period stays in the free phase: the state, the held
    forces and each actuator's work (``works``) updated, and ``True``; ``False``, and nothing
    changed, where the start or the end of the period is not clear of a change of phase (the
    phased advance, ``FullCar.advance``, then takes the step)."""
    rates = (next_heights - heights) / period_s
    z = _augmented_state(state, heights, rates, forces)
    if not _clear_of_phase_changes(arrays, z):
        return False
    end = np.dot(arrays[7], z)
    if not _clear_of_phase_changes(arrays, end):
        return False
    start_travel = _travels(arrays[0], z)
    end_travel = _travels(arrays[0], end)
    state[:] = end[: 2 * DOF]
    held_force_n[:] = forces
    works[:] = forces * (end_travel - start_travel)
    return True


__all__ = [
    "BodyParameters",
    "FullCar",
    "full_car_free_advance",
    "full_car_observe",
    "mass_and_stiffness",
    "natural_modes",
]
