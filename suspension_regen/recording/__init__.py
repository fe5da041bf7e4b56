"""Recordings of runs: the rosbag2 (MCAP) writer, and evaluate, replay and recover for bags.

Modules are imported on use; only ``replay`` starts rclpy.
"""

__all__ = ["bag", "evaluate", "mcap_writer", "recover", "replay"]
