"""The graph's topics: names, standard message types, QoS, and how each block's values map onto
fields.

Names are relative (the graph runs under a namespace, ``/suspension`` by default),
except ``/clock`` and ``/diagnostics``. Every message of step ``k`` is stamped with the
simulation time ``t_k = k / sim.rate_hz``. The road, ``/clock`` and the bus carry one
message per instant ``t_0 .. t_N`` of an ``N``-step run (the bus before each step and
after the last, the road at both ends of every step); every other topic one per step.
What each field carries, with its unit, is the ``fields`` of each topic below (the manual's
topic table is generated from them); the layouts that write and read them follow.
"""

from __future__ import annotations

import dataclasses
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelStamped, PointStamped, Vector3Stamped, WrenchStamped
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState, Imu, JointState
from std_msgs.msg import Header

from suspension_regen.model.kinds import CORNERS, Drive
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.nodes import cdr

DEFAULT_NAMESPACE = "/suspension"
_FLOAT32 = struct.Struct("<6f")


class NodePhase(StrEnum):
    """Where a block node is in its run, as its ``/diagnostics`` status reports under ``phase``."""

    CONFIGURING = "configuring"
    """Declaring parameters and fetching other nodes' keys."""
    READY = "ready"
    """Configured, subscribed and waiting for the road's start."""
    RUNNING = "running"
    FINISHED = "finished"
    """Past the run's last step; the ledger in the status is final."""


HISTORY_DEPTH = 1000
"""Samples each writer keeps: a reader that matched late, or lags, gets them (reliable, transient
local).
"""

STEP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=HISTORY_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
TAKEN_TOPIC = "run_monitor/taken_steps"
"""Where the launcher's run monitor says how many steps of every topic it has taken (relative to
the corner's namespace; ``std_msgs/UInt64``)."""
TAKEN_EVERY_STEPS = 100
"""The monitor says so each time this many more steps are taken."""
MONITOR_WINDOW_STEPS = HISTORY_DEPTH // 2
"""The launcher's window: the road's steps beyond the monitor's last word, well inside what each
writer keeps however late that word comes (``TAKEN_EVERY_STEPS`` and the bus's lead)."""
TAKEN_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
DIAGNOSTICS_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)


@dataclass(frozen=True)
class Topic:
    """One topic of the graph: name, type, the node that publishes it, the graph's nodes that read
    it.
    """

    name: str
    type: type
    publisher: str
    readers: tuple[str, ...] = ()
    per_instant: bool = False
    """One message per instant t_0 .. t_N (N + 1) instead of one per step."""
    fields: str = ""
    """What its fields carry, with units (the manual's topic table)."""
    pipelined_readers: tuple[str, ...] | None = None
    """The graph's nodes that read it under ``sim.exchange: pipelined``, where not ``readers``."""

    def readers_in(self, pipelined: bool) -> tuple[str, ...]:
        """The graph's nodes that read it under the exchange (``pipelined`` or sequential)."""
        if pipelined and self.pipelined_readers is not None:
            return self.pipelined_readers
        return self.readers


def corner_topic(corner: str, topic: Topic) -> Topic:
    """``topic`` under a vehicle corner's namespace (its full name)."""
    return dataclasses.replace(topic, name=f"/{corner}/{topic.name}")


ROAD_PROFILE = Topic(
    "road/profile",
    PointStamped,
    "road_profile",
    ("quarter_car",),
    per_instant=True,
    fields="`point.x` distance travelled (m), `point.z` road height under the wheel (m)",
)
CLOCK = Topic(
    "/clock", Clock, "road_profile", (), per_instant=True, fields="`clock`: simulated time (s)"
)
PLANT_STATE = Topic(
    "quarter_car/state",
    JointState,
    "quarter_car",
    ("active_controller", "linkage_generator"),
    pipelined_readers=(),
    fields="joints `body`, `wheel`, `suspension`, `tire`: position (x_b, x_w, x_b - x_w,"
    " x_w - x_g; m), velocity (m/s), effort (m_b x_b'', m_w x_w'', the actuator force over the"
    " previous step, the dynamic tyre load; N)",
)
BODY_IMU = Topic(
    "quarter_car/body_imu",
    Imu,
    "quarter_car",
    fields="`linear_acceleration.z`: the body's specific force x_b'' + g (m/s^2, REP 145); no"
    " orientation (`orientation_covariance[0] = -1`)",
)
FORCE_COMMAND = Topic(
    "controller/force_command",
    WrenchStamped,
    "active_controller",
    ("linkage_generator",),
    fields="`wrench.force.z`: the commanded force, pushing the body up (N)",
)
DRIVE_MODE = Topic(
    "controller/drive_mode",
    Header,
    "active_controller",
    ("linkage_generator",),
    fields="`frame_id`: the drive, `off`, `regenerate` or `motor`",
)
LINKAGE_STATE = Topic(
    "linkage/state",
    JointState,
    "linkage_generator",
    fields="joints `disc`, `rotor`: angle (rad), speed (rad/s), effort (disc torque,"
    " electromagnetic torque; N m)",
)
LINKAGE_FORCE = Topic(
    "linkage/force",
    WrenchStamped,
    "linkage_generator",
    ("quarter_car",),
    pipelined_readers=("quarter_car", "active_controller"),
    fields="`wrench.force.z`: the linkage's force on the suspension over the step (N)",
)
DC_OUTPUT = Topic(
    "linkage/dc_output",
    Vector3Stamped,
    "linkage_generator",
    ("rectifier_supercap",),
    fields="x charge (C), y int I^2 dt (A^2 s), z DC energy of the step (J)",
)
ENERGY_POWER = Topic(
    "energy/power",
    Vector3Stamped,
    "linkage_generator",
    fields="x harvested, y spent on motoring, z net (x - y) power of the step (W)",
)
STORAGE_BUS = Topic(
    "storage/bus",
    Vector3Stamped,
    "rectifier_supercap",
    ("road_profile", "active_controller", "linkage_generator"),
    per_instant=True,
    fields="at t_k: x Thevenin voltage (V), y Thevenin resistance (ohm), z capacitor voltage (V)",
)
STORAGE_STATE = Topic(
    "storage/state",
    BatteryState,
    "rectifier_supercap",
    fields="`voltage`, `current` (step means; V, A), `charge`, `capacity` (Ah), `percentage`"
    " (U_c / U_rated), `power_supply_status`, `power_supply_health` (overvoltage while"
    " shunting), `cell_voltage`",
)
DIAGNOSTICS = Topic(
    "/diagnostics",
    DiagnosticArray,
    "",
    fields="one status per node, named by its full name: phase, lifecycle state, step, warnings;"
    " ERROR naming what stalled; when it finishes, its energy ledger",
)
BODY_ACCEL = Topic(
    "/vehicle/body/accel",
    AccelStamped,
    "full_car",
    fields="a full car's body at its centre of mass, each the mean over the step before the"
    " stamp: `accel.linear.z` heave (m/s^2), `accel.angular.x` roll, left side up,"
    " `accel.angular.y` pitch, nose down (rad/s^2)",
)
"""A full car's body accelerations at its centre of mass (REP 103 axes: x forward, y left, z up):
heave along z, roll about x (left side up), pitch about y (nose down); each the body's mean
over the step before the stamp (zero at the first), as its ride metrics take them."""

PLANT_PREDICTION = Topic(
    "quarter_car/predicted_state",
    JointState,
    "quarter_car",
    ("active_controller", "linkage_generator"),
    fields="`sim.exchange: pipelined` only. As `quarter_car/state`, stamped t_k: the state at"
    " t_k+1 if the actuator force the plant holds at t_k is held over the step from t_k too (its"
    " effort on `suspension`: that force)",
)
PLANT_SENSITIVITY = Topic(
    "quarter_car/state_per_newton",
    JointState,
    "quarter_car",
    ("active_controller", "linkage_generator"),
    fields="`sim.exchange: pipelined` only. The change of `quarter_car/predicted_state`, field by"
    " field, per newton of the actuator force over the step from t_k (m/N, m/s/N; effort N/N)",
)
COMMAND_LAW = Topic(
    "controller/command_law",
    JointState,
    "active_controller",
    ("linkage_generator",),
    fields="`sim.exchange: pipelined` only. The law behind `controller/force_command`: effort on"
    " `suspension` the law's force before the force limit and the semi-active gate (N);"
    " velocity on `body`, `wheel` and position on `suspension`, `tire` its change per unit of"
    " each (N s/m, N/m). Where the command is held from an earlier sample: the command, and"
    " zeros",
)
PLANT_CORNER_SENSITIVITY = Topic(
    "quarter_car/state_per_corner_newton",
    JointState,
    "full_car",
    ("active_controller", "linkage_generator"),
    fields="`sim.exchange: pipelined` on a vehicle with a body only, in place of"
    " `quarter_car/state_per_newton`: the change of this corner's `quarter_car/predicted_state`"
    " per newton of each corner's actuator force over the step from t_k (the body carries every"
    " force to every corner), as `quarter_car/state_per_newton` carries one, under the joints"
    " `CORNER/body`, `CORNER/wheel`, `CORNER/suspension`, `CORNER/tire` of each force's corner in"
    " turn (front_left, front_right, rear_left, rear_right; effort on `CORNER/suspension` 1 N/N"
    " for this corner's own force, 0 for the others')",
)
PIPELINE_TOPICS: tuple[Topic, ...] = (
    PLANT_PREDICTION,
    PLANT_SENSITIVITY,
    PLANT_CORNER_SENSITIVITY,
    COMMAND_LAW,
)
"""The topics only the pipelined exchange publishes, once per step: what carries the coupling
across the step each block waits for (not recorded: a recording holds the physics, and these
follow from it)."""

STEP_TOPICS: tuple[Topic, ...] = (
    ROAD_PROFILE,
    CLOCK,
    PLANT_STATE,
    BODY_IMU,
    FORCE_COMMAND,
    DRIVE_MODE,
    LINKAGE_STATE,
    LINKAGE_FORCE,
    DC_OUTPUT,
    ENERGY_POWER,
    STORAGE_BUS,
    STORAGE_STATE,
)
"""Every topic that carries one message per step (or per instant), in the order a step's messages
flow.
"""

CHAIN: tuple[Topic, ...] = (ROAD_PROFILE, PLANT_STATE, DRIVE_MODE, ENERGY_POWER, STORAGE_STATE)
"""Per node, in the order a step passes through them, the last topic it publishes in a step (that
the run monitor always watches); the first one missing names a stalled node, also one stopped
halfway through its publications.
"""

# Message layouts: each is written and read here only, as CDR bytes (nodes/cdr.py). -------------

PLANT_JOINTS = ["body", "wheel", "suspension", "tire"]
LINKAGE_JOINTS = ["disc", "rotor"]
FRAMES = {
    ROAD_PROFILE.name: "road",
    PLANT_STATE.name: "suspension",
    PLANT_PREDICTION.name: "suspension",
    PLANT_SENSITIVITY.name: "suspension",
    PLANT_CORNER_SENSITIVITY.name: "suspension",
    COMMAND_LAW.name: "suspension",
    BODY_IMU.name: "body",
    FORCE_COMMAND.name: "suspension",
    LINKAGE_STATE.name: "linkage",
    LINKAGE_FORCE.name: "suspension",
    DC_OUTPUT.name: "bus",
    ENERGY_POWER.name: "bus",
    STORAGE_BUS.name: "bus",
    STORAGE_STATE.name: "bus",
    BODY_ACCEL.name: "body",
}
"""The header frame of each step topic (``controller/drive_mode`` carries the drive there)."""
_NO_VALUES = (0.0,) * 12


def _vector_template(topic: Topic) -> cdr.Template:
    return cdr.Template(cdr.vector3_stamped(0, FRAMES[topic.name], 0.0, 0.0, 0.0))


def _wrench_template(topic: Topic) -> cdr.Template:
    return cdr.Template(cdr.wrench_stamped(0, FRAMES[topic.name], _NO_VALUES[:3], _NO_VALUES[:3]))


def _joints_template(topic: Topic, names: list[str]) -> cdr.Template:
    zeros = [0.0] * len(names)
    fields = cdr.JointStateFields(0, FRAMES[topic.name], names, zeros, zeros, zeros)
    return cdr.Template(cdr.joint_state(fields))


_ROAD = cdr.Template(cdr.point_stamped(0, FRAMES[ROAD_PROFILE.name], 0.0, 0.0, 0.0))
_CLOCK = cdr.Template(cdr.clock(0))
_PLANT = _joints_template(PLANT_STATE, PLANT_JOINTS)
_LINKAGE = _joints_template(LINKAGE_STATE, LINKAGE_JOINTS)
_CORNER_SENSITIVITY = _joints_template(
    PLANT_CORNER_SENSITIVITY,
    [f"{corner}/{joint}" for corner in CORNERS for joint in PLANT_JOINTS],
)
_IMU = cdr.Template(
    cdr.imu(
        cdr.ImuFields(
            0,
            FRAMES[BODY_IMU.name],
            cdr.NO_ORIENTATION,
            cdr.UNKNOWN_COVARIANCE,
            (0.0, 0.0, 0.0),
            cdr.ZERO_COVARIANCE,
            (0.0, 0.0, 0.0),
            cdr.ZERO_COVARIANCE,
        )
    )
)
_COMMAND = _wrench_template(FORCE_COMMAND)
_LINKAGE_FORCE = _wrench_template(LINKAGE_FORCE)
_BODY_ACCEL = _wrench_template(BODY_ACCEL)
"""``geometry_msgs/AccelStamped`` has ``WrenchStamped``'s layout: a header and two vectors."""
_VECTORS = {topic.name: _vector_template(topic) for topic in (DC_OUTPUT, ENERGY_POWER, STORAGE_BUS)}
_DRIVES = {drive: cdr.Template(cdr.header(0, drive)) for drive in Drive}
_BATTERY = cdr.Template(
    cdr.battery_state(
        cdr.BatteryStateFields(
            0,
            FRAMES[STORAGE_STATE.name],
            *(0.0,) * 7,
            0,
            0,
            BatteryState.POWER_SUPPLY_TECHNOLOGY_UNKNOWN,
            True,
            [0.0],
            [],
            "supercapacitor",
            "",
        )
    )
)


def road_profile(time_ns: int, distance_m: float, height_m: float) -> bytes:
    """``road/profile``: the distance travelled and the road's height under the tyre."""
    return _ROAD.render(time_ns, (distance_m, 0.0, height_m))


def road_profile_of(data: bytes) -> tuple[float, float]:
    """Distance travelled and road height of a ``road/profile`` message."""
    _, _, (distance_m, _, height_m) = cdr.read_vector(data)
    return distance_m, height_m


def clock(time_ns: int) -> bytes:
    """``/clock``."""
    return _CLOCK.render(time_ns)


class PlantJoints(NamedTuple):
    """What ``quarter_car/state`` carries, joint by joint (``PLANT_JOINTS``): positions (m),
    velocities (m/s) and efforts (N)."""

    position: tuple[float, ...]
    velocity: tuple[float, ...]
    effort: tuple[float, ...]


def plant_joints(
    state: QuarterCarState,
    road_rate_mps: float,
    body_mass_kg: float,
    wheel_mass_kg: float,
    actuator_force_n: float,
) -> PlantJoints:
    """The plant's state at ``t_k`` as its message carries it: the accelerations as the forces
    ``m x''``, the actuator force over the previous step, the dynamic tyre load."""
    return PlantJoints(
        (
            state.body_position_m,
            state.wheel_position_m,
            state.suspension_travel_m,
            state.tire_deflection_m,
        ),
        (
            state.body_velocity_mps,
            state.wheel_velocity_mps,
            state.body_velocity_mps - state.wheel_velocity_mps,
            state.wheel_velocity_mps - road_rate_mps,
        ),
        (
            body_mass_kg * state.body_accel_mps2,
            wheel_mass_kg * state.wheel_accel_mps2,
            actuator_force_n,
            state.dynamic_tire_load_n,
        ),
    )


def command_law_joints(law_force_n: float, gradient: Sequence[float]) -> PlantJoints:
    """``controller/command_law``'s joints: the law's force, and its gradient over
    ``[x_b', x_w', x_b - x_w, x_w - x_g]`` (``model.controller.command_law``)."""
    return PlantJoints(
        (0.0, 0.0, gradient[2], gradient[3]),
        (gradient[0], gradient[1], 0.0, 0.0),
        (0.0, 0.0, law_force_n, 0.0),
    )


def command_law_of(joints: PlantJoints) -> tuple[float, tuple[float, float, float, float]]:
    """The law's force and gradient a ``controller/command_law`` message carries."""
    position, velocity, effort = joints
    return effort[2], (velocity[0], velocity[1], position[2], position[3])


def plant_message(time_ns: int, joints: PlantJoints) -> bytes:
    """``quarter_car/state`` (or another topic of the plant's joints) carrying ``joints``."""
    return _PLANT.render(time_ns, *joints)


def plant_joints_of(data: bytes) -> PlantJoints:
    fields = cdr.read_joint_state(data)
    return PlantJoints(tuple(fields.position), tuple(fields.velocity), tuple(fields.effort))


def corner_sensitivity(time_ns: int, per_corner: Sequence[PlantJoints]) -> bytes:
    """``quarter_car/state_per_corner_newton`` carrying a corner's sensitivity to each corner's
    force (``per_corner``, in ``CORNERS`` order)."""
    return _CORNER_SENSITIVITY.render(
        time_ns,
        *(tuple(value for joints in per_corner for value in joints[part]) for part in range(3)),
    )


def corner_sensitivity_of(data: bytes) -> tuple[PlantJoints, ...]:
    """The sensitivities to each corner's force a ``quarter_car/state_per_corner_newton``
    message carries, in ``CORNERS`` order."""
    fields = cdr.read_joint_state(data)
    width = len(PLANT_JOINTS)
    return tuple(
        PlantJoints(
            tuple(fields.position[start : start + width]),
            tuple(fields.velocity[start : start + width]),
            tuple(fields.effort[start : start + width]),
        )
        for start in range(0, width * len(CORNERS), width)
    )


def plant_state_of(
    joints: PlantJoints, body_mass_kg: float, wheel_mass_kg: float
) -> QuarterCarState:
    """The plant's state from what its message carries (the masses turn efforts back into
    accelerations)."""
    position, velocity, effort = joints
    return QuarterCarState(
        body_velocity_mps=velocity[0],
        wheel_velocity_mps=velocity[1],
        body_position_m=position[0],
        wheel_position_m=position[1],
        body_accel_mps2=effort[0] / body_mass_kg,
        wheel_accel_mps2=effort[1] / wheel_mass_kg,
        suspension_travel_m=position[2],
        tire_deflection_m=position[3],
        dynamic_tire_load_n=effort[3],
    )


def corrected_plant_state(
    prediction: PlantJoints,
    sensitivity: PlantJoints,
    force_change_n: float,
    body_mass_kg: float,
    wheel_mass_kg: float,
) -> QuarterCarState:
    """The plant's state at ``t_k`` from its prediction stamped ``t_k-1`` and that prediction's
    sensitivity (``quarter_car/predicted_state``, ``quarter_car/state_per_newton``), for the
    linkage's force over the step from ``t_k-1`` ``force_change_n`` away from the one the plant
    held (``model.quarter_car.corrected_state``)."""
    import numpy as np

    from suspension_regen.model.quarter_car import corrected_state

    out = np.zeros(len(QuarterCarState._fields))
    corrected_state(
        np.array(plant_state_of(prediction, body_mass_kg, wheel_mass_kg)),
        np.array(plant_state_of(sensitivity, body_mass_kg, wheel_mass_kg)),
        force_change_n,
        out,
    )
    return QuarterCarState(*out.tolist())


def corrected_corner_state(
    prediction: PlantJoints,
    per_corner: Sequence[PlantJoints],
    force_changes_n: Sequence[float],
    body_mass_kg: float,
    wheel_mass_kg: float,
) -> QuarterCarState:
    """A full car's corner's state at ``t_k`` from its prediction stamped ``t_k-1`` corrected
    with every corner's change of force (``quarter_car/state_per_corner_newton``;
    ``model.full_car.corrected_corner_state``, as the offline runner corrects it)."""
    import numpy as np

    from suspension_regen.model.full_car import corrected_corner_state as corrected

    out = np.zeros(len(QuarterCarState._fields))
    corrected(
        np.array(plant_state_of(prediction, body_mass_kg, wheel_mass_kg)),
        np.array([plant_state_of(joints, body_mass_kg, wheel_mass_kg) for joints in per_corner]),
        np.array(force_changes_n, dtype=float),
        out,
    )
    return QuarterCarState(*out.tolist())


def specific_force(time_ns: int, specific_force_mps2: float) -> bytes:
    """``quarter_car/body_imu`` carrying the specific force (``x_b'' + g``) itself."""
    return _IMU.render(
        time_ns,
        cdr.NO_ORIENTATION,
        cdr.UNKNOWN_COVARIANCE,
        (0.0, 0.0, 0.0),
        cdr.ZERO_COVARIANCE,
        (0.0, 0.0, specific_force_mps2),
        cdr.ZERO_COVARIANCE,
    )


def force_command(time_ns: int, force_n: float) -> bytes:
    """``controller/force_command``: the commanded force along z, body up."""
    return _COMMAND.render(time_ns, (0.0, 0.0, force_n, 0.0, 0.0, 0.0))


def linkage_force(time_ns: int, force_n: float) -> bytes:
    """``linkage/force``: the linkage's force on the suspension along z."""
    return _LINKAGE_FORCE.render(time_ns, (0.0, 0.0, force_n, 0.0, 0.0, 0.0))


def body_accel(time_ns: int, heave_mps2: float, pitch_radps2: float, roll_radps2: float) -> bytes:
    """``/vehicle/body/accel``: heave, and pitch (nose up) and roll (left side up) accelerations,
    on REP 103 axes (pitch about y is nose down)."""
    return _BODY_ACCEL.render(time_ns, (0.0, 0.0, heave_mps2, roll_radps2, -pitch_radps2, 0.0))


def body_accel_of(data: bytes) -> tuple[float, float, float]:
    """``(heave, pitch nose up, roll left side up)`` of a ``/vehicle/body/accel`` message."""
    values = cdr.read_wrench(data)[2]
    return values[2], -values[4], values[3]


def force_of(data: bytes) -> float:
    """The force along z of a ``controller/force_command`` or ``linkage/force`` message."""
    return cdr.read_wrench(data)[2][2]


def drive_mode(time_ns: int, drive: str) -> bytes:
    """``controller/drive_mode``: the inverter drive, named in the header's frame."""
    return _DRIVES[Drive(drive)].render(time_ns)


def drive_of(data: bytes) -> str:
    """The drive a ``controller/drive_mode`` message names."""
    return cdr.read_header(data)[1]


class LinkageState(NamedTuple):
    """What ``linkage/state`` carries, joint by joint (``LINKAGE_JOINTS``)."""

    disc_angle_rad: float
    rotor_angle_rad: float
    disc_speed_rad_s: float
    rotor_speed_rad_s: float
    disc_torque_n_m: float
    electromagnetic_torque_n_m: float


def linkage_state(time_ns: int, state: LinkageState) -> bytes:
    """``linkage/state``."""
    return _LINKAGE.render(time_ns, state[0:2], state[2:4], state[4:6])


def linkage_state_of(data: bytes) -> LinkageState:
    """The values a ``linkage/state`` message carries."""
    fields = cdr.read_joint_state(data)
    return LinkageState(*fields.position[:2], *fields.velocity[:2], *fields.effort[:2])


class DcOutput(NamedTuple):
    """``linkage/dc_output``'s vector: what the linkage-generator delivered to the bus in a step."""

    dc_charge_c: float
    dc_square_a2s: float
    """The integral of the DC current squared, for the bus's ESR loss."""
    dc_energy_j: float


class EnergyPower(NamedTuple):
    """``energy/power``'s vector: the step's mean powers at the DC bus."""

    harvested_power_w: float
    actuation_power_w: float
    bus_power_w: float
    """Net: harvested minus spent on motoring."""


class StorageBus(NamedTuple):
    """``storage/bus``'s vector: the bus as the next step's blocks see it."""

    thevenin_voltage_v: float
    thevenin_resistance_ohm: float
    capacitor_voltage_v: float


def dc_output(time_ns: int, values: DcOutput) -> bytes:
    """``linkage/dc_output``."""
    return _VECTORS[DC_OUTPUT.name].render(time_ns, values)


def energy_power(time_ns: int, values: EnergyPower) -> bytes:
    """``energy/power``."""
    return _VECTORS[ENERGY_POWER.name].render(time_ns, values)


def storage_bus(time_ns: int, values: StorageBus) -> bytes:
    """``storage/bus``."""
    return _VECTORS[STORAGE_BUS.name].render(time_ns, values)


def dc_output_of(data: bytes) -> DcOutput:
    """The values of a ``linkage/dc_output`` message."""
    return DcOutput(*cdr.read_vector(data)[2])


def energy_power_of(data: bytes) -> EnergyPower:
    """The values of an ``energy/power`` message."""
    return EnergyPower(*cdr.read_vector(data)[2])


def storage_bus_of(data: bytes) -> StorageBus:
    """The values of a ``storage/bus`` message."""
    return StorageBus(*cdr.read_vector(data)[2])


class StorageState(NamedTuple):
    """What ``storage/state`` reports of the bus over a step (BatteryState's 32-bit floats)."""

    voltage_v: float
    current_a: float
    charge_ah: float
    capacity_ah: float
    percentage: float
    """State of charge, 0 to 1 (NaN without a capacitor)."""
    power_supply_status: int
    power_supply_health: int
    capacitor_voltage_v: float


def storage_state(time_ns: int, state: StorageState) -> bytes:
    """``storage/state``: a BatteryState of the supercapacitor, its voltage as the one cell."""
    return _BATTERY.render(
        time_ns,
        (
            state.voltage_v,
            0.0,
            state.current_a,
            state.charge_ah,
            state.capacity_ah,
            state.capacity_ah,
            state.percentage,
            state.power_supply_status,
            state.power_supply_health,
            BatteryState.POWER_SUPPLY_TECHNOLOGY_UNKNOWN,
            True,
        ),
        (state.capacitor_voltage_v,),
    )


_CARRIED_FLOATS = (
    "voltage_v",
    "current_a",
    "charge_ah",
    "capacity_ah",
    "percentage",
    "capacitor_voltage_v",
)


def carried(state: StorageState) -> StorageState:
    """``state`` as its message carries it: every float rounded to BatteryState's 32 bits, so that
    the values a reader in this process takes are the ones a reader over DDS decodes."""
    floats = _FLOAT32.unpack(_FLOAT32.pack(*(getattr(state, name) for name in _CARRIED_FLOATS)))
    return state._replace(**dict(zip(_CARRIED_FLOATS, floats, strict=True)))


def storage_state_of(data: bytes) -> StorageState:
    """What a ``storage/state`` message carries."""
    fields = cdr.read_battery_state(data)
    return StorageState(
        fields.voltage,
        fields.current,
        fields.charge,
        fields.capacity,
        fields.percentage,
        fields.power_supply_status,
        fields.power_supply_health,
        fields.cell_voltage[0],
    )


def time_ns_of(step: int, rate_hz: float) -> int:
    """Integer nanoseconds of ``t_k``."""
    return round(step * 1.0e9 / rate_hz)


def step_of_bytes(data: bytes, rate_hz: float) -> int:
    """The step of a serialized step message (from the stamp it starts with)."""
    return round(cdr.stamp_ns(data) * rate_hz / 1.0e9)


def stamp(step: int, rate_hz: float) -> Time:
    """``t_k`` as a message time (for the typed ``/diagnostics``)."""
    sec, nanosec = cdr.split_ns(time_ns_of(step, rate_hz))
    return Time(sec=sec, nanosec=nanosec)
