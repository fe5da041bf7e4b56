"""The package's own CDR against rclpy's serializer, for random values of every step message type.

rclpy leaves alignment padding uninitialised and may append the padding an empty ``double``
sequence's elements would need, so the comparison is on every byte that carries data: the same
bytes where either writes a value, a length or a count, and rclpy reading ours back to the message
it would have written itself.
"""

import struct

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState, Imu, JointState
from std_msgs.msg import Header

from suspension_regen.nodes import cdr

doubles = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(
    [0.0, -0.0, 5e-324, -5e-324, 1.7976931348623157e308, -1.7976931348623157e308]
)
singles = st.floats(width=32, allow_nan=True, allow_infinity=True) | st.sampled_from([-0.0, 1e-45])
texts = st.text(alphabet=st.characters(exclude_characters="\x00", exclude_categories=["Cs"]))
stamps = st.tuples(st.integers(-(2**31), 2**31 - 1), st.integers(0, 999_999_999))
short_lists = st.lists(doubles, max_size=5)


def time_ns(stamp):
    return stamp[0] * 1_000_000_000 + stamp[1]


def assert_same_data(ours, message):
    """``ours`` carries the message rclpy serializes, byte for byte where either writes data."""
    data = ours.bytes()
    theirs = serialize_message(message)
    assert len(theirs) >= len(data)
    padding = set(ours.padding)
    differing = [i for i in range(len(data)) if data[i] != theirs[i] and i not in padding]
    assert differing == [], (data.hex(), theirs.hex())
    assert all(data[i] == 0 for i in padding)
    again = serialize_message(deserialize_message(data, type(message)))
    assert [i for i in range(len(data)) if data[i] != again[i] and i not in padding] == []


def typed_header(stamp, frame_id):
    return Header(stamp=Time(sec=stamp[0], nanosec=stamp[1]), frame_id=frame_id)


def bits(values):
    """Doubles as their bit patterns (so NaN equals NaN and -0.0 differs from 0.0)."""
    return [struct.pack("<d", v) for v in values]


@settings(max_examples=150, deadline=None)
@given(stamps, texts)
def test_header_and_clock(stamp, frame_id):
    assert_same_data(cdr.header(time_ns(stamp), frame_id), typed_header(stamp, frame_id))
    assert cdr.read_header(cdr.header(time_ns(stamp), frame_id).bytes()) == (
        time_ns(stamp),
        frame_id,
    )
    clock = Clock(clock=Time(sec=stamp[0], nanosec=stamp[1]))
    assert_same_data(cdr.clock(time_ns(stamp)), clock)
    assert cdr.stamp_ns(serialize_message(clock)) == time_ns(stamp)


@settings(max_examples=150, deadline=None)
@given(stamps, texts, doubles, doubles, doubles)
def test_point_and_vector(stamp, frame_id, x, y, z):
    point = PointStamped(header=typed_header(stamp, frame_id))
    point.point.x, point.point.y, point.point.z = x, y, z
    ours = cdr.point_stamped(time_ns(stamp), frame_id, x, y, z)
    assert_same_data(ours, point)
    vector = Vector3Stamped(header=typed_header(stamp, frame_id))
    vector.vector.x, vector.vector.y, vector.vector.z = x, y, z
    assert_same_data(cdr.vector3_stamped(time_ns(stamp), frame_id, x, y, z), vector)
    read_stamp, read_frame, values = cdr.read_vector(serialize_message(vector))
    assert (read_stamp, read_frame) == (time_ns(stamp), frame_id)
    assert bits(values) == bits((x, y, z))
    assert cdr.stamp_ns(ours.bytes()) == time_ns(stamp)


@settings(max_examples=150, deadline=None)
@given(stamps, texts, st.lists(doubles, min_size=6, max_size=6))
def test_wrench(stamp, frame_id, values):
    wrench = WrenchStamped(header=typed_header(stamp, frame_id))
    force, torque = wrench.wrench.force, wrench.wrench.torque
    force.x, force.y, force.z, torque.x, torque.y, torque.z = values
    assert_same_data(cdr.wrench_stamped(time_ns(stamp), frame_id, values[:3], values[3:]), wrench)
    assert bits(cdr.read_wrench(serialize_message(wrench))[2]) == bits(values)


@settings(max_examples=150, deadline=None)
@given(stamps, texts, st.lists(texts, max_size=4), short_lists, short_lists, short_lists)
def test_joint_state(stamp, frame_id, names, position, velocity, effort):
    message = JointState(
        header=typed_header(stamp, frame_id),
        name=names,
        position=position,
        velocity=velocity,
        effort=effort,
    )
    fields = cdr.JointStateFields(time_ns(stamp), frame_id, names, position, velocity, effort)
    assert_same_data(cdr.joint_state(fields), message)
    read = cdr.read_joint_state(serialize_message(message))
    assert read[:3] == fields[:3]
    assert [bits(v) for v in read[3:]] == [bits(v) for v in fields[3:]]


@settings(max_examples=100, deadline=None)
@given(stamps, texts, st.lists(doubles, min_size=37, max_size=37))
def test_imu(stamp, frame_id, values):
    message = Imu(header=typed_header(stamp, frame_id))
    o = message.orientation
    o.x, o.y, o.z, o.w = values[0:4]
    message.orientation_covariance = values[4:13]
    a = message.angular_velocity
    a.x, a.y, a.z = values[13:16]
    message.angular_velocity_covariance = values[16:25]
    linear = message.linear_acceleration
    linear.x, linear.y, linear.z = values[25:28]
    message.linear_acceleration_covariance = values[28:37]
    fields = cdr.ImuFields(
        time_ns(stamp),
        frame_id,
        tuple(values[0:4]),
        tuple(values[4:13]),
        tuple(values[13:16]),
        tuple(values[16:25]),
        tuple(values[25:28]),
        tuple(values[28:37]),
    )
    assert_same_data(cdr.imu(fields), message)


@settings(max_examples=150, deadline=None)
@given(
    stamps,
    texts,
    st.lists(singles, min_size=7, max_size=7),
    st.lists(st.integers(0, 255), min_size=3, max_size=3),
    st.booleans(),
    st.lists(singles, max_size=4),
    st.lists(singles, max_size=4),
    texts,
    texts,
)
def test_battery_state(stamp, frame_id, floats, codes, present, cells, temps, location, serial):
    message = BatteryState(header=typed_header(stamp, frame_id))
    (
        message.voltage,
        message.temperature,
        message.current,
        message.charge,
        message.capacity,
        message.design_capacity,
        message.percentage,
    ) = floats
    (
        message.power_supply_status,
        message.power_supply_health,
        message.power_supply_technology,
    ) = codes
    message.present = present
    message.cell_voltage, message.cell_temperature = cells, temps
    message.location, message.serial_number = location, serial
    fields = cdr.BatteryStateFields._make(
        [time_ns(stamp), frame_id, *floats, *codes, present, cells, temps, location, serial]
    )
    assert_same_data(cdr.battery_state(fields), message)
    read = cdr.read_battery_state(serialize_message(message))
    packed = struct.Struct("<7f")
    assert packed.pack(*read[2:9]) == packed.pack(*floats)
    assert read[9:13] == (*codes, present)
    single = struct.Struct("<f")
    for got, wanted in ((read.cell_voltage, cells), (read.cell_temperature, temps)):
        assert [single.pack(v) for v in got] == [single.pack(v) for v in wanted]
    assert (read.location, read.serial_number, read.frame_id) == (location, serial, frame_id)


@settings(max_examples=100, deadline=None)
@given(stamps, st.lists(doubles, min_size=12, max_size=12), stamps, texts)
def test_a_template_renders_what_the_encoder_writes(stamp, values, first, frame_id):
    """A template keeps the shape (names, counts) and repacks the stamp and the numbers."""
    names = ["body", "wheel", "suspension", "tire"]
    shape = cdr.JointStateFields(time_ns(first), frame_id, names, [0.0] * 4, [0.0] * 4, [0.0] * 4)
    template = cdr.Template(cdr.joint_state(shape))
    fields = cdr.JointStateFields(
        time_ns(stamp), frame_id, names, values[0:4], values[4:8], values[8:12]
    )
    assert template.render(time_ns(stamp), values[0:4], values[4:8], values[8:12]) == (
        cdr.joint_state(fields).bytes()
    )
