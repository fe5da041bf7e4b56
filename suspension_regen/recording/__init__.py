"""The bag format, a low layer: the rosbag2 (MCAP) record writer (``mcap_writer``) and the bag a
run writes and the tools read (``bag``: writer, reader, run-info, the recorded road).
"""

__all__ = ["bag", "mcap_writer", "road"]
