"""Thin rclpy nodes, one per model block, and the launcher that runs them as a graph.

Modules are imported on use: each node's process loads only its own.
"""

__all__ = [
    "active_controller",
    "bag",
    "block_node",
    "evaluate",
    "interfaces",
    "launcher",
    "linkage_generator",
    "mcap_writer",
    "quarter_car",
    "recover",
    "rectifier_supercap",
    "replay",
    "road_profile",
]
