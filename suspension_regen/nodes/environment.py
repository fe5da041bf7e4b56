"""The environment every process of the graph runs with, set before rclpy starts: DDS on
loopback unless the user chose otherwise. The launcher, the Foxglove bridge and replay share
it."""

from __future__ import annotations

import os
from pathlib import Path

FASTDDS_PROFILE = Path(__file__).resolve().parent.parent / "data" / "fastdds_profile.xml"
"""Fast DDS participant defaults that let the graph's processes discover each other at once."""
ROS_ENVIRONMENT_DEFAULTS = {
    "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
    "FASTRTPS_DEFAULT_PROFILES_FILE": str(FASTDDS_PROFILE),
}
"""Discovery stays on loopback (Fast DDS then talks over UDP on 127.0.0.1 and shared memory), and
announces itself often enough that no process waits for the others; a user's own choices win.
"""


def ros_environment(base: dict[str, str] | None = None) -> dict[str, str]:
    """The environment every process of the graph runs with: loopback discovery unless the user
    chose otherwise.
    """
    environment = dict(os.environ if base is None else base)
    for key, value in ROS_ENVIRONMENT_DEFAULTS.items():
        environment.setdefault(key, value)
    return environment


def apply_ros_environment() -> None:
    """Set the graph's environment defaults in this process (before rclpy starts)."""
    for key, value in ROS_ENVIRONMENT_DEFAULTS.items():
        os.environ.setdefault(key, value)
