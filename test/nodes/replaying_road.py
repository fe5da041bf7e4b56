"""An outside road: it replays the road of a recording, in the loop of a graph run with
``--external road_profile`` (``test_outside_node.py``). Plain rclpy, standard messages and
``mcap``: it imports nothing of suspension_regen (its ``main`` and QoS are the example
controller's).

    python replaying_road.py --ros-args -p bag:=BAG_DIRECTORY

The road's part of the stepping contract (docs/outside_nodes.md): it offers
``road_profile/start`` and publishes nothing before the graph calls it; then it publishes
``road/profile`` and ``/clock`` at t_0, and at t_(k+1) once the bus of t_k has come (a road
one step ahead of the car, within the contract's eight).
"""

from __future__ import annotations

from pathlib import Path

from example_module import example
from geometry_msgs.msg import PointStamped, Vector3Stamped
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

STEP_QOS = example.STEP_QOS


def recorded_road(bag: Path) -> list[PointStamped]:
    """The bag's ``road/profile`` messages, in time order, as messages to publish again."""
    (file,) = bag.glob("*.mcap")
    road = []
    with open(file, "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        for _, channel, _, decoded in reader.iter_decoded_messages(log_time_order=True):
            if channel.topic.endswith("/road/profile"):
                sample = PointStamped()
                sample.header.stamp.sec = decoded.header.stamp.sec
                sample.header.stamp.nanosec = decoded.header.stamp.nanosec
                sample.header.frame_id = decoded.header.frame_id
                sample.point.x, sample.point.z = decoded.point.x, decoded.point.z
                road.append(sample)
    return road


class ReplayingRoad(Node):
    def __init__(self) -> None:
        super().__init__("replaying_road")
        namespace = self.declare_parameter("graph_namespace", "/suspension").value
        self.road = recorded_road(Path(self.declare_parameter("bag", "").value))
        self.sent = 0
        self.buses: set[tuple[int, int]] = set()
        self.road_pub = self.create_publisher(PointStamped, f"{namespace}/road/profile", STEP_QOS)
        self.clock_pub = self.create_publisher(Clock, "/clock", STEP_QOS)
        self.create_service(Trigger, f"{namespace}/road_profile/start", self.on_start)
        self.create_subscription(Vector3Stamped, f"{namespace}/storage/bus", self.on_bus, STEP_QOS)

    def on_start(self, _request, response):
        if self.sent == 0:
            self.send()
            self.follow()
        response.success, response.message = True, "started"
        return response

    def on_bus(self, bus: Vector3Stamped) -> None:
        self.buses.add((bus.header.stamp.sec, bus.header.stamp.nanosec))
        self.follow()

    def follow(self) -> None:
        """Publish the next sample for every bus that has come for the last one sent (the bus of
        t_0 comes before the start)."""
        while 0 < self.sent < len(self.road):
            stamp = self.road[self.sent - 1].header.stamp
            if (stamp.sec, stamp.nanosec) not in self.buses:
                return
            self.buses.discard((stamp.sec, stamp.nanosec))
            self.send()

    def send(self) -> None:
        if self.sent < len(self.road):
            sample = self.road[self.sent]
            self.road_pub.publish(sample)
            self.clock_pub.publish(Clock(clock=sample.header.stamp))
            self.sent += 1


if __name__ == "__main__":
    example.main(ReplayingRoad)
