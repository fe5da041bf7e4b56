"""Thin rclpy nodes, one per model block, and the launcher that runs them as a graph.

Modules are imported on use: each node's process loads only its own.
"""

__all__ = [
    "active_controller",
    "block_node",
    "interfaces",
    "launcher",
    "linkage_generator",
    "quarter_car",
    "rectifier_supercap",
    "road_profile",
]
