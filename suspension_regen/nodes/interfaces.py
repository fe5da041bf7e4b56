"""The graph's topics: names, standard message types, QoS, and how each block's values map onto
fields.

Names are relative (the graph runs under a namespace, ``/suspension`` by default),
except ``/clock`` and ``/diagnostics``. Every message of step ``k`` is stamped with the
simulation time ``t_k = k / sim.rate_hz``. The road, ``/clock`` and the bus carry one
message per instant ``t_0 .. t_N`` of an ``N``-step run (the bus before each step and
after the last, the road at both ends of every step); every other topic one per step.

Field use (SI units), topic by topic:

``road/profile`` (geometry_msgs/PointStamped)
    x: distance travelled (m), z: road height (m).
``quarter_car/state`` (sensor_msgs/JointState)
    Joints body, wheel, suspension, tire. Position (m): x_b, x_w, x_b - x_w, x_w - x_g;
    velocity (m/s); effort (N): m_b x_b'', m_w x_w'', the actuator force over the previous
    step, the dynamic tyre load.
``quarter_car/body_imu`` (sensor_msgs/Imu)
    linear_acceleration.z: specific force (REP 145, x_b'' + g); no orientation
    (covariance[0] = -1).
``controller/force_command`` (geometry_msgs/WrenchStamped)
    force.z: commanded force (N, body up).
``controller/drive_mode`` (std_msgs/Header)
    frame_id: inverter drive (off, regenerate, motor).
``linkage/state`` (sensor_msgs/JointState)
    Joints disc, rotor: angle (rad), speed (rad/s); effort: disc torque, electromagnetic
    torque (N m).
``linkage/force`` (geometry_msgs/WrenchStamped)
    force.z: linkage force on the suspension (N).
``linkage/dc_output`` (geometry_msgs/Vector3Stamped)
    x: charge (C), y: int I^2 dt (A^2 s), z: DC energy (J).
``energy/power`` (geometry_msgs/Vector3Stamped)
    x: harvested (W), y: spent on motoring (W), z: net (W).
``storage/bus`` (geometry_msgs/Vector3Stamped)
    x: Thevenin voltage (V), y: Thevenin resistance (ohm), z: capacitor voltage (V), at t_k.
``storage/state`` (sensor_msgs/BatteryState)
    voltage, current (step means), charge and capacity (Ah), percentage, status.
``/clock`` (rosgraph_msgs/Clock)
    simulation time.
``/diagnostics`` (diagnostic_msgs/DiagnosticArray)
    one status per node: state, step, warnings, ledger.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, NamedTuple

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState, Imu, JointState
from std_msgs.msg import Header

from suspension_regen.model.quarter_car import QuarterCarState

DEFAULT_NAMESPACE = "/suspension"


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


ROAD_PROFILE = Topic(
    "road/profile", PointStamped, "road_profile", ("quarter_car",), per_instant=True
)
CLOCK = Topic("/clock", Clock, "road_profile", (), per_instant=True)
PLANT_STATE = Topic(
    "quarter_car/state", JointState, "quarter_car", ("active_controller", "linkage_generator")
)
BODY_IMU = Topic("quarter_car/body_imu", Imu, "quarter_car")
FORCE_COMMAND = Topic(
    "controller/force_command", WrenchStamped, "active_controller", ("linkage_generator",)
)
DRIVE_MODE = Topic("controller/drive_mode", Header, "active_controller", ("linkage_generator",))
LINKAGE_STATE = Topic("linkage/state", JointState, "linkage_generator")
LINKAGE_FORCE = Topic("linkage/force", WrenchStamped, "linkage_generator", ("quarter_car",))
DC_OUTPUT = Topic("linkage/dc_output", Vector3Stamped, "linkage_generator", ("rectifier_supercap",))
ENERGY_POWER = Topic("energy/power", Vector3Stamped, "linkage_generator")
STORAGE_BUS = Topic(
    "storage/bus",
    Vector3Stamped,
    "rectifier_supercap",
    ("road_profile", "active_controller", "linkage_generator"),
    per_instant=True,
)
STORAGE_STATE = Topic("storage/state", BatteryState, "rectifier_supercap")
DIAGNOSTICS = Topic("/diagnostics", DiagnosticArray, "")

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

# Message layouts: each is written and read here only. -------------------------------------------

PLANT_JOINTS = ["body", "wheel", "suspension", "tire"]
LINKAGE_JOINTS = ["disc", "rotor"]


def put_plant_state(
    message: JointState,
    state: QuarterCarState,
    road_rate_mps: float,
    body_mass_kg: float,
    wheel_mass_kg: float,
    actuator_force_n: float,
) -> None:
    """Fill ``quarter_car/state``: positions, rates and forces of the body, wheel, suspension and
    tyre joints (``PLANT_JOINTS``).
    """
    message.position = [
        state.body_position_m,
        state.wheel_position_m,
        state.suspension_travel_m,
        state.tire_deflection_m,
    ]
    message.velocity = [
        state.body_velocity_mps,
        state.wheel_velocity_mps,
        state.body_velocity_mps - state.wheel_velocity_mps,
        state.wheel_velocity_mps - road_rate_mps,
    ]
    message.effort = [
        body_mass_kg * state.body_accel_mps2,
        wheel_mass_kg * state.wheel_accel_mps2,
        actuator_force_n,
        state.dynamic_tire_load_n,
    ]


def plant_state_of(message: Any, body_mass_kg: float, wheel_mass_kg: float) -> QuarterCarState:
    """The plant state a ``quarter_car/state`` message reports."""
    position, velocity, effort = message.position, message.velocity, message.effort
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


class LinkageState(NamedTuple):
    """What ``linkage/state`` carries, joint by joint (``LINKAGE_JOINTS``)."""

    disc_angle_rad: float
    rotor_angle_rad: float
    disc_speed_rad_s: float
    rotor_speed_rad_s: float
    disc_torque_n_m: float
    electromagnetic_torque_n_m: float


def put_linkage_state(message: JointState, state: LinkageState) -> None:
    """Fill ``linkage/state``."""
    message.position = [state.disc_angle_rad, state.rotor_angle_rad]
    message.velocity = [state.disc_speed_rad_s, state.rotor_speed_rad_s]
    message.effort = [state.disc_torque_n_m, state.electromagnetic_torque_n_m]


def linkage_state_of(message: Any) -> LinkageState:
    """The values a ``linkage/state`` message carries."""
    position, velocity, effort = message.position, message.velocity, message.effort
    return LinkageState(position[0], position[1], velocity[0], velocity[1], effort[0], effort[1])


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


Vector3Layout = DcOutput | EnergyPower | StorageBus


def put_vector(message: Vector3Stamped, values: Vector3Layout) -> None:
    """Fill a Vector3Stamped with one of the layouts above, in field order x, y, z."""
    vector = message.vector
    vector.x, vector.y, vector.z = values


def dc_output_of(message: Any) -> DcOutput:
    """The values of a ``linkage/dc_output`` message."""
    vector = message.vector
    return DcOutput(vector.x, vector.y, vector.z)


def energy_power_of(message: Any) -> EnergyPower:
    """The values of an ``energy/power`` message."""
    vector = message.vector
    return EnergyPower(vector.x, vector.y, vector.z)


def storage_bus_of(message: Any) -> StorageBus:
    """The values of a ``storage/bus`` message."""
    vector = message.vector
    return StorageBus(vector.x, vector.y, vector.z)


def stamp_ns(step: int, rate_hz: float) -> int:
    """Integer nanoseconds of ``t_k``."""
    return round(step * 1.0e9 / rate_hz)


def stamp(step: int, rate_hz: float) -> Time:
    """``t_k`` as a message time."""
    nanoseconds = stamp_ns(step, rate_hz)
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def stamp_of(message: Any) -> Time:
    """The simulation time a step message carries (its header's, a bare header's, or the
    clock's).
    """
    header = getattr(message, "header", None)
    if header is not None:
        return header.stamp
    return message.clock if isinstance(message, Clock) else message.stamp


def stamp_ns_serialized(data: bytes) -> int:
    """Nanoseconds of the stamp of a serialized (CDR) message whose first field is its stamp (a
    header's, or the clock's).
    """
    little_endian = data[1] == 1
    sec, nanosec = struct.unpack_from("<iI" if little_endian else ">iI", data, 4)
    return sec * 1_000_000_000 + nanosec


def step_of_serialized(data: bytes, rate_hz: float) -> int:
    """The step of a serialized message whose first field is its stamp."""
    return round(stamp_ns_serialized(data) * rate_hz / 1.0e9)


def step_of(time: Time, rate_hz: float) -> int:
    """The step a stamp belongs to."""
    return round((time.sec * 1_000_000_000 + time.nanosec) * rate_hz / 1.0e9)
