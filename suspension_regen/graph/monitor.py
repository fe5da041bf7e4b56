"""The run monitor: a node of the launcher's that subscribes to every step topic and
``/diagnostics`` of one corner, tells when its nodes are ready and done, finds another graph
colliding with it, and computes the run's metrics from what the topics carried, as ``simulate``
does from its trace.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from suspension_regen.blocks import step_count
from suspension_regen.config import NODE_NAMES, Config
from suspension_regen.errors import GraphCollision, GraphFault
from suspension_regen.graph.processes import process_age_s
from suspension_regen.graph.step_values import StepValues
from suspension_regen.model.energy import (
    RECTIFIER_SUPERCAP_TERMS,
    EnergyAudit,
    linkage_generator_term_names,
    with_stops,
)
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.codecs import codec_of
from suspension_regen.nodes.ledgers import decoded, figure
from suspension_regen.nodes.step_message import StepMessage

COLLISION_CHECK_S = 0.5
"""How often the run looks for another graph in its ROS domain that collides with it."""
AUDITED_NODES = ("quarter_car", "linkage_generator", "rectifier_supercap")
"""The nodes whose final ledgers make the energy audit."""
STAMP_TOLERANCE_NS = 1000
"""How far an outside node's stamp may be from ``t_k`` (a stamp computed in floating point)."""


NEWCOMER_GRACE_S = 2.0
"""How long a running graph lets nodes of its own names under its namespace stay before it calls
it a collision: a graph started beside it finds it and stops within that."""


UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
"""The node name ROS gives an endpoint discovered before its node (this run's own road among
them, for a moment): looked at again at the next check."""


@dataclass
class NodeReport:
    """The latest ``/diagnostics`` status of one node."""

    level: int
    message: str
    values: dict[str, str]

    @property
    def numbers(self) -> dict[str, float]:
        """Its numeric values (a finished node's ledger, the road's pace), decoded."""
        return decoded(self.values)


class RunMonitor:
    """Subscribes to the graph's topics and diagnostics, and starts the road; a plain rclpy node
    inside.
    """

    def __init__(
        self,
        node: Any,
        config: Config,
        namespace: str,
        recorder: Any = None,
        keep_trace: bool = False,
        local_bus: Any = None,
        clock_from: str | None = None,
        stand_ins: Mapping[str, str] | None = None,
        outside: frozenset[str] = frozenset(),
        corner: str | None = None,
    ) -> None:
        """``keep_trace``: also keep every step's signals (memory grows with the run), for
        plots; the metrics never need them. ``clock_from``: the full name of the road that
        publishes this run's ``/clock`` when it is another corner's (a vehicle's): this monitor
        then neither takes nor records ``/clock``. ``/diagnostics`` reaches the monitors of a run
        through :func:`listen_to_diagnostics`. ``stand_ins``: for a node of the corner's own
        names, the full name of the vehicle's node that does its part instead (``quarter_car``:
        ``/vehicle/full_car``, whose reports carry each corner's ledger under the corner's name;
        ``rectifier_supercap``: the shared bus, which leaves the audit to the whole vehicle).
        ``outside``: blocks that nodes outside the graph stand in for (``run --external``): they
        report nothing on ``/diagnostics``, are ready once their topics have publishers, and
        their topics come over DDS even in a one-process run. ``corner``: the corner's name in
        a vehicle's run (``front_left``), for the lines that name its nodes.
        """
        self.node = node
        self.outside = outside
        self.corner = corner
        self.outside_topics = frozenset(
            topic.name for topic in ifc.STEP_TOPICS if topic.publisher in outside
        )
        self.recorder = recorder
        self.config = config
        self.namespace = namespace.rstrip("/")
        self.rate_hz = config["sim.rate_hz"]
        self.steps = step_count(config)
        self.values = StepValues(config, keep_trace)
        self.counts = {topic.name: 0 for topic in ifc.STEP_TOPICS}
        self.last_step = {topic.name: -1 for topic in ifc.STEP_TOPICS}
        self.gaps: list[str] = []
        self.reports: dict[str, NodeReport] = {}
        self.progress_at = time.monotonic()
        self._codecs = {topic.name: codec_of(topic) for topic in ifc.STEP_TOPICS}
        self.tap: Callable[[str, StepMessage], None] | None = None
        """Handed every step message the monitor takes, with its topic's full name (the Foxglove
        bridge of ``run --foxglove``)."""
        self.clock_from = clock_from or f"{self.namespace}/road_profile"
        self.stand_ins = {full: own for own, full in (stand_ins or {}).items()}
        self.shared_storage = "rectifier_supercap" in (stand_ins or {})
        self.watched = (
            self.values.topics
            if recorder is None
            else tuple(
                topic for topic in ifc.STEP_TOPICS if topic != ifc.CLOCK or clock_from is None
            )
        )
        self.started = False
        self._twice_since: float | None = None
        self.seen_collision: str | None = None
        """The last collision seen, even one given its grace: what a fault of the run meanwhile
        is put down to."""
        self.startup_s = math.nan
        self._start_future: Any = None
        self.subscriptions: list[Any] = []
        self.also_taken: Callable[[], int] | None = None
        """How many steps another reader in this process has taken (a vehicle's body watch):
        counted in what this monitor reports taken."""
        self.outside_fault: str | None = None
        """The first breach of the stepping contract in an outside node's messages (a stamp that
        is not the next step's time, a value that is not finite), as the fault's line: that
        message and every later one of the outside node are neither taken nor recorded."""
        self._taken_publisher: Any = None
        self._taken_steps = 0
        if node is not None:
            self._subscribe(node, local_bus)

    def _subscribe(self, node: Any, local_bus: Any) -> None:
        """Take the watched topics (from the local bus of a one-process run, else from DDS), make
        the road's start client, and record the topics."""
        from std_srvs.srv import Trigger

        recorder = self.recorder
        on_bus = (
            set()
            if local_bus is None
            else {topic.name for topic in self.watched if topic.name not in self.outside_topics}
        )
        for topic in self.watched:
            if topic.name in on_bus:
                local_bus.subscribe(topic.name, self._receiver(topic))
        self.subscriptions = [
            node.create_subscription(
                topic.type,
                self.absolute(topic.name),
                self._bytes_receiver(topic),
                ifc.STEP_QOS,
                raw=True,
            )
            for topic in self.watched
            if topic.name not in on_bus
        ]
        self.start_client = node.create_client(Trigger, f"{self.namespace}/road_profile/start")
        if local_bus is None:
            from std_msgs.msg import UInt64

            self._taken_publisher = node.create_publisher(
                UInt64, self.absolute(ifc.TAKEN_TOPIC), ifc.TAKEN_QOS
            )
        if recorder is not None:
            for topic in self.watched:
                recorder.add_topic(self.absolute(topic.name), topic.type)

    def absolute(self, name: str) -> str:
        """A topic's full name in this run's namespace."""
        return name if name.startswith("/") else f"{self.namespace}/{name}"

    def _receiver(self, topic: ifc.Topic) -> Callable[[StepMessage], None]:
        """The reader of one watched topic's messages: the metrics, the bag (the message's bytes,
        encoded here if it came as values) and the tap."""
        name = topic.name
        full = self.absolute(name)

        def receive(message: StepMessage) -> None:
            self.feed(name, message)
            if self.recorder is not None:
                self.recorder.write(full, message.data, message.time_ns)
            if self.tap is not None:
                self.tap(full, message)

        if name not in self.outside_topics:
            return receive

        def checked(message: StepMessage) -> None:
            if self.outside_fault is not None:
                return
            breach = self._breach(name, message)
            if breach is None:
                receive(message)
                return
            self.outside_fault = (
                f"{self.outside_label(topic.publisher)} broke the stepping contract on {full}"
                f" at step {message.step}: {breach} (docs/outside_nodes.md); the bag keeps every"
                " message before it"
            )

        return checked

    def _breach(self, name: str, message: StepMessage) -> str | None:
        """What is wrong with an outside node's message, if anything: a stamp that is not a step
        time, a step other than the next one, a value that is not finite or not allowed."""
        off_ns = message.time_ns - ifc.time_ns_of(message.step, self.rate_hz)
        if abs(off_ns) > min(STAMP_TOLERANCE_NS, 0.01e9 / self.rate_hz):
            return (
                f"its stamp {message.time_ns / 1.0e9:.9f} s is not a step time (t_k = k /"
                f" {self.rate_hz:g} Hz)"
            )
        due = self.last_step[name] + 1
        if message.step != due:
            return f"it answers step {message.step} where step {due} is due"
        try:
            numbers = message.codec.flatten(message.values)
        except (KeyError, ValueError) as error:
            return f"it carries a value the contract does not allow ({error})"
        if not all(math.isfinite(number) for number in numbers):
            return f"it carries a value that is not finite ({', '.join(map(str, numbers))})"
        return None

    def outside_type_breach(self) -> str | None:
        """An outside node that publishes one of its topics with a type other than the contract's
        (DDS never matches it with the graph's readers), as the fault's line."""
        from suspension_regen.recording.bag import type_name

        for topic in ifc.STEP_TOPICS:
            if topic.name not in self.outside_topics:
                continue
            full, wanted = self.absolute(topic.name), type_name(topic.type)
            for info in self.node.get_publishers_info_by_topic(full):
                if info.topic_type != wanted:
                    return (
                        f"{self.outside_label(topic.publisher)} publishes {full} as"
                        f" {info.topic_type}; the stepping contract wants {wanted}"
                        " (docs/outside_nodes.md)"
                    )
        return None

    def _bytes_receiver(self, topic: ifc.Topic) -> Callable[[bytes], None]:
        """The reader of one watched topic's serialized messages (from DDS)."""
        receive, codec = self._receiver(topic), codec_of(topic)
        return lambda data: receive(StepMessage.received(codec, data, self.rate_hz))

    def feed_bytes(self, name: str, data: bytes) -> None:
        """Take one serialized step message (from a bag), as :meth:`feed`."""
        self.feed(name, StepMessage.received(self._codecs[name], data, self.rate_hz))

    def feed(self, name: str, message: StepMessage) -> None:
        """Take one step message: its values go into the metrics as they come."""
        step = message.step
        if step != self.last_step[name] + 1:
            self.gaps.append(f"{name}: step {step} after {self.last_step[name]}")
        self.last_step[name] = step
        self.counts[name] += 1
        self.progress_at = time.monotonic()
        if name in self.values.taken:
            self.values.take(name, step, message.values)
        if self._taken_publisher is not None and self.counts[name] % ifc.TAKEN_EVERY_STEPS == 0:
            self.say_taken()

    def say_taken(self) -> None:
        """Tell the road how many steps of every topic (and of ``also_taken``) this process has
        taken, when that has grown: the road of a multi-process run keeps within its window of
        it, so the launcher, however slow, never falls further behind than the writers keep."""
        if self._taken_publisher is None:
            return
        taken = min(self.counts[topic.name] for topic in self.watched)
        if self.also_taken is not None:
            taken = min(taken, self.also_taken())
        if taken > self._taken_steps:
            self._taken_steps = taken
            self._taken_publisher.publish(self._taken_publisher.msg_type(data=taken))

    def feed_diagnostics(self, message: Any) -> None:
        """Take one ``/diagnostics`` array: the latest status of each of this run's nodes."""
        own = self.namespace.strip("/") + "."
        for status in message.status:
            level = status.level[0] if isinstance(status.level, bytes) else int(status.level)
            stands_for = self.stand_ins.get(status.name)
            if stands_for is not None:
                values = {
                    kv.key.removeprefix(own): kv.value
                    for kv in status.values
                    if kv.key.startswith(own) or "." not in kv.key
                }
                self.reports[stands_for] = NodeReport(level, status.message, values)
                continue
            if status.name.rsplit("/", 1)[0] != self.namespace:
                continue
            node = status.name.rsplit("/", 1)[-1]
            self.reports[node] = NodeReport(
                level, status.message, {kv.key: kv.value for kv in status.values}
            )

    def collision(self) -> str | None:
        """What of another graph in this ROS domain collides with this run, if anything.

        - Nodes of the same names under this run's namespace. A run that has not started
          stepping stops at once; a running one gives them ``NEWCOMER_GRACE_S`` to go (a
          graph started beside it stops itself before it steps), unless its own messages
          show the mix already.
        - A second ``/clock``: two clocks cannot drive one timeline. Before this run starts
          stepping, any other publisher of ``/clock`` is one; once it runs, only one whose
          messages reached it (its steps then have gaps). A graph started beside a running
          one finds the running one's clock before it starts, and stops itself without
          publishing one, so the running one goes on undisturbed. The clock of an outside road
          (a node that publishes this run's ``road/profile`` too) is this run's.
        """
        if self.node is None:
            return None
        domain = os.environ.get("ROS_DOMAIN_ID", "0")
        names = [
            name
            for name, space in self.node.get_node_names_and_namespaces()
            if space.rstrip("/") == self.namespace and name in (*NODE_NAMES, "run_monitor")
        ]
        twice = sorted({name for name in names if names.count(name) > 1})
        if not twice:
            self._twice_since = None
        else:
            self.seen_collision = (
                f"another graph runs under namespace {self.namespace} in ROS domain {domain}"
                f" (two of {', '.join(twice)}): give this run another --namespace or"
                f" ROS_DOMAIN_ID"
            )
            if not self.started or self.gaps:
                return self.seen_collision
            now = time.monotonic()
            self._twice_since = now if self._twice_since is None else self._twice_since
            if now - self._twice_since >= NEWCOMER_GRACE_S:
                return self.seen_collision
        if self.started and not self.gaps:
            return None
        ours = {self.clock_from}
        if "road_profile" in self.outside:
            ours |= set(self._publishers_of(ifc.ROAD_PROFILE.name))
        for publisher in self._publishers_of(ifc.CLOCK.name):
            if publisher not in ours:
                return (
                    f"another graph publishes /clock in ROS domain {domain} ({publisher}); two"
                    f" clocks cannot share a domain: run this one with another ROS_DOMAIN_ID"
                )
        return None

    def _publishers_of(self, name: str) -> list[str]:
        """The full names of the nodes that publish a topic of this run (``name``: relative to its
        namespace, or absolute)."""
        return [
            f"{info.node_namespace.rstrip('/')}/{info.node_name}"
            for info in self.node.get_publishers_info_by_topic(self.absolute(name))
            if info.node_name != UNKNOWN_NODE
        ]

    # State of the run -----------------------------------------------------------------------

    def expected(self, topic: ifc.Topic) -> int:
        """Messages a complete run carries on ``topic``."""
        return self.steps + 1 if topic.per_instant else self.steps

    def not_ready(self) -> list[str]:
        """Nodes (and the monitor's own subscriptions) not ready to start."""
        waiting = [
            name
            for name in NODE_NAMES
            if name not in self.outside
            and self._phase(name)
            not in (ifc.NodePhase.READY, ifc.NodePhase.RUNNING, ifc.NodePhase.FINISHED)
        ]
        waiting += [f"outside node publishing {topic}" for topic in self.outside_missing()]
        if any(subscription.get_publisher_count() == 0 for subscription in self.subscriptions):
            waiting.append("run monitor (topics not matched)")
        if not self.start_client.service_is_ready():
            waiting.append("road_profile (~/start not offered)")
        return waiting

    def outside_missing(self) -> list[str]:
        """The outside nodes' topics (full names) that nothing publishes yet."""
        return [
            subscription.topic_name
            for subscription in self.subscriptions
            if subscription.get_publisher_count() == 0
            and any(subscription.topic_name == self.absolute(name) for name in self.outside_topics)
        ]

    def outside_label(self, block: str) -> str:
        """How a fault's line names the outside node standing in for ``block`` (with its corner's
        name in a vehicle)."""
        where = block if self.corner is None else f"{self.corner}/{block}"
        return f"the outside node for {where}"

    def outside_evidence(self, block: str) -> str | None:
        """What shows that the outside node standing in for ``block`` is not merely slow: nothing
        publishes one of its topics any more, or the process of a publisher is stopped
        (``graph.liveness``); ``None`` without such evidence."""
        from suspension_regen.graph.liveness import participant_process, process_state

        for topic in ifc.STEP_TOPICS:
            if topic.publisher != block:
                continue
            name = self.absolute(topic.name)
            publishers = self.node.get_publishers_info_by_topic(name)
            if not publishers:
                return f"{self.outside_label(block)} is gone (nothing publishes {name})"
            for info in publishers:
                pid = participant_process(bytes(info.endpoint_gid))
                if pid is not None and process_state(pid) in ("T", "t"):
                    return f"{self.outside_label(block)} (process {pid}) is stopped"
        return None

    def start(self) -> None:
        """Ask the road to take its first step."""
        from std_srvs.srv import Trigger

        self.startup_s = process_age_s()
        self.started = True
        self.progress_at = time.monotonic()
        self._start_future = self.start_client.call_async(Trigger.Request())

    def complete(self) -> bool:
        """Every topic has all its messages and every node reported its ledger."""
        if any(self.counts[topic.name] < self.expected(topic) for topic in self.watched):
            return False
        return self.has_ledgers()

    def _phase(self, name: str) -> str | None:
        """The phase node ``name`` last reported, if it reported."""
        report = self.reports.get(name)
        return None if report is None else report.values.get("phase")

    def stalled_node(self) -> str:
        """The node that owes the first missing message of the earliest unfinished step."""
        step = min(
            (
                self.counts[topic.name]
                for topic in ifc.CHAIN
                if self.counts[topic.name] < self.expected(topic)
            ),
            default=self.steps,
        )
        for topic in ifc.CHAIN:
            if self.counts[topic.name] <= step and self.counts[topic.name] < self.expected(topic):
                return topic.publisher
        for name in NODE_NAMES:
            if self._owes_ledger(name) and self._phase(name) != ifc.NodePhase.FINISHED:
                return name
        return "unknown"

    def _owes_ledger(self, name: str) -> bool:
        """Whether node ``name`` reports a final ledger: the graph's nodes, and an outside node
        that reports on ``/diagnostics`` (a block node of this package started by hand)."""
        return name not in self.outside or name in self.reports

    def diagnosed(self) -> str:
        """What the nodes' own diagnostics said about a stall, if anything."""
        said = [
            f"{name}: {report.message}"
            for name, report in self.reports.items()
            if report.level >= 2
        ]
        return "; ".join(said)

    # Results --------------------------------------------------------------------------------

    def has_ledgers(self) -> bool:
        """Whether the final report (with its energy ledger) of every node that owes one has
        come."""
        return all(
            self._phase(name) == ifc.NodePhase.FINISHED
            for name in NODE_NAMES
            if self._owes_ledger(name)
        )

    def audit(self) -> EnergyAudit | None:
        """The energy audit from the nodes' final ledgers (none in passive, or without the
        ledgers).
        """
        if not self.config.has_energy_chain or not self.has_ledgers() or self.shared_storage:
            return None
        if any(self._phase(name) != ifc.NodePhase.FINISHED for name in AUDITED_NODES):
            return None  # an outside node that keeps no ledger stands in for one of them
        linkage = self.reports["linkage_generator"].numbers
        storage = self.reports["rectifier_supercap"].numbers
        plant = self.reports["quarter_car"].numbers
        terms = {key: linkage[key] for key in linkage_generator_term_names()}
        terms.update({key: storage[key] for key in RECTIFIER_SUPERCAP_TERMS})
        mechanical_input_j, terms = with_stops(
            plant["mechanical_input_j"], terms, plant["end_stop_j"]
        )
        return EnergyAudit(
            mechanical_input_j,
            terms,
            steps=self.steps,
            engaged_steps=int(linkage["engaged_steps"]),
            end_stop_steps=int(linkage["end_stop_steps"]),
            peak_dc_current_a=linkage["peak_dc_current_a"],
            final_capacitor_voltage_v=storage["final_capacitor_voltage_v"],
            linkage_force_square_n2_s=figure(linkage, "force_square_n2_s"),
            bus_delivered_j=figure(linkage, "dc_energy_j") + figure(linkage, "dc_drawn_j"),
            bus_drawn_j=figure(linkage, "dc_drawn_j"),
        )

    def progress(self, realtime: bool) -> tuple[float, int | None]:
        """Simulated seconds every node has stepped through, and the late steps the road last
        reported (``None`` in lockstep).
        """
        done = self.counts[ifc.CHAIN[-1].name] / self.rate_hz
        road = self.reports.get("road_profile")
        late = int(road.numbers.get("late_steps", 0)) if road is not None else 0
        return done, late if realtime else None

    def run_facts(self, stepping_s: float, realtime: bool) -> dict[str, Any]:
        """How the run went: real-time factor and start-up; for ``realtime`` the road's count of
        late steps, its worst lateness and the 99th percentile of its steps' latency.
        """
        facts: dict[str, Any] = {
            "wall_s": math.nan,
            "real_time_factor": self.steps / self.rate_hz / stepping_s,
            "startup_s": self.startup_s,
        }
        if realtime:
            road = self.reports["road_profile"].numbers
            late = int(road["late_steps"])
            facts.update(
                late_steps=late,
                late_step_fraction=late / self.steps,
                worst_lateness_ms=road["worst_lateness_ms"],
                step_latency_p99_ms=road["step_latency_p99_ms"],
            )
        return facts

    def metrics(self) -> dict[str, Any]:
        """The same metrics as ``simulate`` computes, from what the graph published."""
        if self.gaps:
            collision = self.collision()
            if collision is not None:
                raise GraphCollision(collision)
            raise GraphFault(f"messages were lost on the way to the run monitor: {self.gaps[0]}")
        plant = self.reports.get("quarter_car")
        times = [
            plant.numbers[key] if plant is not None and key in plant.numbers else None
            for key in ("air_time_s", "end_stop_time_s")
        ]
        return self.values.metrics(self.audit(), *times)

    def trace(self) -> dict[str, np.ndarray]:
        """The run's signals in ``simulate``'s column names (see :meth:`StepValues.trace`)."""
        return self.values.trace()


RUN_FACTS = (
    "wall_s",
    "real_time_factor",
    "startup_s",
    "late_steps",
    "late_step_fraction",
    "worst_lateness_ms",
    "step_latency_p99_ms",
    "external_nodes",
    "scheduling",
)
"""Keys of a graph run's own facts (how it ran, not what it simulated), printed beside its
metrics; the lateness keys and ``scheduling`` (the stepping thread's policy: ``fifo 10`` or
``normal``) only for ``--realtime``, ``external_nodes`` (the blocks outside nodes stood in
for) only with ``--external``.
"""
