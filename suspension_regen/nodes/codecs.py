"""Each step topic's codec: its values, exactly what its message carries, to CDR bytes and back
(``interfaces`` has the layouts) and to a row of numbers and back (a held writer's history).

The values are the types the functions of ``interfaces`` take and give: ``(distance_m,
height_m)`` for the road, ``PlantJoints`` for the plant's state, the specific force for the body's
IMU, a force, a drive's name, the named tuples of the linkage and the bus, ``None`` for
``/clock``, ``(heave, pitch, roll)`` for a full car's body.
"""

from __future__ import annotations

from typing import Any

from sensor_msgs.msg import Imu

from suspension_regen.model.kinds import CORNERS, DRIVES
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.step_message import Codec


def specific_force_of(data: bytes) -> float:
    """``quarter_car/body_imu``'s vertical specific force (x_b'' + g)."""
    from rclpy.serialization import deserialize_message

    return float(deserialize_message(data, Imu).linear_acceleration.z)


def _nothing(_: Any) -> None:
    """``/clock``'s values: it carries its stamp alone."""
    return None


def _one(value: float) -> tuple[float]:
    return (value,)


def _first(numbers: list[float]) -> float:
    return numbers[0]


def _plant_numbers(joints: ifc.PlantJoints) -> tuple[float, ...]:
    return (*joints.position, *joints.velocity, *joints.effort)


def _plant_rebuilt(numbers: list[float]) -> ifc.PlantJoints:
    return ifc.PlantJoints(tuple(numbers[0:4]), tuple(numbers[4:8]), tuple(numbers[8:12]))


def _corner_numbers(per_corner: tuple[ifc.PlantJoints, ...]) -> tuple[float, ...]:
    return tuple(number for joints in per_corner for number in _plant_numbers(joints))


def _corner_rebuilt(numbers: list[float]) -> tuple[ifc.PlantJoints, ...]:
    return tuple(
        _plant_rebuilt(numbers[start : start + 12]) for start in range(0, len(numbers), 12)
    )


_DRIVE_CODES = {str(drive.value): drive.code for drive in DRIVES}


def _drive_number(drive: str) -> tuple[float]:
    return (_DRIVE_CODES[drive],)


def _drive_rebuilt(numbers: list[float]) -> str:
    return str(DRIVES[int(numbers[0])].value)


def _storage_rebuilt(numbers: list[float]) -> ifc.StorageState:
    voltage, current, charge, capacity, percentage, status, health, capacitor = numbers
    return ifc.StorageState(
        voltage, current, charge, capacity, percentage, int(status), int(health), capacitor
    )


def _no_numbers(values: None) -> tuple[()]:
    return ()


_PLANT_CODEC = Codec(ifc.plant_message, ifc.plant_joints_of, 12, _plant_numbers, _plant_rebuilt)
"""The plant's joints: its state, and the pipelined exchange's prediction, sensitivity and law."""

CODECS: dict[str, Codec] = {
    ifc.ROAD_PROFILE.name: Codec(lambda t, v: ifc.road_profile(t, *v), ifc.road_profile_of, 2),
    ifc.CLOCK.name: Codec(lambda t, v: ifc.clock(t), _nothing, 0, _no_numbers, _nothing),
    **{
        topic.name: _PLANT_CODEC
        for topic in (ifc.PLANT_STATE, *ifc.PIPELINE_TOPICS)
        if topic is not ifc.PLANT_CORNER_SENSITIVITY
    },
    ifc.PLANT_CORNER_SENSITIVITY.name: Codec(
        ifc.corner_sensitivity,
        ifc.corner_sensitivity_of,
        12 * len(CORNERS),
        _corner_numbers,
        _corner_rebuilt,
    ),
    ifc.BODY_IMU.name: Codec(ifc.specific_force, specific_force_of, 1, _one, _first),
    ifc.FORCE_COMMAND.name: Codec(ifc.force_command, ifc.force_of, 1, _one, _first),
    ifc.DRIVE_MODE.name: Codec(ifc.drive_mode, ifc.drive_of, 1, _drive_number, _drive_rebuilt),
    ifc.LINKAGE_STATE.name: Codec(
        ifc.linkage_state, ifc.linkage_state_of, 6, rebuild=lambda n: ifc.LinkageState(*n)
    ),
    ifc.LINKAGE_FORCE.name: Codec(ifc.linkage_force, ifc.force_of, 1, _one, _first),
    ifc.DC_OUTPUT.name: Codec(
        ifc.dc_output, ifc.dc_output_of, 3, rebuild=lambda n: ifc.DcOutput(*n)
    ),
    ifc.ENERGY_POWER.name: Codec(
        ifc.energy_power, ifc.energy_power_of, 3, rebuild=lambda n: ifc.EnergyPower(*n)
    ),
    ifc.STORAGE_BUS.name: Codec(
        ifc.storage_bus, ifc.storage_bus_of, 3, rebuild=lambda n: ifc.StorageBus(*n)
    ),
    ifc.STORAGE_STATE.name: Codec(
        ifc.storage_state, ifc.storage_state_of, 8, rebuild=_storage_rebuilt
    ),
    ifc.BODY_ACCEL.name: Codec(lambda t, v: ifc.body_accel(t, *v), ifc.body_accel_of, 3),
}
"""Each step topic's codec: its values (what its message carries, in the types its functions
here take and give) to bytes and back."""


def codec_of(topic: ifc.Topic) -> Codec:
    """A step topic's codec, a vehicle corner's copy (``/CORNER/TOPIC``) included."""
    codec = CODECS.get(topic.name)
    if codec is None:
        codec = CODECS[topic.name.split("/", 2)[2]]
    return codec
