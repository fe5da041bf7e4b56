"""The closed sets of the model: each kind of clutch, drive, controller mode, electrical model,
linkage and road, and the groups of modes the rules refer to.

A light module (no numpy, no numba) so that the configuration, the command line and every node
can name these without loading the blocks' physics. Each is a ``StrEnum``: its members print,
compare and parse as the words parameters and messages use.
"""

from __future__ import annotations

from enum import StrEnum


class Clutch(StrEnum):
    """How the disc drives the rotor."""

    ONE_WAY = "one_way"
    """A one-way bearing: the rotor is driven on one stroke and freewheels on the other."""
    LOCKED = "locked"
    """Both ways: torque passes in either direction, so the machine can also motor."""
    DUAL = "dual"
    """A full-wave motion rectifier: both strokes drive the rotor the same way round."""


class Exchange(StrEnum):
    """How the blocks hand each other their outputs within a step (``sim.exchange``)."""

    SEQUENTIAL = "sequential"
    """In the order the messages flow: the plant, the controller, the linkage, the plant again;
    three hops in series per step."""
    PIPELINED = "pipelined"
    """Every block steps from the others' outputs of the step before, so all step at once and a
    step waits for one hop; the plant's prediction and the controller's gradient carry the
    coupling across the step's delay."""


class Stroke(StrEnum):
    """A direction of suspension travel."""

    COMPRESSION = "compression"
    EXTENSION = "extension"


class Drive(StrEnum):
    """Inverter operation for one step."""

    OFF = "off"
    """Gates off: the machine sees a diode bridge."""
    REGENERATE = "regenerate"
    """Braking that only ever delivers energy to the bus."""
    MOTOR = "motor"
    """Motoring allowed: the bus may spend energy on the suspension."""

    @property
    def code(self) -> float:
        """The number a trace's ``drive_mode`` column stores for this drive (its place in
        ``DRIVES``).
        """
        return float(DRIVES.index(self))


DRIVES: tuple[Drive, ...] = tuple(Drive)
"""Every drive, in the order of their trace codes."""


class EmfShape(StrEnum):
    """Back-EMF waveform of the PM machine."""

    SINUSOIDAL = "sinusoidal"
    TRAPEZOIDAL = "trapezoidal"


class ElectricalModel(StrEnum):
    """How the machine and its bridge are integrated."""

    PHASE_RESOLVED = "phase_resolved"
    """Phase currents and diodes in sub-steps of the electrical period."""
    MEAN_VALUE = "mean_value"
    """The averaged six-pulse bridge, with commutation overlap."""


class TorsionModel(StrEnum):
    """How the linkage twists under torque."""

    RIGID = "rigid"
    THIN_WALLED_CYLINDER = "thin_walled_cylinder"
    """The paper's torsionally compliant rods as an imaginary thin-walled cylinder (section 4.1)."""


class RoadProfile(StrEnum):
    """The kinds of road a run can drive."""

    ISO8608 = "iso8608"
    """Random road of one ISO 8608 grade."""
    VARIABLE = "variable"
    """Random road in segments, each with its own grade, length and speed."""
    SINE = "sine"
    SWEEP = "sweep"
    """A sine of linearly rising frequency over the run."""
    BUMP = "bump"
    POTHOLE = "pothole"
    RECORDED = "recorded"
    """The road of a recorded bag, replayed."""


RANDOM_PROFILES: frozenset[RoadProfile] = frozenset({RoadProfile.ISO8608, RoadProfile.VARIABLE})


class ControllerMode(StrEnum):
    """What the controller does with the linkage-generator."""

    PASSIVE = "passive"
    """A conventional damper; no linkage-generator."""
    REGEN = "regen"
    """Diode-bridge harvesting, no control."""
    SEMI_SKYHOOK = "semi_skyhook"
    SEMI_GROUNDHOOK = "semi_groundhook"
    ACTIVE_SKYHOOK = "active_skyhook"
    ACTIVE_LQR = "active_lqr"
    ENERGY_AWARE = "energy_aware"
    """Active while the supercapacitor holds energy, semi-active otherwise."""


class ControlLaw(StrEnum):
    """The force law a controlled mode follows."""

    SKYHOOK = "skyhook"
    GROUNDHOOK = "groundhook"
    LQR = "lqr"


MODES: tuple[ControllerMode, ...] = tuple(ControllerMode)


ENERGY_AWARE_LAWS: tuple[ControlLaw, ...] = (ControlLaw.SKYHOOK, ControlLaw.LQR)


MODE_LAWS: dict[ControllerMode, ControlLaw] = {
    ControllerMode.SEMI_SKYHOOK: ControlLaw.SKYHOOK,
    ControllerMode.SEMI_GROUNDHOOK: ControlLaw.GROUNDHOOK,
    ControllerMode.ACTIVE_SKYHOOK: ControlLaw.SKYHOOK,
    ControllerMode.ACTIVE_LQR: ControlLaw.LQR,
}
"""The law of each mode that has a fixed one (``energy_aware`` runs the one it is set to)."""


MOTORING_MODES: frozenset[ControllerMode] = frozenset(
    {ControllerMode.ACTIVE_SKYHOOK, ControllerMode.ACTIVE_LQR, ControllerMode.ENERGY_AWARE}
)
"""Modes that may run the machine as a motor: they need a clutch that carries torque both ways."""


INVERTER_MODES: frozenset[ControllerMode] = MOTORING_MODES | {
    ControllerMode.SEMI_SKYHOOK,
    ControllerMode.SEMI_GROUNDHOOK,
}
"""Modes that run the machine through the inverter."""


UNCONTROLLED_MODES: frozenset[ControllerMode] = frozenset(
    {ControllerMode.PASSIVE, ControllerMode.REGEN}
)


CORNERS = ("front_left", "front_right", "rear_left", "rear_right")
"""A car's corners: the order the two-track road gives their heights in, and the namespaces a
vehicle's corners run under."""
WHEELBASE_RANGE_M = (1.5, 5.0)
TRACK_WIDTH_RANGE_M = (1.0, 2.5)
"""The car geometries a vehicle may have (a small city car to a long truck)."""
