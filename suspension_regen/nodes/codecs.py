"""Each step topic's codec: its values, exactly what its message carries, to CDR bytes and back
(``interfaces`` has the layouts) and to a row of numbers and back (a held writer's history).

The values are the types the functions of ``interfaces`` take and give: ``(distance_m,
height_m)`` for the road, ``PlantJoints`` for the plant's state, the specific force for the body's
IMU, a force, a drive's name, the named tuples of the linkage and the bus, ``None`` for
``/clock``, ``(heave, pitch, roll)`` for a full car's body.
"""

from __future__ import annotations

from sensor_msgs.msg import Imu

from suspension_regen.model.kinds import DRIVES, Drive
from suspension_regen.nodes.interfaces import (
    BODY_ACCEL,
    BODY_IMU,
    CLOCK,
    DC_OUTPUT,
    DRIVE_MODE,
    ENERGY_POWER,
    FORCE_COMMAND,
    LINKAGE_FORCE,
    LINKAGE_STATE,
    PLANT_STATE,
    ROAD_PROFILE,
    STORAGE_BUS,
    STORAGE_STATE,
    DcOutput,
    EnergyPower,
    LinkageState,
    PlantJoints,
    StorageBus,
    StorageState,
    Topic,
    body_accel,
    body_accel_of,
    clock,
    dc_output,
    dc_output_of,
    drive_mode,
    drive_of,
    energy_power,
    energy_power_of,
    force_command,
    force_of,
    linkage_force,
    linkage_state,
    linkage_state_of,
    plant_joints_of,
    plant_message,
    road_profile,
    road_profile_of,
    specific_force,
    storage_bus,
    storage_bus_of,
    storage_state,
    storage_state_of,
)
from suspension_regen.nodes.step_message import Codec


def specific_force_of(data: bytes) -> float:
    """``quarter_car/body_imu``'s vertical specific force (x_b'' + g)."""
    from rclpy.serialization import deserialize_message

    return float(deserialize_message(data, Imu).linear_acceleration.z)


def _clock_of(data: bytes) -> None:
    return None


def _one(value: float) -> tuple[float]:
    return (value,)


def _first(numbers: list[float]) -> float:
    return numbers[0]


def _plant_numbers(joints: PlantJoints) -> tuple[float, ...]:
    return (*joints.position, *joints.velocity, *joints.effort)


def _plant_rebuilt(numbers: list[float]) -> PlantJoints:
    return PlantJoints(tuple(numbers[0:4]), tuple(numbers[4:8]), tuple(numbers[8:12]))


def _drive_number(drive: str) -> tuple[float]:
    return (Drive(drive).code,)


def _drive_rebuilt(numbers: list[float]) -> str:
    return str(DRIVES[int(numbers[0])].value)


def _storage_rebuilt(numbers: list[float]) -> StorageState:
    voltage, current, charge, capacity, percentage, status, health, capacitor = numbers
    return StorageState(
        voltage, current, charge, capacity, percentage, int(status), int(health), capacitor
    )


def _no_numbers(values: None) -> tuple[()]:
    return ()


def _no_values(numbers: list[float]) -> None:
    return None


CODECS: dict[str, Codec] = {
    ROAD_PROFILE.name: Codec(lambda t, v: road_profile(t, *v), road_profile_of, 2),
    CLOCK.name: Codec(lambda t, v: clock(t), _clock_of, 0, _no_numbers, _no_values),
    PLANT_STATE.name: Codec(plant_message, plant_joints_of, 12, _plant_numbers, _plant_rebuilt),
    BODY_IMU.name: Codec(specific_force, specific_force_of, 1, _one, _first),
    FORCE_COMMAND.name: Codec(force_command, force_of, 1, _one, _first),
    DRIVE_MODE.name: Codec(drive_mode, drive_of, 1, _drive_number, _drive_rebuilt),
    LINKAGE_STATE.name: Codec(
        linkage_state, linkage_state_of, 6, rebuild=lambda n: LinkageState(*n)
    ),
    LINKAGE_FORCE.name: Codec(linkage_force, force_of, 1, _one, _first),
    DC_OUTPUT.name: Codec(dc_output, dc_output_of, 3, rebuild=lambda n: DcOutput(*n)),
    ENERGY_POWER.name: Codec(energy_power, energy_power_of, 3, rebuild=lambda n: EnergyPower(*n)),
    STORAGE_BUS.name: Codec(storage_bus, storage_bus_of, 3, rebuild=lambda n: StorageBus(*n)),
    STORAGE_STATE.name: Codec(storage_state, storage_state_of, 8, rebuild=_storage_rebuilt),
    BODY_ACCEL.name: Codec(lambda t, v: body_accel(t, *v), body_accel_of, 3),
}
"""Each step topic's codec: its values (what its message carries, in the types its functions
here take and give) to bytes and back."""


def codec_of(topic: Topic) -> Codec:
    """A step topic's codec, a vehicle corner's copy (``/CORNER/TOPIC``) included."""
    codec = CODECS.get(topic.name)
    if codec is None:
        codec = CODECS[topic.name.split("/", 2)[2]]
    return codec
