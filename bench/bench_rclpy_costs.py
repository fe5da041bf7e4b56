"""Benchmark: what one message costs in rclpy here, the budget behind the graph's speed.

Publishes a ``sensor_msgs/JointState`` (as ``quarter_car/state`` carries) from one node
to another in the same process, with the EventsExecutor the nodes use, and prints the
microseconds per message of: publishing with no subscriber, ``serialize_message``,
``deserialize_message``, a publish delivered to one subscriber, and a publish
delivered to that subscriber and to a raw (serialized) one, as the run monitor
subscribes. A lockstep step makes 12 publications, 10 deliveries between the nodes
and 9 raw deliveries to the monitor; the script prints that step's rclpy budget
beside the 200 us a step may take for ten times real time at 500 Hz.

    .venv/bin/python bench/bench_rclpy_costs.py [--messages N]
"""

from __future__ import annotations

import argparse
import os
import time

PUBLICATIONS, DELIVERIES, RAW_DELIVERIES = 12, 10, 9
STEP_BUDGET_US = 1e6 / 500.0 / 10.0


def per_message_us(count: int, action) -> float:
    began = time.perf_counter()
    for _ in range(count):
        action()
    return (time.perf_counter() - began) / count * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--messages", type=int, default=20000, help="messages per measurement (default 20000)"
    )
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 101))
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import JointState

    from suspension_regen.nodes.interfaces import STEP_QOS

    rclpy.init()
    sender, receiver = rclpy.create_node("cost_sender"), rclpy.create_node("cost_receiver")
    executor = EventsExecutor()
    try:
        publisher = sender.create_publisher(JointState, "/cost/state", STEP_QOS)
        message = JointState(
            name=["body", "wheel"], position=[0.1, 0.2], velocity=[0.3, 0.4], effort=[0.0, 0.0]
        )
        publish_us = per_message_us(args.messages, lambda: publisher.publish(message))
        data = serialize_message(message)
        serialize_us = per_message_us(args.messages, lambda: serialize_message(message))
        deserialize_us = per_message_us(
            args.messages, lambda: deserialize_message(data, JointState)
        )
        received = [0, 0]
        receiver.create_subscription(
            JointState, "/cost/state", lambda _: received.__setitem__(0, received[0] + 1), STEP_QOS
        )
        executor.add_node(sender)
        executor.add_node(receiver)

        def settle() -> None:
            deadline = time.monotonic() + 10.0
            while time.monotonic() < deadline and publisher.get_subscription_count() < len(
                list(receiver.subscriptions)
            ):
                executor.spin_once(timeout_sec=0.01)
            end = time.monotonic() + 0.5
            while time.monotonic() < end:
                executor.spin_once(timeout_sec=0.01)
            received[:] = [0, 0]

        settle()

        def deliver_once() -> None:
            publisher.publish(message)
            executor.spin_once(timeout_sec=1.0)

        deliver_us = per_message_us(args.messages, deliver_once)
        receiver.create_subscription(
            JointState,
            "/cost/state",
            lambda _: received.__setitem__(1, received[1] + 1),
            STEP_QOS,
            raw=True,
        )
        settle()

        def deliver_twice() -> None:
            publisher.publish(message)
            executor.spin_once(timeout_sec=1.0)
            executor.spin_once(timeout_sec=1.0)

        both_us = per_message_us(args.messages, deliver_twice)
    finally:
        executor.shutdown()
        sender.destroy_node()
        receiver.destroy_node()
        rclpy.shutdown()
    delivery_us = deliver_us - publish_us
    raw_delivery_us = both_us - deliver_us
    step_us = (
        PUBLICATIONS * publish_us + DELIVERIES * delivery_us + RAW_DELIVERIES * raw_delivery_us
    )
    print(f"sensor_msgs/JointState, {args.messages} messages each, one process, EventsExecutor")
    print(f"  publish, no subscriber          {publish_us:6.1f} us")
    print(f"  serialize_message               {serialize_us:6.1f} us")
    print(f"  deserialize_message             {deserialize_us:6.1f} us")
    print(
        f"  delivery to a subscriber        {delivery_us:6.1f} us  (publish and deliver"
        f" {deliver_us:.1f} us)"
    )
    print(f"  raw delivery (as the monitor)   {raw_delivery_us:6.1f} us")
    print(
        f"  a lockstep step's messages      {step_us:6.0f} us  ({PUBLICATIONS} publications,"
        f" {DELIVERIES} deliveries, {RAW_DELIVERIES} raw)"
    )
    print(
        f"  a step's budget for 10 x at 500 Hz {STEP_BUDGET_US:.0f} us: the messages alone take"
        f" {step_us / STEP_BUDGET_US:.1f} x that"
    )
    print(
        f"  received {received[0]} and {received[1]} in the timed delivery runs (every message was"
        f" delivered: {received[0] == args.messages and received[1] == args.messages})"
    )


if __name__ == "__main__":
    main()
