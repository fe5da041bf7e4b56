"""Linkage, gear, clutch and rotor driving the generator: the ``linkage_generator`` block.

Per exchange step the block takes the suspension travel and its rate at the start of
the step and the bus as the bridge sees it (Thevenin source of the previous step),
and returns the force the linkage puts on the suspension over the step:

- the linkage maps travel to disc angle (``LinkageInstallation``); the gear (ratio
  ``i``, efficiency ``eta``) multiplies the disc speed;
- the clutch couples the gear to the rotor: ``locked`` both ways; ``one_way`` (the
  paper's bearing) drives the rotor in one sense only, and otherwise the rotor
  freewheels, slowed by its electrical load and bearing friction; ``dual`` (a
  full-wave mechanical motion rectifier) drives it on both strokes;
- engaged, rotor and strut couple plastically at the start of the step (a common
  speed; the strut is a velocity source on the bench, its effective mass in the
  car), and the rotor runs at that speed through the step; with a torque limiter
  (``slip_torque_n_m``) a jump of speed larger than its torque allows in one step slips
  instead, over as many steps as it takes, also against a disc held at an end stop;
- the generator is integrated in sub-steps at that speed; its work, the friction
  and the rotor's change of speed are the torque the disc must supply, through the
  gear's efficiency, and by virtual work the force on the suspension;
- with an inverter (``drive`` other than ``off``) the machine is current-controlled
  toward the torque that makes a commanded force through the kinematics and the
  gear (``model.inverter``): ``regenerate`` only ever delivers energy to the bus,
  ``motor`` may draw it. The torque reaches the suspension only while the clutch is
  engaged (through a one-way clutch, only as a brake); with the gates off, or the
  bus below the drive's minimum voltage, the inverter's diodes are the diode bridge.

The speed over the step is taken from the start of the step; the plant's true
motion differs by second-order terms, which the run's energy audit shows as its
residual. The rotor inertia's share of that difference, the one that grows where the
plant's acceleration jumps inside a step, is carried and paid back through the force
(``_repay_inertial_defect``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from suspension_regen.model.arrays import FloatArray, Slot
from suspension_regen.model.compiled import kernel
from suspension_regen.model.generator import (
    COMMUTATION,
    COPPER,
    DC_CHARGE,
    DC_DRAWN,
    DC_ENERGY,
    DC_PEAK,
    DC_SQUARE,
    DIODE,
    EMF,
    MAGNETIC,
    SWITCH,
    ElectricalTally,
    Generator,
    GeneratorParameters,
    electrical_substep,
    is_idle,
    spin_at_speed,
    substeps_for,
)
from suspension_regen.model.inverter import (
    InverterParameters,
    bus_current_a,
    current_target,
    drive_step,
    phases_from_phasor,
    phasor_from_phases,
    regenerating_step,
    voltage_limit_v,
)
from suspension_regen.model.kinds import DRIVES, Clutch, Drive, Stroke
from suspension_regen.model.linkage import (
    LinkageInstallation,
    angle_curvature_rad_per_m2,
    angle_per_height_rad_per_m,
    disc_angle_for_height_rad,
)


@dataclass(frozen=True)
class DrivetrainParameters:
    """Gear stage, clutch and rotor."""

    gear_ratio: float
    gear_efficiency: float
    clutch: str
    one_way_engages_on: str
    rotor_inertia_kg_m2: float
    bearing_friction_n_m: float
    viscous_friction_n_m_s_per_rad: float
    torsional_stiffness_n_m_per_rad: float = math.inf
    """Linkage torsional stiffness at the disc (the paper's thin-walled cylinder); ``inf`` is
    rigid.
    """
    slip_torque_n_m: float = math.inf
    """The torque limiter between the gear and the rotor: the most torque (rotor side) that
    brings the rotor to the gear's speed when the clutch engages, or slows it against a disc
    held at an end stop; beyond it the limiter slips (``inf``: a rigid coupling, a plastic
    impact within one step)."""


class LinkageGeneratorStep(NamedTuple):
    """What the block reports for one exchange step."""

    force_n: float
    """Force on the suspension over the step (positive extends it, as the plant's actuator
    force).
    """
    disc_angle_rad: float
    disc_speed_rad_s: float
    disc_torque_n_m: float
    rotor_angle_rad: float
    rotor_speed_rad_s: float
    electromagnetic_torque_n_m: float
    engaged: bool
    end_stop: bool
    dc_charge_c: float
    dc_square_a2s: float
    dc_peak_current_a: float
    dc_energy_j: float
    """Energy the bridge delivered to the bus over the step."""
    mechanical_energy_j: float
    """Energy the linkage took from the suspension over the step (start-of-step rate)."""
    phase_currents_a: tuple[float, float, float]


(
    P_RATIO,
    P_EFFICIENCY,
    P_CLUTCH,
    P_DRIVE_SIGN,
    P_INERTIA,
    P_COULOMB,
    P_VISCOUS,
    P_TORSION,
    P_STRUT_MASS,
    P_PERIOD,
    P_INVERTER,
    P_SWITCH_OHM,
    P_CURRENT_LIMIT,
    P_MIN_BUS,
    P_INERTIA_COMPENSATION,
    P_ROD,
    P_RADIUS,
    P_STROKE_RATIO,
    P_MIN_ANGLE,
    P_MAX_ANGLE,
    P_OPERATING_HEIGHT,
    P_TRAVEL_LOW,
    P_TRAVEL_HIGH,
    P_SLIP_TORQUE,
    P_LOOP_COUNT,
) = range(25)
"""Slots of the block's parameter array (``LinkageGenerator.kernel_params``)."""
PARAMETER_SLOTS = 25
(
    S_ROTOR_SPEED,
    S_ROTOR_ANGLE,
    S_ENGAGED,
    S_INERTIAL_FORCE,
    S_INERTIAL_DISC_TORQUE,
    S_PREVIOUS_ACCEL,
    S_HAS_PREVIOUS_ACCEL,
    S_PAID_SPEED,
    S_HAS_PAID,
    S_PAID_COMMON,
    S_PAID_ACCEL,
    S_PAID_SENSE,
    S_PAID_ANGLE,
    S_TWIST,
    S_RESISTING,
    S_TORQUE_TARGET,
    S_DRIVE,
    S_FORCE_COMMAND,
    L_MECHANICAL,
    L_END_STOP,
    L_GEAR,
    L_FRICTION,
    L_CLUTCH,
    L_ROTOR_KINETIC,
    L_TORSION,
    L_ENGAGED_STEPS,
    L_END_STOP_STEPS,
    L_PEAK_DC,
    S_INERTIAL_DEFECT,
    S_LAST_INERTIAL_FORCE,
    S_LAST_TRAVEL,
    S_GEAR_INERTIAL,
    S_FREE_KINETIC,
    S_STEADY_SHARE,
    S_SLIPPING,
    L_FORCE_SQUARE,
    S_COMPENSATION,
    S_TARGET_SLOPE,
) = range(38)
"""Slots of the block's state array: the rotor, the clutch, what the last step paid for, the
ledger (``L_``), and the rotor inertia's energy defect (``repay_inertial_defect``)."""
STATE_SLOTS = 38
OUTPUT_SLOTS = len(LinkageGeneratorStep._fields) + 2
"""Slots of a step's output array: ``LinkageGeneratorStep``'s fields, the three phase currents
apart."""
LOCKED_CODE, ONE_WAY_CODE, DUAL_CODE = 0.0, 1.0, 2.0
CLUTCH_CODES = {Clutch.LOCKED: LOCKED_CODE, Clutch.ONE_WAY: ONE_WAY_CODE, Clutch.DUAL: DUAL_CODE}
OFF_CODE, MOTOR_CODE = Drive.OFF.code, Drive.MOTOR.code


class LinkageGeneratorLedger:
    """Energy totals of the mechanical and electrical side since the start of the run, read from
    the arrays the compiled step updates.

    ``mechanical_j`` is the sum of everything booked (drivetrain losses, rotor
    kinetic energy, machine losses and the energy delivered to the bus).
    """

    __slots__ = ("electrical", "state")

    mechanical_j = Slot(L_MECHANICAL)
    end_stop_j = Slot(L_END_STOP)
    gear_j = Slot(L_GEAR)
    friction_j = Slot(L_FRICTION)
    clutch_j = Slot(L_CLUTCH)
    rotor_kinetic_change_j = Slot(L_ROTOR_KINETIC)
    torsion_change_j = Slot(L_TORSION)
    peak_dc_current_a = Slot(L_PEAK_DC)
    force_square_n2_s = Slot(L_FORCE_SQUARE)
    """The integral of the linkage's force squared over time, within each step too (a step that
    reaches or leaves an end stop holds two forces), for its exact RMS."""

    def __init__(
        self, state: FloatArray | None = None, electrical: ElectricalTally | None = None
    ) -> None:
        self.state = np.zeros(STATE_SLOTS) if state is None else state
        self.electrical = ElectricalTally() if electrical is None else electrical

    @property
    def engaged_steps(self) -> int:
        """Steps in which the clutch carried torque."""
        return int(self.state[L_ENGAGED_STEPS])

    @property
    def end_stop_steps(self) -> int:
        """Steps that began with the disc at an end stop."""
        return int(self.state[L_END_STOP_STEPS])


class LinkageGenerator:
    """The linkage-generator block, stepped once per exchange period: the compiled
    :func:`linkage_generator_step` on the block's arrays."""

    def __init__(
        self,
        installation: LinkageInstallation,
        drivetrain: DrivetrainParameters,
        generator: GeneratorParameters,
        period_s: float,
        strut_mass_kg: float = math.inf,
        inverter: InverterParameters | None = None,
    ) -> None:
        if drivetrain.clutch not in tuple(Clutch):
            raise ValueError(f"unknown clutch {drivetrain.clutch!r}; allowed: {', '.join(Clutch)}")
        if drivetrain.one_way_engages_on not in tuple(Stroke):
            raise ValueError(
                f"unknown engaging stroke {drivetrain.one_way_engages_on!r}; allowed:"
                f" {', '.join(Stroke)}"
            )
        self.installation = installation
        self.drivetrain = drivetrain
        self.generator = Generator(generator)
        self.period_s = period_s
        self.strut_mass_kg = strut_mass_kg
        self.inverter = inverter
        self.state = np.zeros(STATE_SLOTS)
        self.ledger = LinkageGeneratorLedger(self.state)
        self.kernel_params = kernel_parameters(
            installation, drivetrain, period_s, strut_mass_kg, inverter
        )
        self._out = np.zeros(OUTPUT_SLOTS)

    def step(
        self,
        suspension_travel_m: float,
        travel_rate_mps: float,
        travel_accel_mps2: float,
        source_v: float,
        source_ohm: float,
        force_command_n: float = 0.0,
        drive: str = Drive.OFF,
    ) -> LinkageGeneratorStep:
        """Advance one exchange period; see the module docstring.

        Args:
            suspension_travel_m: travel at the start of the step.
            travel_rate_mps: its rate.
            travel_accel_mps2: its acceleration just before the step (drives the rotor
                inertia's reaction while the clutch stays engaged).
            source_v: bus Thevenin voltage as the bridge sees it.
            source_ohm: bus Thevenin resistance.
            force_command_n: force the inverter is to make on the suspension (positive extends it).
            drive: how the inverter may run this step, one of ``DRIVES``.
        """
        if drive not in DRIVES:
            raise ValueError(f"unknown drive {drive!r}; allowed: {', '.join(Drive)}")
        out = self._out
        linkage_generator_step(
            self.state,
            self.kernel_params,
            self.generator.current_state,
            self.ledger.electrical.values,
            self.generator.kernel_params,
            suspension_travel_m,
            travel_rate_mps,
            travel_accel_mps2,
            source_v,
            source_ohm,
            force_command_n,
            Drive(drive).code,
            out,
        )
        return step_from_output(out)


def step_from_output(out: FloatArray) -> LinkageGeneratorStep:
    """The ``LinkageGeneratorStep`` a step's output array holds."""
    values = out.tolist()
    return LinkageGeneratorStep(
        force_n=values[0],
        disc_angle_rad=values[1],
        disc_speed_rad_s=values[2],
        disc_torque_n_m=values[3],
        rotor_angle_rad=values[4],
        rotor_speed_rad_s=values[5],
        electromagnetic_torque_n_m=values[6],
        engaged=bool(values[7]),
        end_stop=bool(values[8]),
        dc_charge_c=values[9],
        dc_square_a2s=values[10],
        dc_peak_current_a=values[11],
        dc_energy_j=values[12],
        mechanical_energy_j=values[13],
        phase_currents_a=(values[14], values[15], values[16]),
    )


def kernel_parameters(
    installation: LinkageInstallation,
    drivetrain: DrivetrainParameters,
    period_s: float,
    strut_mass_kg: float,
    inverter: InverterParameters | None,
) -> FloatArray:
    """The parameter array :func:`linkage_generator_step` reads (slots ``P_``)."""
    geometry = installation.geometry
    low, high = installation.travel_range_m
    values = {
        P_RATIO: drivetrain.gear_ratio,
        P_EFFICIENCY: drivetrain.gear_efficiency,
        P_CLUTCH: CLUTCH_CODES[Clutch(drivetrain.clutch)],
        P_DRIVE_SIGN: 1.0 if drivetrain.one_way_engages_on == Stroke.COMPRESSION else -1.0,
        P_INERTIA: drivetrain.rotor_inertia_kg_m2,
        P_COULOMB: drivetrain.bearing_friction_n_m,
        P_VISCOUS: drivetrain.viscous_friction_n_m_s_per_rad,
        P_TORSION: drivetrain.torsional_stiffness_n_m_per_rad,
        P_STRUT_MASS: strut_mass_kg,
        P_PERIOD: period_s,
        P_INVERTER: 0.0 if inverter is None else 1.0,
        P_SWITCH_OHM: 0.0 if inverter is None else inverter.switch_resistance_ohm,
        P_CURRENT_LIMIT: 0.0 if inverter is None else inverter.current_limit_a,
        P_MIN_BUS: 0.0 if inverter is None else inverter.min_bus_voltage_v,
        P_INERTIA_COMPENSATION: 0.0 if inverter is None else inverter.inertia_compensation,
        P_ROD: geometry.rod_length_m,
        P_RADIUS: geometry.anchor_radius_m,
        P_STROKE_RATIO: installation.stroke_ratio,
        P_MIN_ANGLE: installation.min_angle_rad,
        P_MAX_ANGLE: installation.max_angle_rad,
        P_OPERATING_HEIGHT: geometry.height_m(installation.operating_angle_rad),
        P_TRAVEL_LOW: low,
        P_TRAVEL_HIGH: high,
        P_SLIP_TORQUE: drivetrain.slip_torque_n_m,
        P_LOOP_COUNT: 1.0 if inverter is None else inverter.loop_periods(period_s),
    }
    array = np.zeros(PARAMETER_SLOTS)
    for slot, value in values.items():
        array[slot] = value
    return array


@kernel
def _disc_angle(p: FloatArray, travel_m: float) -> tuple[float, bool]:
    """Disc angle for a suspension travel and whether an end stop holds it
    (``LinkageInstallation.disc_angle_rad``)."""
    if travel_m >= p[P_TRAVEL_HIGH]:
        return p[P_MIN_ANGLE], True
    if travel_m <= p[P_TRAVEL_LOW]:
        return p[P_MAX_ANGLE], True
    height = p[P_OPERATING_HEIGHT] + p[P_STROKE_RATIO] * travel_m
    return disc_angle_for_height_rad(p[P_ROD], p[P_RADIUS], height), False


@kernel
def _angle_per_travel(p: FloatArray, angle: float) -> float:
    return float(p[P_STROKE_RATIO] * angle_per_height_rad_per_m(p[P_ROD], p[P_RADIUS], angle))


@kernel
def _angle_curvature(p: FloatArray, angle: float) -> float:
    return float(p[P_STROKE_RATIO] ** 2 * angle_curvature_rad_per_m2(p[P_ROD], p[P_RADIUS], angle))


@kernel
def linkage_generator_step(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    suspension_travel_m: float,
    travel_rate_mps: float,
    travel_accel_mps2: float,
    source_v: float,
    source_ohm: float,
    force_command_n: float,
    drive: float,
    out: FloatArray,
) -> None:
    """One exchange period of the linkage-generator (see the module docstring), compiled: ``s``
    the block's state (slots ``S_``, ``L_``), ``p`` its parameters, ``currents``, ``tally`` and
    ``gp`` the machine's phase currents, electrical tally and parameters; the step's outputs go
    to ``out`` (``LinkageGeneratorStep``'s fields in order, the phase currents apart)."""
    if drive != OFF_CODE and (p[P_INVERTER] == 0.0 or not math.isinf(p[P_TORSION])):
        raise ValueError("an inverter drive needs inverter parameters and a rigid linkage")
    s[S_DRIVE], s[S_FORCE_COMMAND] = drive, force_command_n
    dt, loops = p[P_PERIOD], p[P_LOOP_COUNT]
    before_emf, before_charge = tally[EMF], tally[DC_CHARGE]
    before_square, before_energy = tally[DC_SQUARE], tally[DC_ENERGY]
    tally[DC_PEAK] = 0.0
    booked_before = _booked_j(s, tally)
    inertial_before = s[L_ROTOR_KINETIC] + s[L_END_STOP] + s[L_CLUTCH]
    s[S_GEAR_INERTIAL], s[S_FREE_KINETIC] = 0.0, 0.0
    angle, end_stop = _disc_angle(p, suspension_travel_m)
    crossing, stop_angle = _end_stop_crossing(
        p, suspension_travel_m, travel_rate_mps, travel_accel_mps2, dt
    )
    rigid = math.isinf(p[P_TORSION])
    # the linkage reaches or leaves an end stop inside the step: two parts (a locked clutch;
    # a rotor that may overrun the held disc keeps the whole step, whose booking closes)
    split = crossing < dt and p[P_CLUTCH] == LOCKED_CODE
    if split:
        p[P_PERIOD], p[P_LOOP_COUNT] = crossing, max(1.0, float(round(loops * crossing / dt)))
    force, disc_speed, disc_torque, engaged = _run_part(
        s,
        p,
        currents,
        tally,
        gp,
        angle,
        end_stop,
        travel_rate_mps,
        travel_accel_mps2,
        source_v,
        source_ohm,
    )
    if split:
        first_force, first_inertial = force, s[S_INERTIAL_FORCE]
        rest = dt - crossing
        p[P_PERIOD], p[P_LOOP_COUNT] = rest, max(1.0, float(round(loops * rest / dt)))
        later_force, _, later_torque, _ = _run_part(
            s,
            p,
            currents,
            tally,
            gp,
            stop_angle,
            not end_stop,
            travel_rate_mps + travel_accel_mps2 * crossing,
            travel_accel_mps2,
            source_v,
            source_ohm,
        )
        p[P_PERIOD], p[P_LOOP_COUNT] = dt, loops
        # the plant holds one force over the step: each part's force is weighted by the travel
        # it is predicted to act over, so that force does the work the parts booked
        travel = travel_rate_mps * dt + 0.5 * travel_accel_mps2 * dt * dt
        before = travel_rate_mps * crossing + 0.5 * travel_accel_mps2 * crossing * crossing
        early = before / travel if abs(travel) > 1e-12 else crossing / dt
        force = first_force * early + later_force * (1.0 - early)
        s[L_FORCE_SQUARE] += first_force**2 * crossing + later_force**2 * rest
        disc_torque = (disc_torque * crossing + later_torque * rest) / dt
        s[S_INERTIAL_FORCE] = first_inertial * early + s[S_INERTIAL_FORCE] * (1.0 - early)
    correction = 0.0
    if rigid:
        coupled = engaged and not end_stop and not split
        correction = _repay_inertial_defect(
            s,
            p,
            suspension_travel_m,
            travel_rate_mps,
            travel_accel_mps2,
            s[L_ROTOR_KINETIC] + s[L_END_STOP] + s[L_CLUTCH] - inertial_before,
            s[S_INERTIAL_FORCE] if coupled or split else 0.0,
            coupled,
        )
    if not split:
        s[L_FORCE_SQUARE] += (force + correction) ** 2 * dt
    booked = _booked_j(s, tally) - booked_before
    s[L_MECHANICAL] += booked
    emf = tally[EMF] - before_emf
    rotor = s[S_ROTOR_SPEED]
    s[L_ENGAGED_STEPS] += 1.0 if engaged else 0.0
    s[L_END_STOP_STEPS] += 1.0 if end_stop else 0.0
    s[L_PEAK_DC] = max(s[L_PEAK_DC], tally[DC_PEAK])
    out[0] = force + correction
    out[1] = angle
    out[2] = disc_speed
    out[3] = disc_torque
    out[4] = s[S_ROTOR_ANGLE]
    out[5] = rotor
    out[6] = emf / (rotor * dt) if rotor != 0.0 else 0.0
    out[7] = 1.0 if engaged else 0.0
    out[8] = 1.0 if end_stop else 0.0
    out[9] = tally[DC_CHARGE] - before_charge
    out[10] = tally[DC_SQUARE] - before_square
    out[11] = tally[DC_PEAK]
    out[12] = tally[DC_ENERGY] - before_energy
    out[13] = booked
    out[14], out[15], out[16] = currents[0], currents[1], currents[2]


@kernel
def _end_stop_crossing(
    p: FloatArray, travel_m: float, rate_mps: float, accel_mps2: float, dt: float
) -> tuple[float, float]:
    """When inside the step the travel, extrapolated from its start (``x + v t + a t^2 / 2``),
    first crosses an end of the linkage's range, into a stop or out of one, and the disc angle
    of that stop; ``dt`` where it does not. Crossings within a millionth of the step of either
    end are left to the step's end."""
    earliest, stop_angle = dt, 0.0
    margin = 1e-6 * dt
    for bound, angle in ((p[P_TRAVEL_LOW], p[P_MAX_ANGLE]), (p[P_TRAVEL_HIGH], p[P_MIN_ANGLE])):
        gap = travel_m - bound
        discriminant = rate_mps * rate_mps - 2.0 * accel_mps2 * gap
        if discriminant < 0.0:
            continue
        root = math.sqrt(discriminant)
        for sign in (-1.0, 1.0):
            if accel_mps2 != 0.0:
                time = (-rate_mps + sign * root) / accel_mps2
            else:
                time = -gap / rate_mps if rate_mps != 0.0 else dt
            if margin < time < earliest - margin:
                earliest, stop_angle = time, angle
    return earliest, stop_angle


@kernel
def _run_part(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    angle: float,
    end_stop: bool,
    travel_rate_mps: float,
    travel_accel_mps2: float,
    source_v: float,
    source_ohm: float,
) -> tuple[float, float, float, bool]:
    """The drive line over ``p[P_PERIOD]`` (a whole step, or the part of one before or after an
    end stop is reached or left) from a disc angle and whether an end stop holds it; returns the
    force on the suspension (the inertia's repayment apart), the disc's speed and mean torque,
    and whether the clutch was engaged."""
    ratio, inertia = p[P_RATIO], p[P_INERTIA]
    if end_stop and p[P_CLUTCH] != LOCKED_CODE:
        _settle_paid_speed(s, p, angle)
    s[S_HAS_PAID] = 0.0
    angle_per_travel = 0.0 if end_stop else _angle_per_travel(p, angle)
    disc_speed = angle_per_travel * travel_rate_mps
    rotor_per_travel = ratio * angle_per_travel
    start_kinetic = 0.5 * inertia * s[S_ROTOR_SPEED] ** 2
    rigid = math.isinf(p[P_TORSION])
    if end_stop and p[P_CLUTCH] == LOCKED_CODE and rigid and math.isinf(p[P_SLIP_TORQUE]):
        s[L_END_STOP] += start_kinetic
        s[S_ROTOR_SPEED] = 0.0
        s[S_ENGAGED] = 0.0
    if not rigid:
        gear_accel = (
            0.0
            if end_stop
            else ratio
            * (
                angle_per_travel * travel_accel_mps2
                + _angle_curvature(p, angle) * travel_rate_mps**2
            )
        )
        disc_torque, engaged = _run_torsion(
            s, p, currents, tally, gp, ratio * disc_speed, gear_accel, source_v, source_ohm
        )
        s[S_ENGAGED] = 1.0 if engaged else 0.0
    else:
        disc_torque, engaged = _run_rigid(
            s,
            p,
            currents,
            tally,
            gp,
            angle,
            rotor_per_travel,
            disc_speed,
            travel_rate_mps,
            travel_accel_mps2,
            end_stop,
            source_v,
            source_ohm,
        )
    s[L_ROTOR_KINETIC] += 0.5 * inertia * s[S_ROTOR_SPEED] ** 2 - start_kinetic
    return -(disc_torque * angle_per_travel), disc_speed, disc_torque, engaged


@kernel
def _input_speed(s: FloatArray, p: FloatArray, gear_speed: float) -> tuple[float, float, bool]:
    """Rotor-side drive speed, its sense relative to the gear (+1 or -1), and whether the clutch
    engages.

    A one-way clutch transmits only a driving torque: it engages (or stays
    engaged) while the input is at least as fast as the rotor would be if it
    coasted through the step.
    """
    clutch = p[P_CLUTCH]
    if clutch == LOCKED_CODE:
        return gear_speed, 1.0, True
    sense = (1.0 if gear_speed >= 0.0 else -1.0) if clutch == DUAL_CODE else p[P_DRIVE_SIGN]
    drive = max(0.0, sense * gear_speed)
    coasting = s[S_ROTOR_SPEED]
    if s[S_ENGAGED] != 0.0:
        inertia = p[P_INERTIA]
        coasting = (
            s[S_ROTOR_SPEED] - p[P_PERIOD] * s[S_RESISTING] / inertia
            if inertia > 0.0
            else -math.inf
        )
    return drive, sense, drive > 0.0 and drive >= coasting


@kernel
def _run_rigid(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    angle: float,
    rotor_per_travel: float,
    disc_speed: float,
    travel_rate_mps: float,
    travel_accel_mps2: float,
    end_stop: bool,
    source_v: float,
    source_ohm: float,
) -> tuple[float, bool]:
    """A rigid linkage: the clutch couples the rotor straight to the gear; returns the disc
    torque and engagement.
    """
    ratio, inertia = p[P_RATIO], p[P_INERTIA]
    drive, sense, engaged = _input_speed(s, p, ratio * disc_speed)
    rotor_accel = 0.0
    if engaged:
        if not end_stop:
            rotor_accel = sense * _rotor_acceleration(
                s, p, angle, rotor_per_travel, travel_rate_mps, travel_accel_mps2
            )
        if p[P_CLUTCH] != LOCKED_CODE and inertia > 0.0 and rotor_accel < -s[S_RESISTING] / inertia:
            engaged = False
    was_engaged = s[S_ENGAGED] != 0.0
    if engaged:
        s[S_TORQUE_TARGET] = _rotor_torque_for(
            s, p, s[S_FORCE_COMMAND], sense * rotor_per_travel, drive
        )
        disc_torque = sense * _run_engaged(
            s,
            p,
            currents,
            tally,
            gp,
            drive,
            rotor_per_travel,
            rotor_accel,
            not was_engaged or s[S_SLIPPING] != 0.0 or end_stop,
            source_v,
            source_ohm,
        )
        s[S_HAS_PAID] = 1.0
        s[S_PAID_COMMON] = s[S_ROTOR_SPEED]
        s[S_PAID_ACCEL] = rotor_accel
        s[S_PAID_SENSE] = sense
        s[S_PAID_ANGLE] = angle
    else:
        if was_engaged:
            s[S_ROTOR_SPEED] = s[S_PAID_SPEED]
        coasting_from = s[S_ROTOR_SPEED]
        s[S_TORQUE_TARGET] = _rotor_torque_for(
            s, p, s[S_FORCE_COMMAND], sense * rotor_per_travel, coasting_from
        )
        _run_free(s, p, currents, tally, gp, source_v, source_ohm)
        s[S_FREE_KINETIC] += 0.5 * inertia * (s[S_ROTOR_SPEED] ** 2 - coasting_from**2)
        disc_torque = 0.0
        s[S_INERTIAL_FORCE] = 0.0
    if not (engaged and was_engaged):
        s[S_HAS_PREVIOUS_ACCEL] = 0.0
    s[S_ENGAGED] = 1.0 if engaged and not end_stop else 0.0
    if engaged:
        s[S_INERTIAL_FORCE] = -s[S_INERTIAL_DISC_TORQUE] * sense * rotor_per_travel / ratio
    return disc_torque, engaged


REPAY_SHARE = 0.25
"""The repaying force's bound, as a share of the step's inertial reaction to the predicted
acceleration: the whole reaction closes the audit as well, but its force spikes change the ride
(up to 29 % RMS body acceleration on grade C at 60 km/h); a quarter changes it by at most 2 %."""


@kernel
def _repay_inertial_defect(
    s: FloatArray,
    p: FloatArray,
    travel_m: float,
    rate_mps: float,
    accel_mps2: float,
    inertial_booked_j: float,
    held_force_n: float,
    coupled: bool,
) -> float:
    """The rotor inertia's share of the exchange, made energy-consistent; returns the force
    added to the step's (positive extends the suspension, as the plant's).

    The rotor's reaction is a force held over the step, for the acceleration predicted at its
    start, so the work it really does on the plant (the force times the travel the plant
    really made, known a step later) differs from the kinetic energy the rotor gains, the
    clutch loses and the gear loses on it. Summed over a run the difference is small, except
    where the plant's acceleration jumps inside a step (end stops, lift-off, a force command
    that switches), where it is the energy audit's whole residual. The difference is carried
    (``S_INERTIAL_DEFECT``) and paid back while the rotor stays coupled, by a force over the
    next step that does that work at the travel rate, limited to ``REPAY_SHARE`` of the step's
    own inertial reaction (to the predicted acceleration, not to an engaging clutch's impact),
    and only in a step whose rate keeps its sign (so that the work has the sign
    it is meant to have): a nearly energy-preserving coupling element (Benedikt, Watzenig,
    Hofer, 2013). It touches only the inertia's energy; the machine, bridge, bus and friction keep
    their own balance, which the audit checks.
    """
    work = -s[S_LAST_INERTIAL_FORCE] * (travel_m - s[S_LAST_TRAVEL])
    defect = s[S_INERTIAL_DEFECT] + work - (inertial_booked_j + s[S_GEAR_INERTIAL])
    defect += s[S_FREE_KINETIC]
    inertial_force = held_force_n
    correction = 0.0
    travel = rate_mps * p[P_PERIOD]
    if coupled and abs(rate_mps) > abs(accel_mps2) * p[P_PERIOD]:
        limit = REPAY_SHARE * abs(inertial_force * s[S_STEADY_SHARE])
        correction = min(max(defect / travel, -limit), limit)
    s[S_INERTIAL_DEFECT] = defect
    s[S_LAST_INERTIAL_FORCE] = inertial_force + correction
    s[S_LAST_TRAVEL] = travel_m
    if coupled:
        s[S_INERTIAL_FORCE] = inertial_force + correction
    return correction


@kernel
def _settle_paid_speed(s: FloatArray, p: FloatArray, angle: float) -> None:
    """The speed a rotor that was coupled to the strut over the last step keeps when the disc
    reached an end stop inside it and the one-way or dual clutch lets the rotor overrun:
    from how far the disc really turned before the stop held it (the plant's motion, not the
    start-of-step prediction the step's inertial force was computed from),
    ``w^2 = w0^2 + 2 a d(theta)`` for the acceleration ``a`` that force paid for. The
    kinetic energy that differs from the step's own booking is booked now.
    """
    if s[S_HAS_PAID] == 0.0:
        return
    common, accel = s[S_PAID_COMMON], s[S_PAID_ACCEL]
    advance = s[S_PAID_SENSE] * p[P_RATIO] * (angle - s[S_PAID_ANGLE])
    speed = math.sqrt(max(common * common + 2.0 * accel * advance, 0.0))
    s[L_ROTOR_KINETIC] += 0.5 * p[P_INERTIA] * (speed * speed - common * common)
    s[S_ROTOR_SPEED] = speed
    s[S_PAID_SPEED] = speed


@kernel
def _run_torsion(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    gear_speed: float,
    gear_accel: float,
    source_v: float,
    source_ohm: float,
) -> tuple[float, bool]:
    """A torsionally compliant linkage (the paper's imaginary thin-walled cylinder, section
    4.1).

    The linkage's twist ``psi`` (here at the rotor side, stiffness ``k / i^2``) sits
    between the gear input and the clutch. Over the step the twist grows with the
    input speed less the rotor's, and the rotor follows the spring's torque less its
    electrical load and friction (leapfrog sub-steps resolving the torsional mode
    and the electrical period), the input ramping with the strut's measured
    acceleration. A one-way clutch carries only a twisting spring and
    slips once it would unload; no impact is needed, the spring takes up the speed
    difference. Returns the mean disc torque and whether the spring carried torque.
    """
    dt, inertia, ratio = p[P_PERIOD], p[P_INERTIA], p[P_RATIO]
    stiffness = p[P_TORSION] / (ratio * ratio)
    clutch = p[P_CLUTCH]
    if clutch == LOCKED_CODE:
        sense = 1.0
    elif clutch == DUAL_CODE:
        sense = 1.0 if gear_speed >= 0.0 else -1.0
    else:
        sense = p[P_DRIVE_SIGN]
    drive, drive_rate = sense * gear_speed, sense * gear_accel
    one_way = clutch != LOCKED_CODE
    twist, speed = s[S_TWIST], s[S_ROTOR_SPEED]
    torsion_period = 2.0 * math.pi * math.sqrt(inertia / stiffness)
    count = max(
        substeps_for(gp, max(abs(speed), abs(drive)), dt),
        math.ceil(20.0 * dt / torsion_period),
    )
    h = dt / count
    pole_pairs = gp[6]
    angle = s[S_ROTOR_ANGLE]
    resisting = s[S_RESISTING]
    start_potential = 0.5 * stiffness * twist * twist
    spring_impulse = 0.0
    for index in range(count):
        spring = stiffness * twist
        mid_speed = speed + 0.5 * h * (spring - resisting) / inertia
        if one_way:
            mid_speed = max(mid_speed, 0.0)
        emf_before = tally[EMF]
        electrical_substep(
            currents,
            tally,
            gp,
            pole_pairs * (angle + 0.5 * mid_speed * h),
            mid_speed,
            h,
            source_v,
            source_ohm,
        )
        emf = tally[EMF] - emf_before
        friction = bearing_torque_n_m(p[P_VISCOUS], p[P_COULOMB], mid_speed)
        s[L_FRICTION] += friction * mid_speed * h
        resisting = (emf / (mid_speed * h) if mid_speed != 0.0 else 0.0) + friction
        twist += h * (drive + drive_rate * (index + 0.5) * h - mid_speed)
        if one_way:
            twist = max(twist, 0.0)
        new_spring = stiffness * twist
        speed += h * (0.5 * (spring + new_spring) - resisting) / inertia
        if one_way:
            speed = max(speed, 0.0)
        spring_impulse += 0.5 * (spring + new_spring) * h
        angle += mid_speed * h
    s[S_TWIST], s[S_ROTOR_SPEED], s[S_RESISTING] = twist, speed, resisting
    s[S_ROTOR_ANGLE] = angle % (2.0 * math.pi)
    s[L_TORSION] += 0.5 * stiffness * twist * twist - start_potential
    mean_spring = spring_impulse / dt
    disc_side = _through_gear(s, p, mean_spring, drive if drive != 0.0 else mean_spring)
    return sense * disc_side, mean_spring != 0.0


@kernel
def _booked_j(s: FloatArray, tally: FloatArray) -> float:
    """Everything the drivetrain and machine have booked so far (their share of the audit)."""
    return float(
        s[L_END_STOP]
        + s[L_TORSION]
        + s[L_GEAR]
        + s[L_FRICTION]
        + s[L_CLUTCH]
        + s[L_ROTOR_KINETIC]
        + (
            tally[COPPER]
            + tally[DIODE]
            + tally[COMMUTATION]
            + tally[MAGNETIC]
            + tally[SWITCH]
            + tally[DC_ENERGY]
        )
    )


@kernel
def _through_gear(s: FloatArray, p: FloatArray, rotor_torque: float, rotor_speed: float) -> float:
    """Disc torque for a rotor-side torque, losing ``1 - eta`` of the power whichever way it
    flows; books the loss.
    """
    eta, ratio = p[P_EFFICIENCY], p[P_RATIO]
    driving = rotor_torque * rotor_speed >= 0.0
    disc_torque = ratio * rotor_torque / eta if driving else ratio * rotor_torque * eta
    s[L_GEAR] += (
        abs(rotor_torque * rotor_speed) * (1.0 / eta - 1.0 if driving else 1.0 - eta) * p[P_PERIOD]
    )
    return float(disc_torque)


@kernel
def _rotor_acceleration(
    s: FloatArray,
    p: FloatArray,
    angle: float,
    rotor_per_travel: float,
    rate: float,
    measured_accel: float,
) -> float:
    """Rotor acceleration (gear sense) expected over the step while it stays coupled to the
    strut.

    The rotor adds ``b = J (i dalpha/ds)^2`` to the strut's inertia (``b / eta`` while
    the strut speeds it up, ``b eta`` while it gives energy back). The strut's other
    forces are estimated from the acceleration measured just before the step, less
    the inertial force applied over the last one, so the reaction is implicit in
    ``b`` (stable for any inertia), and extrapolated half a step to the step's
    middle; the kinematic term ``i d2alpha/ds2 v^2`` of the hyperboloid is added.
    """
    inertia, eta = p[P_INERTIA], p[P_EFFICIENCY]
    curvature = p[P_RATIO] * _angle_curvature(p, angle)
    mass = p[P_STRUT_MASS]
    if math.isinf(mass):
        accel = measured_accel
    else:
        others = mass * measured_accel - s[S_INERTIAL_FORCE]
        accel = 0.0
        for pass_index in range(2):
            transmission = 1.0 / eta if pass_index == 0 else eta
            added = transmission * inertia * rotor_per_travel**2
            kinematic_force = transmission * inertia * rotor_per_travel * curvature * rate * rate
            accel = (others - kinematic_force) / (mass + added)
            rotor_rate = rotor_per_travel * rate
            if (rotor_per_travel * accel + curvature * rate * rate) * rotor_rate >= 0.0:
                break
    had_previous, previous = s[S_HAS_PREVIOUS_ACCEL] != 0.0, s[S_PREVIOUS_ACCEL]
    s[S_PREVIOUS_ACCEL], s[S_HAS_PREVIOUS_ACCEL] = accel, 1.0
    if had_previous:
        accel += 0.5 * (accel - previous)
    return float(rotor_per_travel * accel + curvature * rate * rate)


@kernel
def _run_engaged(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    drive: float,
    rotor_per_travel: float,
    rotor_accel: float,
    engaging: bool,
    source_v: float,
    source_ohm: float,
) -> float:
    """Rotor coupled to the input over the step; returns the mean torque the suspension
    supplies, rotor-side sense.

    On engaging from freewheel the coupling is a plastic
    impact between the rotor (``J / eta`` through the gear) and the strut (of mass
    ``strut_mass_kg``, seen at the rotor as ``m / (i dalpha/ds)^2``): both end it at
    one common speed; what the strut loses beyond the rotor's gain and the gear's
    loss is lost in the clutch. Then, and while it stays engaged, the rotor follows
    the strut and its inertia reacts to ``rotor_accel`` without loss.
    """
    dt, inertia, eta = p[P_PERIOD], p[P_INERTIA], p[P_EFFICIENCY]
    start = s[S_ROTOR_SPEED]
    common = drive
    impact_torque = 0.0
    slipping = False
    if engaging:
        reflected = p[P_STRUT_MASS] / rotor_per_travel**2 if rotor_per_travel != 0.0 else math.inf
        seen = inertia / eta
        if math.isinf(reflected):
            common = drive
        else:
            common = (reflected * drive + seen * start) / (reflected + seen)
        net_torque = math.copysign(p[P_SLIP_TORQUE], drive - start) - s[S_RESISTING]
        reached = start + net_torque * dt / inertia if inertia > 0.0 else drive
        if (reached - drive) * (start - drive) > 0.0:  # the limiter slips through the step
            slipping = True
            common = reached
            impact_torque = net_torque
            slip_work = impact_torque * drive * dt
            s[L_CLUTCH] += slip_work - 0.5 * inertia * (common * common - start * start)
        else:
            if math.isinf(reflected):
                strut_loss = seen * (drive - start) * drive
            else:
                strut_loss = 0.5 * reflected * (drive * drive - common * common)
            gear_loss = (1.0 / eta - 1.0) * inertia * (common - start) * common
            s[L_CLUTCH] += (
                strut_loss - 0.5 * inertia * (common * common - start * start) - gear_loss
            )
            impact_torque = inertia * (common - start) / dt
    s[S_SLIPPING] = 1.0 if slipping else 0.0
    if slipping:
        rotor_accel = 0.0
    inertial_torque = impact_torque + inertia * rotor_accel
    s[S_STEADY_SHARE] = inertia * rotor_accel / inertial_torque if inertial_torque != 0.0 else 0.0
    spin, end = common + 0.5 * rotor_accel * dt, common + rotor_accel * dt
    slope = rotor_accel
    if p[P_CLUTCH] != LOCKED_CODE:
        if spin < 0.0:  # a clutch that is not locked holds the rotor from turning back
            slope = 0.0
        spin, end = max(spin, 0.0), max(end, 0.0)
    s[S_ROTOR_SPEED] = common
    s[S_TARGET_SLOPE] = 0.0
    if s[S_DRIVE] != OFF_CODE and p[P_INVERTER] != 0.0:
        compensation = p[P_INERTIA_COMPENSATION] * inertia * rotor_accel
        if not (engaging or slipping):  # the drive's estimate moves through the step
            s[S_TARGET_SLOPE] = -(compensation - s[S_COMPENSATION]) / dt
        s[S_TORQUE_TARGET] -= compensation
        s[S_COMPENSATION] = compensation
    electrical_torque = _machine_torque(
        s, p, currents, tally, gp, spin, slope, source_v, source_ohm
    )
    friction_torque = bearing_torque_n_m(p[P_VISCOUS], p[P_COULOMB], spin)
    s[L_FRICTION] += friction_torque * spin * dt
    if slipping:  # the machine's and bearings' torque crosses the slipping limiter too
        s[L_CLUTCH] += (electrical_torque + friction_torque) * (drive - spin) * dt
    direction = drive if slipping or spin == 0.0 else spin
    s[S_PAID_SPEED] = end
    s[S_RESISTING] = electrical_torque + friction_torque
    gear_before = s[L_GEAR]
    s[S_INERTIAL_DISC_TORQUE] = _through_gear(s, p, inertial_torque, direction)
    s[S_GEAR_INERTIAL] += s[L_GEAR] - gear_before
    return float(
        s[S_INERTIAL_DISC_TORQUE] + _through_gear(s, p, electrical_torque + friction_torque, spin)
    )


@kernel
def _rotor_torque_for(
    s: FloatArray, p: FloatArray, force_n: float, rotor_per_travel: float, rotor_speed: float
) -> float:
    """Rotor torque against the rotation that makes ``force_n`` on the suspension through the
    gear's efficiency.

    A clutch that is not locked cannot carry a motoring torque; the command is held to braking.
    """
    if rotor_per_travel == 0.0 or s[S_DRIVE] == OFF_CODE:
        return 0.0
    nominal = -force_n / rotor_per_travel
    eta = p[P_EFFICIENCY]
    torque = nominal * eta if nominal * rotor_speed >= 0.0 else nominal / eta
    if p[P_CLUTCH] != LOCKED_CODE:
        torque = max(torque, 0.0)
    return float(torque)


@kernel
def _machine_torque(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    speed: float,
    slope: float,
    source_v: float,
    source_ohm: float,
) -> float:
    """Run the machine through the step at ``speed`` at mid-step, changing at ``slope`` (the
    inverter's current loop follows it; the diode bridge sees the mean); returns its mean torque
    against the rotation.
    """
    if s[S_DRIVE] != OFF_CODE and p[P_INVERTER] != 0.0 and source_v >= p[P_MIN_BUS]:
        return _drive_inverter(s, p, currents, tally, gp, speed, slope, source_v, source_ohm)
    emf_before = tally[EMF]
    _spin(s, p, currents, tally, gp, speed, source_v, source_ohm, p[P_PERIOD])
    emf = tally[EMF] - emf_before
    return emf / (speed * p[P_PERIOD]) if speed != 0.0 else 0.0


@kernel
def _drive_inverter(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    mid_speed: float,
    slope: float,
    source_v: float,
    source_ohm: float,
) -> float:
    """The current-controlled inverter over the step toward the torque target, one control
    period at a time, each at the rotor's speed in its middle; books it and returns the mean
    torque.

    The current loop runs at its own rate (``P_LOOP_COUNT`` periods per exchange step), so the
    drive does not change with ``sim.rate_hz``.
    """
    count = int(p[P_LOOP_COUNT])
    h = p[P_PERIOD] / count
    torque_sum = 0.0
    for period in range(count):
        offset = (period + 0.5) * h - 0.5 * p[P_PERIOD]
        target = s[S_TORQUE_TARGET] + s[S_TARGET_SLOPE] * offset
        torque_sum += _inverter_period(
            s,
            p,
            currents,
            tally,
            gp,
            mid_speed + slope * offset,
            target,
            h,
            source_v,
            source_ohm,
        )
    return float(torque_sum / count)


@kernel
def _inverter_period(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    speed: float,
    torque_target: float,
    h: float,
    source_v: float,
    source_ohm: float,
) -> float:
    """One period ``h`` of the current loop at ``speed`` toward ``torque_target``; books it and
    returns the machine's mean torque against the rotation.

    ``regenerate`` makes the largest share of the target that still delivers energy to the bus
    (``model.inverter.regenerating_step``); where not even no torque does, the gates stay off for
    the period and the bridge's diodes conduct.
    """
    emf_constant, resistance_ohm, inductance_h, pole_pairs = gp[0], gp[1], gp[2], gp[6]
    limit = voltage_limit_v(source_v)
    emf = emf_constant * speed
    reactance = pole_pairs * speed * inductance_h
    target = current_target(
        torque_target,
        emf_constant,
        emf,
        reactance,
        resistance_ohm + p[P_SWITCH_OHM],
        limit,
        p[P_CURRENT_LIMIT],
    )
    start = phasor_from_phases(
        (currents[0], currents[1], currents[2]), pole_pairs * s[S_ROTOR_ANGLE]
    )
    args = (emf, reactance, resistance_ohm, inductance_h, p[P_SWITCH_OHM], emf_constant, limit, h)
    if s[S_DRIVE] == MOTOR_CODE:
        result, driven = drive_step(start, target, *args), True
    else:
        result, driven = regenerating_step(start, target, *args)
    if driven:
        current = bus_current_a(result.dc_energy_j, source_v, source_ohm, h)
        tally[EMF] += result.emf_j
        tally[COPPER] += result.copper_j
        tally[SWITCH] += result.switch_j
        tally[MAGNETIC] += result.magnetic_change_j
        tally[DC_ENERGY] += result.dc_energy_j
        tally[DC_DRAWN] += max(-result.dc_energy_j, 0.0)
        tally[DC_CHARGE] += current * h
        tally[DC_SQUARE] += current * current * h
        tally[DC_PEAK] = max(tally[DC_PEAK], abs(current))
        s[S_ROTOR_ANGLE] = (s[S_ROTOR_ANGLE] + speed * h) % (2.0 * math.pi)
        a, b, c = phases_from_phasor(result.end_current_a, pole_pairs * s[S_ROTOR_ANGLE])
        currents[0], currents[1], currents[2] = a, b, c
        return float(result.resisting_torque_n_m)
    emf_before = tally[EMF]
    _spin(s, p, currents, tally, gp, speed, source_v, source_ohm, h)
    return float((tally[EMF] - emf_before) / (speed * h)) if speed != 0.0 else 0.0


@kernel
def _spin(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    speed: float,
    source_v: float,
    source_ohm: float,
    dt: float,
) -> None:
    """The bridge's diodes conducting for ``dt`` at a constant rotor speed."""
    if is_idle(currents, gp, speed, source_v):
        angle = s[S_ROTOR_ANGLE] + speed * dt
    else:
        count = substeps_for(gp, speed, dt)
        angle = spin_at_speed(
            currents, tally, gp, s[S_ROTOR_ANGLE], speed, dt / count, count, source_v, source_ohm
        )
    s[S_ROTOR_ANGLE] = angle % (2.0 * math.pi)


@kernel
def _run_free(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    source_v: float,
    source_ohm: float,
) -> None:
    """Rotor freewheeling over the step, slowed by the generator's load and friction."""
    inertia = p[P_INERTIA]
    speed = s[S_ROTOR_SPEED]
    if inertia == 0.0 or speed == 0.0:
        s[S_ROTOR_SPEED] = 0.0
        _spin(s, p, currents, tally, gp, 0.0, source_v, source_ohm, p[P_PERIOD])
        return
    if s[S_DRIVE] != OFF_CODE and p[P_INVERTER] != 0.0 and source_v >= p[P_MIN_BUS]:
        _coast_driven(s, p, currents, tally, gp, source_v, source_ohm)
        return
    idle = is_idle(currents, gp, speed, source_v)
    count = 1 if idle else substeps_for(gp, speed, p[P_PERIOD])
    angle, speed, friction = coast(
        currents,
        tally,
        gp,
        s[S_ROTOR_ANGLE],
        speed,
        inertia,
        p[P_VISCOUS],
        p[P_COULOMB],
        p[P_PERIOD] / count,
        count,
        idle,
        source_v,
        source_ohm,
    )
    s[L_FRICTION] += friction
    s[S_ROTOR_SPEED] = speed
    s[S_ROTOR_ANGLE] = angle % (2.0 * math.pi)


@kernel
def _coast_driven(
    s: FloatArray,
    p: FloatArray,
    currents: FloatArray,
    tally: FloatArray,
    gp: FloatArray,
    source_v: float,
    source_ohm: float,
) -> None:
    """A freewheeling rotor the inverter still drives, one current-loop period at a time.

    The current loop knows nothing of the clutch: it makes the torque the command asks for, so
    a rotor that overruns a one-way or dual clutch is braked by it (and by its bearings) until
    the strut catches it again, instead of spinning on as a flywheel the command cannot reach.
    Each period runs at the speed predicted for its middle from the last period's torque.
    """
    inertia, count = p[P_INERTIA], int(p[P_LOOP_COUNT])
    h = p[P_PERIOD] / count
    speed, torque = s[S_ROTOR_SPEED], 0.0
    for period in range(count):
        mid_speed = max(0.0, speed - 0.5 * h * torque / inertia)
        emf_before = tally[EMF]
        electrical = (
            _inverter_period(
                s, p, currents, tally, gp, mid_speed, s[S_TORQUE_TARGET], h, source_v, source_ohm
            )
            if mid_speed > 0.0
            else 0.0
        )
        friction = bearing_torque_n_m(p[P_VISCOUS], p[P_COULOMB], mid_speed)
        torque = electrical + friction
        ending = speed - h * torque / inertia
        if ending <= 0.0:
            s[L_FRICTION] += 0.5 * inertia * speed * speed - (tally[EMF] - emf_before)
            s[S_ROTOR_SPEED], s[S_RESISTING] = 0.0, 0.0
            rest = (count - period - 1) * h
            if rest > 0.0:
                _spin(s, p, currents, tally, gp, 0.0, source_v, source_ohm, rest)
            return
        s[L_FRICTION] += friction * mid_speed * h
        speed = ending
    s[S_ROTOR_SPEED], s[S_RESISTING] = speed, torque


@kernel
def bearing_torque_n_m(
    viscous_n_m_s_per_rad: float, coulomb_n_m: float, speed_rad_s: float
) -> float:
    """Friction torque of the rotor bearings (viscous plus Coulomb), in the sense of the
    rotation.
    """
    if speed_rad_s == 0.0:
        return 0.0
    return viscous_n_m_s_per_rad * speed_rad_s + math.copysign(coulomb_n_m, speed_rad_s)


@kernel
def coast(
    currents: FloatArray,
    tally: FloatArray,
    params: FloatArray,
    rotor_angle: float,
    speed: float,
    inertia: float,
    viscous: float,
    coulomb: float,
    h: float,
    count: int,
    idle: bool,
    source_v: float,
    source_ohm: float,
) -> tuple[float, float, float]:
    """A freewheeling rotor over ``count`` sub-steps, slowed by its electrical load and friction
    (compiled).

    Returns the rotor angle and speed after, and the friction's energy. A rotor that
    stops inside the step stays stopped; the friction then took what the electrical
    load did not.
    """
    pole_pairs = params[6]
    torque = 0.0
    friction_energy = 0.0
    for _ in range(count):
        mid_speed = max(0.0, speed - 0.5 * h * torque / inertia)
        emf_before = tally[EMF]
        if not idle:
            electrical_substep(
                currents,
                tally,
                params,
                pole_pairs * (rotor_angle + 0.5 * mid_speed * h),
                mid_speed,
                h,
                source_v,
                source_ohm,
            )
        emf = tally[EMF] - emf_before
        rotor_angle += mid_speed * h
        friction_torque = bearing_torque_n_m(viscous, coulomb, mid_speed)
        electrical_torque = emf / (mid_speed * h) if mid_speed > 0.0 else 0.0
        torque = electrical_torque + friction_torque
        new_speed = speed - h * torque / inertia
        if new_speed <= 0.0:
            friction_energy += 0.5 * inertia * speed * speed - emf
            return rotor_angle, 0.0, friction_energy
        friction_energy += friction_torque * mid_speed * h
        speed = new_speed
    return rotor_angle, speed, friction_energy
