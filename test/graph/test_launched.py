"""What a run started, ended the one way: the launcher's node under its namespace, then on
``stop`` every node destroyed, the bag closed whole and the ROS context shut down, and the servers
beside the graph closed."""

import contextlib

import pytest
import rclpy
from rclpy.exceptions import InvalidHandle

from suspension_regen.graph.launched import Launched
from suspension_regen.recording.bag import BagWriter


class Server:
    """A server beside the graph (as the Foxglove bridge is)."""

    closed = False

    def close(self):
        self.closed = True


def test_stop_ends_everything_the_run_started(tmp_path):
    launched = Launched(rclpy.Context())
    _, monitor_node = launched.begin("/launched_test")
    assert monitor_node.get_fully_qualified_name() == "/launched_test/run_monitor"
    launched.recorder = BagWriter(tmp_path / "bag")
    server = Server()
    launched.beside.enter_context(contextlib.closing(server))
    launched.spin(monitor_node).spin_slice()
    assert not (tmp_path / "bag" / "metadata.yaml").exists()
    launched.stop(faulted=False)
    assert not launched.context.ok()
    with pytest.raises(InvalidHandle):
        monitor_node.get_name()
    assert server.closed
    assert (tmp_path / "bag" / "metadata.yaml").is_file()  # a bag closed whole has its metadata
