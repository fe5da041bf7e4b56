"""The graph's topics: names, standard message types, QoS, and how each block's values map onto fields.

Names are relative (the graph runs under a namespace, ``/suspension`` by default),
except ``/clock`` and ``/diagnostics``. Every message of step ``k`` is stamped with the
simulation time ``t_k = k / sim.rate_hz``. The road, ``/clock`` and the bus carry one
message per instant ``t_0 .. t_N`` of an ``N``-step run (the bus before each step and
after the last, the road at both ends of every step); every other topic one per step.

Field use (SI units):

=========================  =============================  =================================================
topic                      type                           fields
=========================  =============================  =================================================
``road/profile``           geometry_msgs/PointStamped     x: distance travelled (m), z: road height (m)
``quarter_car/state``      sensor_msgs/JointState         joints body, wheel, suspension, tire: position
                                                          (m: x_b, x_w, x_b - x_w, x_w - x_g), velocity (m/s),
                                                          effort (N: m_b x_b'', m_w x_w'', actuator force
                                                          over the previous step, dynamic tyre load)
``quarter_car/body_imu``   sensor_msgs/Imu                linear_acceleration.z: specific force (REP 145,
                                                          x_b'' + g); no orientation (covariance[0] = -1)
``controller/force_command`` geometry_msgs/WrenchStamped  force.z: commanded force (N, body up)
``controller/drive_mode``  std_msgs/Header                frame_id: inverter drive (off, regenerate, motor)
``linkage/state``          sensor_msgs/JointState         joints disc, rotor: angle (rad), speed (rad/s),
                                                          effort: disc torque, electromagnetic torque (N m)
``linkage/force``          geometry_msgs/WrenchStamped    force.z: linkage force on the suspension (N)
``linkage/dc_output``      geometry_msgs/Vector3Stamped   x: charge (C), y: int I^2 dt (A^2 s), z: DC energy (J)
``energy/power``           geometry_msgs/Vector3Stamped   x: harvested (W), y: spent on motoring (W), z: net (W)
``storage/bus``            geometry_msgs/Vector3Stamped   x: Thevenin voltage (V), y: Thevenin resistance
                                                          (ohm), z: capacitor voltage (V), at t_k
``storage/state``          sensor_msgs/BatteryState       voltage, current (step means), charge and capacity
                                                          (Ah), percentage, status
``/clock``                 rosgraph_msgs/Clock            simulation time
``/diagnostics``           diagnostic_msgs/DiagnosticArray one status per node: state, step, warnings, ledger
=========================  =============================  =================================================
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState, Imu, JointState
from std_msgs.msg import Header

DEFAULT_NAMESPACE = "/suspension"
HISTORY_DEPTH = 1000
"""Samples each writer keeps: a reader that matched late, or lags, gets them (reliable, transient local)."""

STEP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=HISTORY_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
DIAGNOSTICS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


@dataclass(frozen=True)
class Topic:
    """One topic of the graph: name, type, the node that publishes it, the graph's nodes that read it."""

    name: str
    type: type
    publisher: str
    readers: tuple[str, ...] = ()
    per_instant: bool = False
    """One message per instant t_0 .. t_N (N + 1) instead of one per step."""


ROAD_PROFILE = Topic("road/profile", PointStamped, "road_profile", ("quarter_car",), per_instant=True)
CLOCK = Topic("/clock", Clock, "road_profile", (), per_instant=True)
PLANT_STATE = Topic("quarter_car/state", JointState, "quarter_car", ("active_controller", "linkage_generator"))
BODY_IMU = Topic("quarter_car/body_imu", Imu, "quarter_car")
FORCE_COMMAND = Topic("controller/force_command", WrenchStamped, "active_controller", ("linkage_generator",))
DRIVE_MODE = Topic("controller/drive_mode", Header, "active_controller", ("linkage_generator",))
LINKAGE_STATE = Topic("linkage/state", JointState, "linkage_generator")
LINKAGE_FORCE = Topic("linkage/force", WrenchStamped, "linkage_generator", ("quarter_car",))
DC_OUTPUT = Topic("linkage/dc_output", Vector3Stamped, "linkage_generator", ("rectifier_supercap",))
ENERGY_POWER = Topic("energy/power", Vector3Stamped, "linkage_generator")
STORAGE_BUS = Topic("storage/bus", Vector3Stamped, "rectifier_supercap", ("road_profile", "active_controller", "linkage_generator"), per_instant=True)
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
"""Every topic that carries one message per step (or per instant), in the order a step's messages flow."""

CHAIN: tuple[Topic, ...] = (ROAD_PROFILE, PLANT_STATE, DRIVE_MODE, ENERGY_POWER, STORAGE_STATE)
"""Per node, in the order a step passes through them, the last topic it publishes in a step (that the run monitor
always watches); the first one missing names a stalled node, also one stopped halfway through its publications."""

PLANT_JOINTS = ["body", "wheel", "suspension", "tire"]
LINKAGE_JOINTS = ["disc", "rotor"]


def stamp_ns(step: int, rate_hz: float) -> int:
    """Integer nanoseconds of ``t_k``."""
    return round(step * 1.0e9 / rate_hz)


def stamp(step: int, rate_hz: float) -> Time:
    """``t_k`` as a message time."""
    nanoseconds = stamp_ns(step, rate_hz)
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def stamp_of(message: object) -> Time:
    """The simulation time a step message carries (its header's, a bare header's, or the clock's)."""
    header = getattr(message, "header", None)
    if header is not None:
        return header.stamp
    return message.clock if isinstance(message, Clock) else message.stamp


def stamp_ns_serialized(data: bytes) -> int:
    """Nanoseconds of the stamp of a serialized (CDR) message whose first field is its stamp (a header's, or the clock's)."""
    little_endian = data[1] == 1
    sec, nanosec = struct.unpack_from("<iI" if little_endian else ">iI", data, 4)
    return sec * 1_000_000_000 + nanosec


def step_of_serialized(data: bytes, rate_hz: float) -> int:
    """The step of a serialized message whose first field is its stamp."""
    return round(stamp_ns_serialized(data) * rate_hz / 1.0e9)


def step_of(time: Time, rate_hz: float) -> int:
    """The step a stamp belongs to."""
    return round((time.sec * 1_000_000_000 + time.nanosec) * rate_hz / 1.0e9)
