"""Thin rclpy nodes, one per model block (``BlockNode`` and its five subclasses, their table in
``registry``), the vehicle's nodes, the Foxglove bridge, and what they share: the message
interfaces, the CDR encoding, the ROS environment and executor spinning.

Modules are imported on use: each node's process loads only its own. The graph that launches and
supervises them is ``suspension_regen.graph``.
"""

__all__ = [
    "active_controller",
    "block_node",
    "cdr",
    "codecs",
    "coupled_corners",
    "environment",
    "foxglove_bridge",
    "foxglove_parameters",
    "foxglove_server",
    "full_car",
    "interfaces",
    "ledgers",
    "linkage_generator",
    "node_main",
    "node_parameters",
    "quarter_car",
    "rectifier_supercap",
    "registry",
    "remote_keys",
    "road_profile",
    "shared_bus",
    "spinning",
    "step_message",
    "transport",
]
