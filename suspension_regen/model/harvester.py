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
  car), and the rotor runs at that speed through the step;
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
residual.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from numba import njit

from suspension_regen.model.generator import (
    COMMUTATION,
    COPPER,
    DC_CHARGE,
    DC_ENERGY,
    DC_PEAK,
    DC_SQUARE,
    DIODE,
    EMF,
    MAGNETIC,
    SWITCH,
    ElectricalTally,
    FloatArray,
    Generator,
    GeneratorParameters,
    electrical_substep,
)
from suspension_regen.model.inverter import (
    InverterParameters,
    bus_current_a,
    current_target,
    drive_step,
    phases_from_phasor,
    phasor_from_phases,
    voltage_limit_v,
)
from suspension_regen.model.kinds import DRIVES, Clutch, Drive, Stroke
from suspension_regen.model.linkage import LinkageInstallation, force_from_torque_n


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


class HarvesterStep(NamedTuple):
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


class HarvesterLedger:
    """Energy totals of the mechanical and electrical side since the start of the run.

    ``mechanical_j`` is the sum of everything booked (drivetrain losses, rotor
    kinetic energy, machine losses and the energy delivered to the bus).
    """

    __slots__ = (
        "clutch_j",
        "electrical",
        "end_stop_j",
        "end_stop_steps",
        "engaged_steps",
        "friction_j",
        "gear_j",
        "mechanical_j",
        "peak_dc_current_a",
        "rotor_kinetic_change_j",
        "torsion_change_j",
    )

    def __init__(self) -> None:
        self.mechanical_j = 0.0
        self.end_stop_j = 0.0
        self.gear_j = 0.0
        self.friction_j = 0.0
        self.clutch_j = 0.0
        self.rotor_kinetic_change_j = 0.0
        self.torsion_change_j = 0.0
        self.electrical = ElectricalTally()
        self.engaged_steps = 0
        self.end_stop_steps = 0
        self.peak_dc_current_a = 0.0


class Harvester:
    """The linkage-generator block, stepped once per exchange period."""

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
        self.ledger = HarvesterLedger()
        self._drive: str = Drive.OFF
        self._force_command_n = 0.0
        self._torque_target = 0.0
        self._rotor_speed = 0.0
        self._rotor_angle = 0.0
        self._drive_sign = 1.0 if drivetrain.one_way_engages_on == Stroke.COMPRESSION else -1.0
        self._engaged = False
        self._inertial_force_n = 0.0
        self._inertial_disc_torque = 0.0
        self._previous_accel: float | None = None
        self._paid_speed = 0.0
        self._paid_motion: tuple[float, float, float, float] | None = None
        self._twist = 0.0
        self._resisting_torque = 0.0

    @property
    def rotor_kinetic_energy_j(self) -> float:
        """``J w^2 / 2`` now."""
        return 0.5 * self.drivetrain.rotor_inertia_kg_m2 * self._rotor_speed**2

    def _input_speed(self, gear_speed: float) -> tuple[float, float, bool]:
        """Rotor-side drive speed, its sense relative to the gear (+1 or -1), and whether the clutch
        engages.

        A one-way clutch transmits only a driving torque: it engages (or stays
        engaged) while the input is at least as fast as the rotor would be if it
        coasted through the step.
        """
        clutch = self.drivetrain.clutch
        if clutch == Clutch.LOCKED:
            return gear_speed, 1.0, True
        sense = (1.0 if gear_speed >= 0.0 else -1.0) if clutch == Clutch.DUAL else self._drive_sign
        drive = max(0.0, sense * gear_speed)
        coasting = self._rotor_speed
        if self._engaged:
            inertia = self.drivetrain.rotor_inertia_kg_m2
            coasting = (
                self._rotor_speed - self.period_s * self._resisting_torque / inertia
                if inertia > 0.0
                else -math.inf
            )
        return drive, sense, drive > 0.0 and drive >= coasting

    def step(
        self,
        suspension_travel_m: float,
        travel_rate_mps: float,
        travel_accel_mps2: float,
        source_v: float,
        source_ohm: float,
        force_command_n: float = 0.0,
        drive: str = Drive.OFF,
    ) -> HarvesterStep:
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
        if drive != Drive.OFF and (
            self.inverter is None or not math.isinf(self.drivetrain.torsional_stiffness_n_m_per_rad)
        ):
            raise ValueError("an inverter drive needs inverter parameters and a rigid linkage")
        self._drive, self._force_command_n = drive, force_command_n
        dt = self.period_s
        d = self.drivetrain
        ledger = self.ledger
        tally = ledger.electrical
        values = tally.values
        before = (values[EMF], values[DC_CHARGE], values[DC_SQUARE], values[DC_ENERGY])
        values[DC_PEAK] = 0.0
        booked_before = self._booked_j()
        angle, end_stop = self.installation.disc_angle_rad(suspension_travel_m)
        if end_stop and d.clutch != Clutch.LOCKED:
            self._settle_paid_speed(angle)
        self._paid_motion = None
        angle_per_travel = 0.0 if end_stop else self.installation.angle_per_travel_rad_per_m(angle)
        disc_speed = angle_per_travel * travel_rate_mps
        rotor_per_travel = d.gear_ratio * angle_per_travel
        start_kinetic = self.rotor_kinetic_energy_j
        rigid = math.isinf(d.torsional_stiffness_n_m_per_rad)
        if end_stop and d.clutch == Clutch.LOCKED and rigid:
            ledger.end_stop_j += start_kinetic
            self._rotor_speed = 0.0
            self._engaged = False
        if not rigid:
            gear_accel = (
                0.0
                if end_stop
                else d.gear_ratio
                * (
                    angle_per_travel * travel_accel_mps2
                    + self.installation.angle_curvature_rad_per_m2(angle) * travel_rate_mps**2
                )
            )
            disc_torque, engaged = self._run_torsion(
                d.gear_ratio * disc_speed, gear_accel, source_v, source_ohm, tally
            )
            self._engaged = engaged
        else:
            disc_torque, engaged = self._run_rigid(
                angle,
                rotor_per_travel,
                disc_speed,
                travel_rate_mps,
                travel_accel_mps2,
                end_stop,
                source_v,
                source_ohm,
                tally,
            )
        ledger.rotor_kinetic_change_j += self.rotor_kinetic_energy_j - start_kinetic
        booked = self._booked_j() - booked_before
        ledger.mechanical_j += booked
        emf = values[EMF] - before[0]
        rotor = self._rotor_speed
        force = -force_from_torque_n(disc_torque, angle_per_travel)
        ledger.engaged_steps += bool(engaged)
        ledger.end_stop_steps += bool(end_stop)
        ledger.peak_dc_current_a = max(ledger.peak_dc_current_a, float(values[DC_PEAK]))
        return HarvesterStep(
            force_n=force,
            disc_angle_rad=angle,
            disc_speed_rad_s=disc_speed,
            disc_torque_n_m=disc_torque,
            rotor_angle_rad=self._rotor_angle,
            rotor_speed_rad_s=rotor,
            electromagnetic_torque_n_m=float(emf / (rotor * dt)) if rotor != 0.0 else 0.0,
            engaged=engaged,
            end_stop=end_stop,
            dc_charge_c=float(values[DC_CHARGE] - before[1]),
            dc_square_a2s=float(values[DC_SQUARE] - before[2]),
            dc_peak_current_a=float(values[DC_PEAK]),
            dc_energy_j=float(values[DC_ENERGY] - before[3]),
            mechanical_energy_j=booked,
            phase_currents_a=self.generator.currents_a,
        )

    def _run_rigid(
        self,
        angle: float,
        rotor_per_travel: float,
        disc_speed: float,
        travel_rate_mps: float,
        travel_accel_mps2: float,
        end_stop: bool,
        source_v: float,
        source_ohm: float,
        tally: ElectricalTally,
    ) -> tuple[float, bool]:
        """A rigid linkage: the clutch couples the rotor straight to the gear; returns the disc
        torque and engagement.
        """
        d = self.drivetrain
        drive, sense, engaged = self._input_speed(d.gear_ratio * disc_speed)
        if engaged:
            rotor_accel = (
                0.0
                if end_stop
                else sense
                * self._rotor_acceleration(
                    angle, rotor_per_travel, travel_rate_mps, travel_accel_mps2
                )
            )
            if (
                d.clutch != Clutch.LOCKED
                and d.rotor_inertia_kg_m2 > 0.0
                and rotor_accel < -self._resisting_torque / d.rotor_inertia_kg_m2
            ):
                engaged = False
        if engaged:
            self._torque_target = self._rotor_torque_for(
                self._force_command_n, sense * rotor_per_travel, drive
            )
            disc_torque = sense * self._run_engaged(
                drive, rotor_per_travel, rotor_accel, not self._engaged, source_v, source_ohm, tally
            )
            self._paid_motion = (self._rotor_speed, rotor_accel, sense, angle)
        else:
            if self._engaged:
                self._rotor_speed = self._paid_speed
            self._run_free(source_v, source_ohm, tally)
            disc_torque = 0.0
            self._inertial_force_n = 0.0
        if not (engaged and self._engaged):
            self._previous_accel = None
        self._engaged = engaged and not end_stop
        if engaged:
            self._inertial_force_n = (
                -self._inertial_disc_torque * sense * rotor_per_travel / d.gear_ratio
            )
        return disc_torque, engaged

    def _settle_paid_speed(self, angle: float) -> None:
        """The speed a rotor that was coupled to the strut over the last step keeps when the disc
        reached an end stop inside it and the one-way or dual clutch lets the rotor overrun:
        from how far the disc really turned before the stop held it (the plant's motion, not the
        start-of-step prediction the step's inertial force was computed from),
        ``w^2 = w0^2 + 2 a d(theta)`` for the acceleration ``a`` that force paid for. The
        kinetic energy that differs from the step's own booking is booked now.
        """
        if self._paid_motion is None:
            return
        common, accel, sense, previous_angle = self._paid_motion
        advance = sense * self.drivetrain.gear_ratio * (angle - previous_angle)
        speed = math.sqrt(max(common * common + 2.0 * accel * advance, 0.0))
        inertia = self.drivetrain.rotor_inertia_kg_m2
        self.ledger.rotor_kinetic_change_j += 0.5 * inertia * (speed * speed - common * common)
        self._rotor_speed = speed
        self._paid_speed = speed

    def _run_torsion(
        self,
        gear_speed: float,
        gear_accel: float,
        source_v: float,
        source_ohm: float,
        tally: ElectricalTally,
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
        d, dt, ledger = self.drivetrain, self.period_s, self.ledger
        inertia = d.rotor_inertia_kg_m2
        ratio = d.gear_ratio
        stiffness = d.torsional_stiffness_n_m_per_rad / (ratio * ratio)
        if d.clutch == Clutch.LOCKED:
            sense = 1.0
        else:
            both_ways = 1.0 if gear_speed >= 0.0 else -1.0
            sense = both_ways if d.clutch == Clutch.DUAL else self._drive_sign
        drive, drive_rate = sense * gear_speed, sense * gear_accel
        one_way = d.clutch != Clutch.LOCKED
        twist, speed = self._twist, self._rotor_speed
        torsion_period = 2.0 * math.pi * math.sqrt(inertia / stiffness)
        count = max(
            self.generator.substeps_for(max(abs(speed), abs(drive)), dt),
            math.ceil(20.0 * dt / torsion_period),
        )
        h = dt / count
        pole_pairs = self.generator.params.pole_pairs
        angle = self._rotor_angle
        resisting = self._resisting_torque
        start_potential = 0.5 * stiffness * twist * twist
        spring_impulse = 0.0
        for index in range(count):
            spring = stiffness * twist
            mid_speed = speed + 0.5 * h * (spring - resisting) / inertia
            if one_way:
                mid_speed = max(mid_speed, 0.0)
            emf_before = tally.values[EMF]
            self.generator.substep(
                pole_pairs * (angle + 0.5 * mid_speed * h),
                mid_speed,
                h,
                source_v,
                source_ohm,
                tally,
            )
            emf = float(tally.values[EMF] - emf_before)
            friction = bearing_torque_n_m(
                d.viscous_friction_n_m_s_per_rad, d.bearing_friction_n_m, mid_speed
            )
            ledger.friction_j += friction * mid_speed * h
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
        self._twist, self._rotor_speed, self._resisting_torque = twist, speed, resisting
        self._rotor_angle = angle % (2.0 * math.pi)
        ledger.torsion_change_j += 0.5 * stiffness * twist * twist - start_potential
        mean_spring = spring_impulse / dt
        disc_side = self._through_gear(mean_spring, drive if drive != 0.0 else mean_spring)
        return sense * disc_side, mean_spring != 0.0

    def _booked_j(self) -> float:
        """Everything the drivetrain and machine have booked so far (their share of the audit)."""
        ledger, values = self.ledger, self.ledger.electrical.values
        return (
            ledger.end_stop_j
            + ledger.torsion_change_j
            + ledger.gear_j
            + ledger.friction_j
            + ledger.clutch_j
            + ledger.rotor_kinetic_change_j
            + float(
                values[COPPER]
                + values[DIODE]
                + values[COMMUTATION]
                + values[MAGNETIC]
                + values[SWITCH]
                + values[DC_ENERGY]
            )
        )

    def _through_gear(self, rotor_torque: float, rotor_speed: float) -> float:
        """Disc torque for a rotor-side torque, losing ``1 - eta`` of the power whichever way it
        flows; books the loss.
        """
        eta = self.drivetrain.gear_efficiency
        ratio = self.drivetrain.gear_ratio
        driving = rotor_torque * rotor_speed >= 0.0
        disc_torque = ratio * rotor_torque / eta if driving else ratio * rotor_torque * eta
        self.ledger.gear_j += (
            abs(rotor_torque * rotor_speed)
            * (1.0 / eta - 1.0 if driving else 1.0 - eta)
            * self.period_s
        )
        return disc_torque

    def _rotor_acceleration(
        self, angle: float, rotor_per_travel: float, rate: float, measured_accel: float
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
        d = self.drivetrain
        inertia = d.rotor_inertia_kg_m2
        curvature = d.gear_ratio * self.installation.angle_curvature_rad_per_m2(angle)
        mass = self.strut_mass_kg
        if math.isinf(mass):
            accel = measured_accel
        else:
            others = mass * measured_accel - self._inertial_force_n
            for transmission in (1.0 / d.gear_efficiency, d.gear_efficiency):
                added = transmission * inertia * rotor_per_travel**2
                kinematic_force = (
                    transmission * inertia * rotor_per_travel * curvature * rate * rate
                )
                accel = (others - kinematic_force) / (mass + added)
                rotor_rate = rotor_per_travel * rate
                if (rotor_per_travel * accel + curvature * rate * rate) * rotor_rate >= 0.0:
                    break
        previous, self._previous_accel = self._previous_accel, accel
        if previous is not None:
            accel += 0.5 * (accel - previous)
        return rotor_per_travel * accel + curvature * rate * rate

    def _run_engaged(
        self,
        drive: float,
        rotor_per_travel: float,
        rotor_accel: float,
        engaging: bool,
        source_v: float,
        source_ohm: float,
        tally: ElectricalTally,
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
        d, dt, ledger = self.drivetrain, self.period_s, self.ledger
        inertia = d.rotor_inertia_kg_m2
        start = self._rotor_speed
        common = drive
        impact_torque = 0.0
        if engaging:
            reflected = (
                self.strut_mass_kg / rotor_per_travel**2 if rotor_per_travel != 0.0 else math.inf
            )
            seen = inertia / d.gear_efficiency
            if math.isinf(reflected):
                common = drive
                strut_loss = seen * (drive - start) * drive
            else:
                common = (reflected * drive + seen * start) / (reflected + seen)
                strut_loss = 0.5 * reflected * (drive * drive - common * common)
            gear_loss = (1.0 / d.gear_efficiency - 1.0) * inertia * (common - start) * common
            ledger.clutch_j += (
                strut_loss - 0.5 * inertia * (common * common - start * start) - gear_loss
            )
            impact_torque = inertia * (common - start) / dt
        inertial_torque = impact_torque + inertia * rotor_accel
        spin, end = common + 0.5 * rotor_accel * dt, common + rotor_accel * dt
        if d.clutch != Clutch.LOCKED:
            spin, end = max(spin, 0.0), max(end, 0.0)
        self._rotor_speed = common
        if self._drive != Drive.OFF and self.inverter is not None:
            self._torque_target -= self.inverter.inertia_compensation * inertia * rotor_accel
        electrical_torque = self._machine_torque(spin, source_v, source_ohm, tally)
        friction_torque = bearing_torque_n_m(
            d.viscous_friction_n_m_s_per_rad, d.bearing_friction_n_m, spin
        )
        ledger.friction_j += friction_torque * spin * dt
        direction = spin if spin != 0.0 else drive
        self._paid_speed = end
        self._resisting_torque = electrical_torque + friction_torque
        self._inertial_disc_torque = self._through_gear(inertial_torque, direction)
        return self._inertial_disc_torque + self._through_gear(
            electrical_torque + friction_torque, spin
        )

    def _rotor_torque_for(
        self, force_n: float, rotor_per_travel: float, rotor_speed: float
    ) -> float:
        """Rotor torque against the rotation that makes ``force_n`` on the suspension through the
        gear's efficiency.

        A clutch that is not locked cannot carry a motoring torque; the command is held to braking.
        """
        if rotor_per_travel == 0.0 or self._drive == Drive.OFF:
            return 0.0
        nominal = -force_n / rotor_per_travel
        eta = self.drivetrain.gear_efficiency
        torque = nominal * eta if nominal * rotor_speed >= 0.0 else nominal / eta
        if self.drivetrain.clutch != Clutch.LOCKED:
            torque = max(torque, 0.0)
        return torque

    def _machine_torque(
        self, speed: float, source_v: float, source_ohm: float, tally: ElectricalTally
    ) -> float:
        """Run the machine through the step at ``speed``; returns its mean torque against the
        rotation.
        """
        inverter = self.inverter
        if (
            self._drive != Drive.OFF
            and inverter is not None
            and source_v >= inverter.min_bus_voltage_v
        ):
            torque = self._drive_inverter(speed, source_v, source_ohm, tally, inverter)
            if torque is not None:
                return torque
        emf_before = tally.values[EMF]
        self._spin(speed, source_v, source_ohm, tally)
        emf = float(tally.values[EMF] - emf_before)
        return emf / (speed * self.period_s) if speed != 0.0 else 0.0

    def _drive_inverter(
        self,
        speed: float,
        source_v: float,
        source_ohm: float,
        tally: ElectricalTally,
        inverter: InverterParameters,
    ) -> float | None:
        """One step of the current-controlled inverter toward the torque target; books it and
        returns the torque.

        ``regenerate`` tries the target, then half of it, then no torque, and keeps the
        first that delivers energy to the bus; if none does it returns ``None`` and the
        gates stay off for the step.
        """
        params, dt = self.generator.params, self.period_s
        pole_pairs = params.pole_pairs
        start_angle = pole_pairs * self._rotor_angle
        start = phasor_from_phases(self.generator.currents_a, start_angle)
        emf = params.emf_constant_v_s_per_rad * speed
        reactance = pole_pairs * speed * params.phase_inductance_h
        resistance = params.phase_resistance_ohm + inverter.switch_resistance_ohm
        limit = voltage_limit_v(source_v)
        target = current_target(
            self._torque_target,
            params.emf_constant_v_s_per_rad,
            emf,
            reactance,
            resistance,
            limit,
            inverter.current_limit_a,
        )
        candidates = (target,) if self._drive == Drive.MOTOR else (target, 0.5 * target, 0j)
        for candidate in candidates:
            result = drive_step(
                start,
                candidate,
                emf,
                reactance,
                params.phase_resistance_ohm,
                params.phase_inductance_h,
                inverter.switch_resistance_ohm,
                params.emf_constant_v_s_per_rad,
                limit,
                dt,
            )
            if self._drive == Drive.MOTOR or result.dc_energy_j >= 0.0:
                break
        else:
            return None
        values = tally.values
        current = bus_current_a(result.dc_energy_j, source_v, source_ohm, dt)
        values[EMF] += result.emf_j
        values[COPPER] += result.copper_j
        values[SWITCH] += result.switch_j
        values[MAGNETIC] += result.magnetic_change_j
        values[DC_ENERGY] += result.dc_energy_j
        values[DC_CHARGE] += current * dt
        values[DC_SQUARE] += current * current * dt
        values[DC_PEAK] = max(values[DC_PEAK], abs(current))
        self._rotor_angle = (self._rotor_angle + speed * dt) % (2.0 * math.pi)
        self.generator.current_state[:] = phases_from_phasor(
            result.end_current_a, pole_pairs * self._rotor_angle
        )
        return result.resisting_torque_n_m

    def _spin(
        self, speed: float, source_v: float, source_ohm: float, tally: ElectricalTally
    ) -> None:
        if self.generator.is_idle(speed, source_v):
            angle = self._rotor_angle + speed * self.period_s
        else:
            angle = self.generator.spin(
                self._rotor_angle, speed, self.period_s, source_v, source_ohm, tally
            )
        self._rotor_angle = angle % (2.0 * math.pi)

    def _run_free(self, source_v: float, source_ohm: float, tally: ElectricalTally) -> None:
        """Rotor freewheeling over the step, slowed by the generator's load and friction."""
        d, ledger = self.drivetrain, self.ledger
        inertia = d.rotor_inertia_kg_m2
        speed = self._rotor_speed
        if inertia == 0.0 or speed == 0.0:
            self._rotor_speed = 0.0
            self._spin(0.0, source_v, source_ohm, tally)
            return
        generator = self.generator
        idle = generator.is_idle(speed, source_v)
        count = 1 if idle else generator.substeps_for(speed, self.period_s)
        angle, speed, friction = coast(
            generator.current_state,
            tally.values,
            generator.kernel_params,
            self._rotor_angle,
            speed,
            inertia,
            d.viscous_friction_n_m_s_per_rad,
            d.bearing_friction_n_m,
            self.period_s / count,
            count,
            idle,
            source_v,
            source_ohm,
        )
        ledger.friction_j += friction
        self._rotor_speed = speed
        self._rotor_angle = angle % (2.0 * math.pi)


@njit(cache=True)
def bearing_torque_n_m(
    viscous_n_m_s_per_rad: float, coulomb_n_m: float, speed_rad_s: float
) -> float:
    """Friction torque of the rotor bearings (viscous plus Coulomb), in the sense of the
    rotation.
    """
    if speed_rad_s == 0.0:
        return 0.0
    return viscous_n_m_s_per_rad * speed_rad_s + math.copysign(coulomb_n_m, speed_rad_s)


@njit(cache=True)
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
