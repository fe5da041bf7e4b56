"""Thin rclpy nodes, one per model block, and the launcher that runs them as a graph."""
