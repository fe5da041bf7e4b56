"""``suspension-regen foxglove``: the graph's topics, live, over Foxglove's WebSocket protocol.

A ROS node that discovers the graph's topics (under ``--namespace``, with ``/clock`` and
``/diagnostics``) and advertises each on a ``foxglove-sdk`` server as a channel with its
``ros2msg`` schema (the message definition with its dependencies, as the bags carry it) and
``cdr`` encoding. While a Foxglove client subscribes to a channel, the node subscribes to the
topic raw and relays the serialized bytes unchanged, each at the message's own time (its
header's stamp); a channel nobody watches costs nothing, not even a subscription. ``/clock``
is the server's time, so Foxglove's timeline follows simulated time. ``--max-rate HZ`` relays
at most that many messages a second of each topic's own time (for plots). The server listens
on 127.0.0.1 unless ``--host`` says otherwise.

The node's subscriptions are best effort with a deep queue: a slow bridge misses messages, it
never holds up the graph's reliable writers.
"""

from __future__ import annotations

import argparse
import contextlib
import queue
import signal
import struct
import subprocess
import sys
from collections.abc import Collection, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from suspension_regen.nodes.environment import apply_ros_environment, ros_environment
from suspension_regen.nodes.foxglove_parameters import Listener, Parameters
from suspension_regen.nodes.foxglove_server import OUTBOX_WATCH, server_factory, stop_servers
from suspension_regen.nodes.step_message import StepMessage

BRIDGE_NODE = "foxglove_bridge"
DEFAULT_PORT = 8765
REPORT_PERIOD_S = 1.0
DISCOVERY_PERIOD_S = 0.5
TIME_EVERY_NS = 10_000_000
"""Simulated time between two of the server's time messages (100 per simulated second)."""
STAMP = struct.Struct("<iI")
"""``builtin_interfaces/Time`` right after the CDR header: every graph message starts with one
(a ``std_msgs/Header``'s stamp, or ``rosgraph_msgs/Clock``'s clock)."""


def message_class(type_name: str) -> Any:
    """The Python class of a ROS message type ``package/msg/Name``."""
    import importlib

    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def stamp_ns(data: bytes) -> int | None:
    """The time a serialized message starts with, in ns (``None`` if it is too short)."""
    if len(data) < 12:
        return None
    seconds, nanoseconds = STAMP.unpack_from(data, 4)
    return seconds * 1_000_000_000 + nanoseconds


@dataclass
class Relay:
    """One advertised topic: its channel, the clients watching it, its subscription."""

    topic: str
    type_name: str
    channel: Any
    watchers: set[int] = field(default_factory=set)
    subscription: Any = None
    last_ns: int | None = None
    relayed: int = 0
    decimated: int = 0


class Bridge:
    """The relay between the ROS graph and the Foxglove server (see the module docstring)."""

    def __init__(
        self,
        node: Any,
        server_factory: Any,
        namespace: str,
        topics: Sequence[str] = (),
        max_rate_hz: float | None = None,
        every_topic: bool = False,
        fed: Collection[str] = (),
    ) -> None:
        """``fed``: full names of the topics another receiver in the process already takes and
        hands over through :meth:`feed` (``run --foxglove``: the run monitor), which the bridge
        then never subscribes to itself."""
        import foxglove

        self.node = node
        self.namespace = namespace.rstrip("/")
        self.topics = set(topics)
        self.every_topic = every_topic
        self.fed = frozenset(fed)
        self.watching = False
        self.min_gap_ns = None if not max_rate_hz else int(1e9 / max_rate_hz)
        self.relays: dict[str, Relay] = {}
        self.by_channel: dict[int, Relay] = {}
        self.requests: queue.SimpleQueue[tuple[str, int, int]] = queue.SimpleQueue()
        self.time_ns: int | None = None
        self._foxglove = foxglove
        self._clock_watch: Any = None
        self.parameters = Parameters(node, self.namespace)
        servers: list[Any] = []
        listener = Listener(self.requests, self.parameters, servers)
        self.server = server_factory(listener)
        servers.append(self.server)
        self.errors = 0
        self.last_error = ""
        node.create_timer(DISCOVERY_PERIOD_S, self.discover)
        node.create_timer(0.02, self.serve_requests)
        node.create_timer(0.005, self.parameters.serve)
        from diagnostic_msgs.msg import DiagnosticArray

        from suspension_regen.nodes.interfaces import DIAGNOSTICS, DIAGNOSTICS_QOS

        self._diagnostics = node.create_publisher(
            DiagnosticArray, DIAGNOSTICS.name, DIAGNOSTICS_QOS
        )
        node.create_timer(REPORT_PERIOD_S, self.report)

    def wanted(self, topic: str) -> bool:
        """Whether the bridge relays ``topic``."""
        if self.topics:
            return topic in self.topics
        if self.every_topic:
            return not topic.startswith(("/rosout", "/parameter_events"))
        return topic in ("/clock", "/diagnostics") or topic.startswith(f"{self.namespace}/")

    def discover(self) -> None:
        """Advertise every wanted topic the graph has that is not advertised yet."""
        from suspension_regen.recording.bag import full_definition

        for topic, types in self.node.get_topic_names_and_types():
            if topic in self.relays or not types or not self.wanted(topic):
                continue
            type_name = types[0]
            try:
                definition = full_definition(type_name)
            except (OSError, ValueError):
                continue
            schema = self._foxglove.Schema(
                name=type_name, encoding="ros2msg", data=definition.encode()
            )
            channel = self._foxglove.Channel(topic, schema=schema, message_encoding="cdr")
            relay = Relay(topic, type_name, channel)
            self.relays[topic] = relay
            self.by_channel[channel.id()] = relay

    def serve_requests(self) -> None:
        """Subscribe to a topic when its first client subscribes, unsubscribe after its last."""
        while True:
            try:
                action, client, channel_id = self.requests.get_nowait()
            except queue.Empty:
                break
            relay = self.by_channel.get(channel_id)
            if relay is None:
                continue
            if action == "subscribe":
                relay.watchers.add(client)
            else:
                relay.watchers.discard(client)
            self._follow(relay)
        watching = any(relay.watchers for relay in self.relays.values())
        self.watching = watching
        if watching and "/clock" in self.fed:
            return
        if watching and self._clock_watch is None and "/clock" not in self._watched_topics():
            self._clock_watch = self._subscribe("/clock", "rosgraph_msgs/msg/Clock", None)
        elif not watching and self._clock_watch is not None:
            self.node.destroy_subscription(self._clock_watch)
            self._clock_watch = None

    def _watched_topics(self) -> set[str]:
        return {topic for topic, relay in self.relays.items() if relay.subscription is not None}

    def _follow(self, relay: Relay) -> None:
        if relay.topic in self.fed:
            return
        if relay.watchers and relay.subscription is None:
            relay.subscription = self._subscribe(relay.topic, relay.type_name, relay)
        elif not relay.watchers and relay.subscription is not None:
            self.node.destroy_subscription(relay.subscription)
            relay.subscription = None

    def _subscribe(self, topic: str, type_name: str, relay: Relay | None) -> Any:
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT
        )
        return self.node.create_subscription(
            message_class(type_name),
            topic,
            lambda data: self.relay(relay, data, topic),
            qos,
            raw=True,
        )

    def report(self) -> None:
        """The bridge's status on ``/diagnostics``: per watched topic the messages relayed and
        those left out by ``--max-rate``, and the errors met relaying (a warning)."""
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

        values = {"errors": str(self.errors)}
        if self.last_error:
            values["last_error"] = self.last_error
        for client, times in sorted(OUTBOX_WATCH.full.items()):
            values[f"outbox full {client}"] = f"{times} times: its oldest messages dropped"
        for topic, relay in sorted(self.relays.items()):
            if relay.watchers or relay.relayed:
                values[f"relayed {topic}"] = str(relay.relayed)
                values[f"decimated {topic}"] = str(relay.decimated)
        watched = sum(1 for relay in self.relays.values() if relay.watchers)
        status = DiagnosticStatus(
            level=DiagnosticStatus.WARN
            if self.errors or OUTBOX_WATCH.full
            else DiagnosticStatus.OK,
            name=self.node.get_fully_qualified_name(),
            message=f"relaying {watched} of {len(self.relays)} topics",
            hardware_id="suspension_regen",
            values=[KeyValue(key=key, value=value) for key, value in values.items()],
        )
        array = DiagnosticArray(status=[status])
        if self.time_ns is not None:
            array.header.stamp.sec, array.header.stamp.nanosec = divmod(self.time_ns, 1_000_000_000)
        self._diagnostics.publish(array)

    def feed(self, topic: str, message: StepMessage) -> None:
        """One message of a topic in ``fed``, from the receiver that took it: relayed as if the
        bridge had received it; nothing is done (not even its encoding) while no client watches."""
        if not self.watching:
            return
        relay = self.relays.get(topic)
        if relay is not None and relay.watchers:
            self.relay(relay, message.data, topic)
        elif topic == "/clock":
            self.relay(None, message.data, topic)

    def relay(self, relay: Relay | None, data: bytes, topic: str) -> None:
        """One message from the graph (see :meth:`_relay`); an error relaying it is counted and
        reported, and never stops the bridge."""
        try:
            self._relay(relay, data, topic)
        except Exception as error:  # noqa: BLE001 (one bad message must not end the relay)
            self.errors += 1
            self.last_error = f"{topic}: {error.__class__.__name__}: {error}"

    def _relay(self, relay: Relay | None, data: bytes, topic: str) -> None:
        """The server's time if it is ``/clock``, and the bytes to the channel's watchers at the
        message's time."""
        at = stamp_ns(data)
        if (
            topic == "/clock"
            and at is not None
            and (self.time_ns is None or abs(at - self.time_ns) >= TIME_EVERY_NS)
        ):
            self.time_ns = at
            self.server.broadcast_time(at)
        if relay is None or not relay.channel.has_sinks():
            return
        at = at if at is not None else self.time_ns or 0
        if (
            self.min_gap_ns is not None
            and relay.last_ns is not None
            and 0 <= at - relay.last_ns < self.min_gap_ns
        ):
            relay.decimated += 1
            return
        relay.last_ns = at
        relay.relayed += 1
        relay.channel.log(data, log_time=at)


@contextlib.contextmanager
def embedded_bridge(
    context: Any, port: int, namespace: str, fed: Collection[str], host: str = "127.0.0.1"
) -> Iterator[tuple[Any, Bridge]]:
    """The bridge as a node of the launcher's own process (``run --foxglove``), fed the step
    topics by the run monitor, which receives them anyway: the graph's writers get no extra
    reader and the relay no second copy of each message. Yields the node (to spin) and the
    bridge; its address goes to stderr."""
    import rclpy

    node = rclpy.create_node(BRIDGE_NODE, namespace=namespace, context=context)
    servers: list[Any] = []
    try:
        bridge = Bridge(node, server_factory(host, port, servers), namespace, fed=fed)
        print(f"foxglove: ws://{host}:{bridge.server.port}", file=sys.stderr, flush=True)
        yield node, bridge
    finally:
        stop_servers(servers)
        node.destroy_node()


@contextlib.contextmanager
def bridge_process(
    port: int, namespace: str, every: bool = False
) -> Iterator[subprocess.Popen[str]]:
    """The bridge as a process of its own beside a graph (``run --foxglove``) or a replay
    (``every``: whatever topics appear): started, its address announced on stderr, and stopped
    (SIGINT, then SIGKILL) when the graph is done."""
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            __name__,
            "--port",
            str(port),
            "--namespace",
            namespace,
            *(["--every-topic"] if every else []),
        ],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        text=True,
        env=ros_environment(),
        preexec_fn=_default_interrupt,  # noqa: PLW1509 (signal reset only)
    )
    try:
        assert process.stdout is not None
        print(process.stdout.readline().strip(), file=sys.stderr)
        yield process
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def _default_interrupt() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="suspension-regen foxglove",
        description="Relay the graph's topics to Foxglove (WebSocket, foxglove.sdk.v1).",
    )
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help="0 picks a free port")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on")
    parser.add_argument("--namespace", default="/suspension", help="the graph's namespace")
    parser.add_argument("--topics", nargs="+", default=[], metavar="TOPIC", help="only these")
    parser.add_argument("--max-rate", type=float, metavar="HZ", help="relay at most HZ per topic")
    parser.add_argument(
        "--every-topic", action="store_true", help="relay every topic there is (a replay's)"
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the bridge until SIGINT or SIGTERM; prints the port it listens on."""
    args = build_parser().parse_args(argv)
    if not 0 <= args.port <= 65535:
        print(
            f"suspension-regen foxglove: error: --port {args.port}: give 0 to 65535",
            file=sys.stderr,
        )
        return 2
    if args.max_rate is not None and not args.max_rate > 0:
        print(
            "suspension-regen foxglove: error: --max-rate must be a positive rate in Hz",
            file=sys.stderr,
        )
        return 2
    apply_ros_environment()
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor

    from suspension_regen.nodes.spinning import SliceSpinner

    rclpy.init(args=None)
    node = rclpy.create_node(BRIDGE_NODE, namespace=args.namespace)
    servers: list[Any] = []

    try:
        bridge = Bridge(
            node,
            server_factory(args.host, args.port, servers),
            args.namespace,
            args.topics,
            args.max_rate,
            args.every_topic,
        )
        print(f"foxglove: ws://{args.host}:{bridge.server.port}", flush=True)
        executor = EventsExecutor()
        executor.add_node(node)
        spinner = SliceSpinner(executor, node)
        while rclpy.ok():
            spinner.spin_slice()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        stop_servers(servers)
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
