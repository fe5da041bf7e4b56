"""ROS 2 launch file for users with a full ROS install: the five block nodes under one namespace.

    ros2 launch suspension_regen suspension.launch.py [params_file:=FILE] [namespace:=/suspension]
    [realtime:=false]

The nodes start stepping on their own (``autostart``) once the bus reports. Without a
full ROS install, ``suspension-regen run`` does the same and also waits for every node,
watches for faults and prints the run's metrics.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

NODES = (
    "road_profile",
    "quarter_car",
    "linkage_generator",
    "rectifier_supercap",
    "active_controller",
)


def generate_launch_description() -> LaunchDescription:
    """Declare the arguments and the five nodes."""
    default_params = os.path.join(
        get_package_share_directory("suspension_regen"), "config", "default.yaml"
    )
    params_file = LaunchConfiguration("params_file")
    namespace = LaunchConfiguration("namespace")
    realtime = LaunchConfiguration("realtime")
    arguments = [
        DeclareLaunchArgument(
            "params_file", default_value=default_params, description="ROS 2 params file of the run"
        ),
        DeclareLaunchArgument(
            "namespace",
            default_value="/suspension",
            description="namespace of the corner's nodes and topics",
        ),
        DeclareLaunchArgument(
            "realtime", default_value="false", description="pace the graph to the wall clock"
        ),
    ]
    nodes = [
        Node(
            package="suspension_regen",
            executable=name,
            name=name,
            namespace=namespace,
            parameters=[params_file] + ([{"realtime": realtime}] if name == "road_profile" else []),
            additional_env={
                "ROS_AUTOMATIC_DISCOVERY_RANGE": os.environ.get(
                    "ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST"
                )
            },
            output="screen",
        )
        for name in NODES
    ]
    return LaunchDescription(arguments + nodes)
