"""DDS on loopback unless the user chose otherwise; the user's own choice wins."""

import os

from suspension_regen.nodes.environment import (
    FASTDDS_PROFILE,
    apply_ros_environment,
    ros_environment,
)


def test_loopback_and_the_profile_by_default_and_the_users_choice_kept():
    assert FASTDDS_PROFILE.is_file()
    plain = ros_environment({"PATH": "/bin"})
    assert plain["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert plain["FASTRTPS_DEFAULT_PROFILES_FILE"] == str(FASTDDS_PROFILE)
    assert plain["PATH"] == "/bin"
    chosen = ros_environment({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"})
    assert chosen["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"


def test_applied_to_this_process_without_overriding(monkeypatch):
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    monkeypatch.setenv("FASTRTPS_DEFAULT_PROFILES_FILE", "/mine.xml")
    apply_ros_environment()
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] == "/mine.xml"
