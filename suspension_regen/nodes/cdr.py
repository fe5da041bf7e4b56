"""CDR (XCDR1, little endian) of the graph's step messages, written and read here without rclpy.

rclpy's typed path converts every message between Python and C and (de)serializes it: 20-40 us a
delivery on this machine, most of a lockstep step. The graph's messages are small, their layouts
fixed apart from their strings and sequence lengths, so a node writes their bytes itself
(``Publisher.publish(bytes)`` publishes them as they are) and reads the fields it needs from the
bytes a ``raw=True`` subscription hands it.

The encoding is the one ``rclpy.serialization.serialize_message`` produces: a 4-byte
encapsulation header (``00 01 00 00``), then each field in declaration order, aligned to its own
size relative to the end of that header; strings as a ``uint32`` length that counts the closing
NUL, the UTF-8 bytes and the NUL; sequences as a ``uint32`` count and the elements. Padding bytes
here are zero; rclpy leaves its padding uninitialised and sizes an empty ``double`` sequence with
the alignment its elements would need, so the two agree on every byte that carries data (a
property test checks this, and that rclpy reads these bytes back to equal messages).

The readers remember their last few answers: in one process, the same bytes reach several
readers (the controller, the linkage-generator and the monitor all read the plant's state).

Every step message starts with its stamp (a header's, or the clock's), right after the
encapsulation header: :func:`stamp_ns` reads it from any of them.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from functools import lru_cache
from typing import NamedTuple

__all__ = [
    "BatteryStateFields",
    "Encoder",
    "ImuFields",
    "JointStateFields",
    "MessageReader",
    "Template",
    "battery_state",
    "clock",
    "header",
    "imu",
    "joint_state",
    "point_stamped",
    "stamp_ns",
    "vector3_stamped",
    "wrench_stamped",
]

ENCAPSULATION = b"\x00\x01\x00\x00"
"""CDR, little endian, no options."""
_STAMP = struct.Struct("<iI")
_U32 = struct.Struct("<I")
NANOSECONDS_PER_SECOND = 1_000_000_000
Number = float | int | bool


def split_ns(nanoseconds: int) -> tuple[int, int]:
    """``builtin_interfaces/Time`` fields ``(sec, nanosec)`` of a time in integer nanoseconds."""
    return nanoseconds // NANOSECONDS_PER_SECOND, nanoseconds % NANOSECONDS_PER_SECOND


def stamp_ns(data: bytes) -> int:
    """Nanoseconds of the stamp a serialized step message starts with."""
    sec, nanosec = _STAMP.unpack_from(data, 4)
    return sec * NANOSECONDS_PER_SECOND + nanosec


class Encoder:
    """Appends CDR fields to a buffer that starts with the encapsulation header.

    ``padding`` lists the offsets of the bytes written only to align the next field; ``slots`` the
    offset and layout of every group of values (not of string lengths and sequence counts), so
    that a :class:`Template` can repack the values of a message whose shape stays the same.
    """

    __slots__ = ("buffer", "padding", "slots")

    def __init__(self) -> None:
        self.buffer = bytearray(ENCAPSULATION)
        self.padding: list[int] = []
        self.slots: list[tuple[int, struct.Struct]] = []

    def align(self, size: int) -> None:
        """Pad to a multiple of ``size`` from the end of the encapsulation header."""
        gap = -(len(self.buffer) - len(ENCAPSULATION)) % size
        if gap:
            self.padding.extend(range(len(self.buffer), len(self.buffer) + gap))
            self.buffer.extend(bytes(gap))

    def _append(self, layout: struct.Struct, size: int, values: Sequence[Number]) -> int:
        self.align(size)
        offset = len(self.buffer)
        self.buffer.extend(layout.pack(*values))
        return offset

    def pack(self, layout: struct.Struct, size: int, *values: Number) -> None:
        """Append a group of values packed by ``layout``, whose fields are all ``size`` bytes."""
        self.slots.append((self._append(layout, size, values), layout))

    def count(self, value: int) -> None:
        """A string's length or a sequence's count: part of the message's shape."""
        self._append(_U32, 4, (value,))

    def string(self, text: str) -> None:
        encoded = text.encode()
        self.count(len(encoded) + 1)
        self.buffer.extend(encoded)
        self.buffer.append(0)

    def strings(self, texts: Sequence[str]) -> None:
        self.count(len(texts))
        for text in texts:
            self.string(text)

    def doubles(self, values: Sequence[float]) -> None:
        self.count(len(values))
        if values:
            self.pack(struct.Struct(f"<{len(values)}d"), 8, *values)

    def floats(self, values: Sequence[float]) -> None:
        self.count(len(values))
        if values:
            self.pack(struct.Struct(f"<{len(values)}f"), 4, *values)

    def header(self, time_ns: int, frame_id: str) -> None:
        self.pack(_STAMP, 4, *split_ns(time_ns))
        self.string(frame_id)

    def bytes(self) -> bytes:
        return bytes(self.buffer)


class Template:
    """A message of fixed shape (its strings and sequence lengths), made anew from its values.

    ``render(time_ns, *groups)``: the stamp, then one tuple of values per further group of the
    encoder it was made from, in order; the bytes equal that encoder's for the same values.
    """

    __slots__ = ("_base", "_slots")

    def __init__(self, encoder: Encoder) -> None:
        if not encoder.slots or encoder.slots[0] != (len(ENCAPSULATION), _STAMP):
            raise ValueError("a step message template starts with its stamp")
        self._base = bytes(encoder.buffer)
        self._slots = encoder.slots[1:]

    def render(self, time_ns: int, *groups: Sequence[Number]) -> bytes:
        buffer = bytearray(self._base)
        _STAMP.pack_into(buffer, 4, *split_ns(time_ns))
        for (offset, layout), values in zip(self._slots, groups, strict=True):
            layout.pack_into(buffer, offset, *values)
        return bytes(buffer)


class MessageReader:
    """Reads CDR fields in order from serialized bytes (the inverse of :class:`Encoder`)."""

    __slots__ = ("data", "offset")

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.offset = len(ENCAPSULATION)

    def _align(self, size: int) -> None:
        self.offset += -(self.offset - len(ENCAPSULATION)) % size

    def unpack(self, layout: struct.Struct, size: int) -> tuple[Number, ...]:
        self._align(size)
        values = layout.unpack_from(self.data, self.offset)
        self.offset += layout.size
        return values

    def u32(self) -> int:
        return int(self.unpack(_U32, 4)[0])

    def string(self) -> str:
        length = self.u32()
        start = self.offset
        self.offset += length
        return self.data[start : start + length - 1].decode()

    def strings(self) -> list[str]:
        return [self.string() for _ in range(self.u32())]

    def doubles(self) -> list[float]:
        count = self.u32()
        return [float(v) for v in self.unpack(struct.Struct(f"<{count}d"), 8)] if count else []

    def floats(self) -> list[float]:
        count = self.u32()
        return [float(v) for v in self.unpack(struct.Struct(f"<{count}f"), 4)] if count else []

    def header(self) -> tuple[int, str]:
        sec, nanosec = self.unpack(_STAMP, 4)
        return int(sec) * NANOSECONDS_PER_SECOND + int(nanosec), self.string()


_VECTOR = struct.Struct("<3d")
_WRENCH = struct.Struct("<6d")
_QUATERNION = struct.Struct("<4d")
_COVARIANCE = struct.Struct("<9d")
_BATTERY = struct.Struct("<7f3B?")


def header(time_ns: int, frame_id: str) -> Encoder:
    """``std_msgs/Header``."""
    encoder = Encoder()
    encoder.header(time_ns, frame_id)
    return encoder


def clock(time_ns: int) -> Encoder:
    """``rosgraph_msgs/Clock``."""
    encoder = Encoder()
    encoder.pack(_STAMP, 4, *split_ns(time_ns))
    return encoder


def point_stamped(time_ns: int, frame_id: str, x: float, y: float, z: float) -> Encoder:
    """``geometry_msgs/PointStamped``."""
    encoder = header(time_ns, frame_id)
    encoder.pack(_VECTOR, 8, x, y, z)
    return encoder


def vector3_stamped(time_ns: int, frame_id: str, x: float, y: float, z: float) -> Encoder:
    """``geometry_msgs/Vector3Stamped`` (its layout is PointStamped's)."""
    return point_stamped(time_ns, frame_id, x, y, z)


def wrench_stamped(
    time_ns: int, frame_id: str, force: Sequence[float], torque: Sequence[float]
) -> Encoder:
    """``geometry_msgs/WrenchStamped``."""
    encoder = header(time_ns, frame_id)
    encoder.pack(_WRENCH, 8, *force, *torque)
    return encoder


class JointStateFields(NamedTuple):
    """The fields of a ``sensor_msgs/JointState``."""

    time_ns: int
    frame_id: str
    name: list[str]
    position: list[float]
    velocity: list[float]
    effort: list[float]


def joint_state(fields: JointStateFields) -> Encoder:
    """``sensor_msgs/JointState``."""
    encoder = header(fields.time_ns, fields.frame_id)
    encoder.strings(fields.name)
    encoder.doubles(fields.position)
    encoder.doubles(fields.velocity)
    encoder.doubles(fields.effort)
    return encoder


def _after_string(data: bytes, offset: int) -> int:
    """The offset just past the string whose length field is at ``offset``."""
    return offset + 4 + int(_U32.unpack_from(data, offset)[0])


def _aligned(offset: int, size: int) -> int:
    return offset + (-(offset - 4) % size)


def _read_doubles(data: bytes, offset: int) -> tuple[list[float], int]:
    """A ``sequence<double>`` whose count is at ``offset`` (4-aligned), and the offset past it."""
    (count,) = _U32.unpack_from(data, offset)
    offset += 4
    if not count:
        return [], offset
    offset = _aligned(offset, 8)
    return list(struct.unpack_from(f"<{count}d", data, offset)), offset + 8 * count


@lru_cache(maxsize=16)
def read_joint_state(data: bytes) -> JointStateFields:
    """The fields of a serialized ``sensor_msgs/JointState`` (the step's hot path: inlined)."""
    sec, nanosec = _STAMP.unpack_from(data, 4)
    end = _after_string(data, 12)
    frame_id = data[16 : end - 1].decode()
    offset = _aligned(end, 4)
    (count,) = _U32.unpack_from(data, offset)
    offset += 4
    names = []
    for _ in range(count):
        offset = _aligned(offset, 4)
        end = _after_string(data, offset)
        names.append(data[offset + 4 : end - 1].decode())
        offset = end
    position, offset = _read_doubles(data, _aligned(offset, 4))
    velocity, offset = _read_doubles(data, _aligned(offset, 4))
    effort, _ = _read_doubles(data, _aligned(offset, 4))
    time_ns = sec * NANOSECONDS_PER_SECOND + nanosec
    return JointStateFields(time_ns, frame_id, names, position, velocity, effort)


class ImuFields(NamedTuple):
    """The fields of a ``sensor_msgs/Imu``."""

    time_ns: int
    frame_id: str
    orientation: tuple[float, float, float, float]
    orientation_covariance: tuple[float, ...]
    angular_velocity: tuple[float, float, float]
    angular_velocity_covariance: tuple[float, ...]
    linear_acceleration: tuple[float, float, float]
    linear_acceleration_covariance: tuple[float, ...]


def imu(fields: ImuFields) -> Encoder:
    """``sensor_msgs/Imu``."""
    encoder = header(fields.time_ns, fields.frame_id)
    encoder.pack(_QUATERNION, 8, *fields.orientation)
    encoder.pack(_COVARIANCE, 8, *fields.orientation_covariance)
    encoder.pack(_VECTOR, 8, *fields.angular_velocity)
    encoder.pack(_COVARIANCE, 8, *fields.angular_velocity_covariance)
    encoder.pack(_VECTOR, 8, *fields.linear_acceleration)
    encoder.pack(_COVARIANCE, 8, *fields.linear_acceleration_covariance)
    return encoder


class BatteryStateFields(NamedTuple):
    """The fields of a ``sensor_msgs/BatteryState``."""

    time_ns: int
    frame_id: str
    voltage: float
    temperature: float
    current: float
    charge: float
    capacity: float
    design_capacity: float
    percentage: float
    power_supply_status: int
    power_supply_health: int
    power_supply_technology: int
    present: bool
    cell_voltage: list[float]
    cell_temperature: list[float]
    location: str
    serial_number: str


def battery_state(fields: BatteryStateFields) -> Encoder:
    """``sensor_msgs/BatteryState`` (its ``float`` fields are 32-bit)."""
    encoder = header(fields.time_ns, fields.frame_id)
    encoder.pack(_BATTERY, 4, *fields[2:13])
    encoder.floats(fields.cell_voltage)
    encoder.floats(fields.cell_temperature)
    encoder.string(fields.location)
    encoder.string(fields.serial_number)
    return encoder


@lru_cache(maxsize=16)
def read_battery_state(data: bytes) -> BatteryStateFields:
    """The fields of a serialized ``sensor_msgs/BatteryState``."""
    reader = MessageReader(data)
    time_ns, frame_id = reader.header()
    values = reader.unpack(_BATTERY, 4)
    voltage, temperature, current, charge, capacity, design, percentage = map(float, values[:7])
    status, health, technology = map(int, values[7:10])
    return BatteryStateFields(
        time_ns,
        frame_id,
        voltage,
        temperature,
        current,
        charge,
        capacity,
        design,
        percentage,
        status,
        health,
        technology,
        bool(values[10]),
        reader.floats(),
        reader.floats(),
        reader.string(),
        reader.string(),
    )


@lru_cache(maxsize=16)
def read_vector(data: bytes) -> tuple[int, str, tuple[float, float, float]]:
    """Stamp, frame and the three doubles after the header of a PointStamped or Vector3Stamped."""
    end = _after_string(data, 12)
    x, y, z = _VECTOR.unpack_from(data, _aligned(end, 8))
    return stamp_ns(data), data[16 : end - 1].decode(), (x, y, z)


@lru_cache(maxsize=16)
def read_wrench(data: bytes) -> tuple[int, str, tuple[float, ...]]:
    """Stamp, frame and force then torque of a WrenchStamped."""
    end = _after_string(data, 12)
    return stamp_ns(data), data[16 : end - 1].decode(), _WRENCH.unpack_from(data, _aligned(end, 8))


@lru_cache(maxsize=16)
def read_header(data: bytes) -> tuple[int, str]:
    """Stamp and frame of a ``std_msgs/Header``."""
    return MessageReader(data).header()


UNKNOWN_COVARIANCE = (-1.0,) + (0.0,) * 8
"""A covariance whose first element is -1: the quantity is not reported (REP 145)."""
ZERO_COVARIANCE = (0.0,) * 9
NO_ORIENTATION = (0.0, 0.0, 0.0, 1.0)
