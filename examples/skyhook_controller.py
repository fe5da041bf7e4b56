"""A skyhook suspension controller of your own, in the loop of the suspension_regen graph.

Plain rclpy and standard messages: it imports nothing of suspension_regen. Start the graph
without its own controller, then this node beside it:

    suspension-regen run --external active_controller --set active_controller.mode=semi_skyhook
    python examples/skyhook_controller.py --ros-args -p mode:=semi

The stepping contract (docs/outside_nodes.md): for each step k the graph publishes the plant's
state and the supercapacitor bus stamped t_k; the controller answers with its force command
and drive mode for step k, stamped t_k as well, and nothing else. Reliable, transient-local
QoS with a deep history, so no step is lost and a late start still sees step 0.

The law is the skyhook damper: a force against the body's absolute velocity, plus a little
passive damping on the suspension's relative velocity, held to a force limit.
- mode "semi": the linkage-generator can only brake (it regenerates), so a force that would
  push along the relative motion is dropped to zero.
- mode "active": the inverter motors as well, drawing on the supercapacitor; the graph
  refuses to motor beyond the energy stored, as it does for its own controller.
"""

from __future__ import annotations

import signal
from collections.abc import Callable

import rclpy
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

STEP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


class SkyhookController(Node):
    def __init__(self) -> None:
        super().__init__("skyhook_controller")
        self.mode = self.declare_parameter("mode", "semi").value
        self.skyhook = self.declare_parameter("skyhook_damping_n_s_per_m", 3000.0).value
        self.passive = self.declare_parameter("passive_damping_n_s_per_m", 300.0).value
        self.limit = self.declare_parameter("force_limit_n", 2000.0).value
        namespace = self.declare_parameter("graph_namespace", "/suspension").value
        # States wait here for the bus of the same instant (they may come in either order).
        self.states: dict[tuple[int, int], JointState] = {}
        self.buses: dict[tuple[int, int], Vector3Stamped] = {}
        self.force_pub = self.create_publisher(
            WrenchStamped, f"{namespace}/controller/force_command", STEP_QOS
        )
        self.drive_pub = self.create_publisher(
            Header, f"{namespace}/controller/drive_mode", STEP_QOS
        )
        self.create_subscription(
            JointState, f"{namespace}/quarter_car/state", self.on_state, STEP_QOS
        )
        self.create_subscription(Vector3Stamped, f"{namespace}/storage/bus", self.on_bus, STEP_QOS)

    def on_state(self, state: JointState) -> None:
        self.states[(state.header.stamp.sec, state.header.stamp.nanosec)] = state
        self.answer()

    def on_bus(self, bus: Vector3Stamped) -> None:
        self.buses[(bus.header.stamp.sec, bus.header.stamp.nanosec)] = bus
        self.answer()

    def answer(self) -> None:
        """Answer every step whose state and bus are both here, oldest first."""
        for stamp in sorted(self.states.keys() & self.buses.keys()):
            state = self.states.pop(stamp)
            self.buses.pop(stamp)  # bus.vector.z is the capacitor voltage, for an energy-aware law
            # joints: body, wheel, suspension, tire; velocity in m/s
            body_velocity, wheel_velocity = state.velocity[0], state.velocity[1]
            relative = body_velocity - wheel_velocity
            force = -self.skyhook * body_velocity - self.passive * relative
            force = max(-self.limit, min(self.limit, force))
            if self.mode == "semi":
                drive = "regenerate"
                if force * relative >= 0.0:  # it would push along the motion: a brake cannot
                    force = 0.0
            else:
                drive = "motor"
            command = WrenchStamped()
            command.header.stamp = state.header.stamp
            command.wrench.force.z = force
            self.force_pub.publish(command)
            self.drive_pub.publish(Header(stamp=state.header.stamp, frame_id=drive))


def main(make_node: Callable[[], Node] = SkyhookController) -> None:
    # Ctrl-C and SIGTERM only note the request; the loop ends between callbacks, before rclpy
    # shuts down (an exception raised inside rclpy, or rclpy's own shutdown, would break a
    # message being taken or published).
    stop_requested: list[bool] = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop_requested.append(True))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = make_node()
    try:
        while rclpy.ok() and not stop_requested:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
