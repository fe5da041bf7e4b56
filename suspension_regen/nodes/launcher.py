"""``suspension-regen run``: the five block nodes as a graph, watched to the end, with the run's
metrics.

Each node runs as its own process (or, ``single_process``, all in one executor in
this process) with the resolved config as its params file. A monitor node here
subscribes to every step topic and ``/diagnostics``; once every node reports ready it
calls the road's ``~/start``, and when every topic has its messages and every node has
reported its ledger it stops the nodes (SIGINT, then SIGKILL after a grace period)
and computes the metrics from what the topics carried, as ``simulate`` does from its
trace.

Faults end the run with a message naming the node: a node process that exits, a
graph that has stalled (``nodes.liveness``: a node's process stopped, or no progress
for long while the machine ran the nodes; the first topic of the step still missing names
the node that owes it, and the nodes' own watchdogs say the same on ``/diagnostics``), or
a node that is not ready after ``STARTUP_S``. A slow machine is not a stall.
"""

from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import gc
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from suspension_regen.blocks import step_count
from suspension_regen.config import NODE_NAMES, Config
from suspension_regen.errors import GraphCollision, GraphFault, RecordingFailed
from suspension_regen.interrupts import SIGNALLED, interruptible, note_signals, noted_only
from suspension_regen.metrics import MetricsAccumulator
from suspension_regen.model.energy import (
    STORAGE_TERMS,
    EnergyAudit,
    harvester_term_names,
    shared_bus_audit,
    with_stops,
)
from suspension_regen.model.kinds import ControllerMode, Drive
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.nodes import cdr
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.environment import apply_ros_environment, ros_environment
from suspension_regen.progress import Progress
from suspension_regen.recording.bag import BagWriter
from suspension_regen.simulation import ENERGY_COLUMNS

if TYPE_CHECKING:
    from suspension_regen.nodes.block_node import BlockNode

PUBLISHED_ENERGY_COLUMNS = frozenset(
    {"commanded_force_n", "drive_mode", "linkage_force_n", "bus_power_w", "bus_voltage_v"}
    | {"bus_current_a"}
    | set(ifc.LinkageState._fields)
)
"""The energy chain's trace columns that its topics carry (the rest only ``simulate`` records)."""
PENDING_STEPS = 1024
"""Steps of values the monitor queues before it hands them to the metrics as arrays."""
STARTUP_S = 120.0
"""How long the nodes may take to become ready: on a fresh install each compiles its block's
kernels first, one process at a time (about 45 s in all on a 2-core machine), then loads them
in well under a second."""
COLLISION_CHECK_S = 0.5
"""How often the run looks for another graph in its ROS domain that collides with it."""
NEWCOMER_GRACE_S = 2.0
"""How long a running graph lets nodes of its own names under its namespace stay before it calls
it a collision: a graph started beside it finds it and stops within that."""
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
"""The node name ROS gives an endpoint discovered before its node (this run's own road among
them, for a moment): looked at again at the next check."""
STOP_GRACE_S = 1.2
"""How long a stopping node may take before it is killed (a run ends within 2 s of Ctrl-C)."""
NOTICE_S = 1.5
"""How long a fault waits for the other nodes' own reports before stopping them."""
EXIT_FAULT = 1
SHARED_MEMORY = Path("/dev/shm")


VEHICLE_MONITOR_NAMESPACE = "/vehicle"
"""Where a vehicle's run monitor and ``full_car`` node run (each corner's nodes run under the
corner's name)."""


@dataclass
class NodeReport:
    """The latest ``/diagnostics`` status of one node."""

    level: int
    message: str
    values: dict[str, str]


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
    ) -> None:
        """``keep_trace``: also keep every step's signals (memory grows with the run), for
        plots; the metrics never need them. ``clock_from``: the full name of the road that
        publishes this run's ``/clock`` when it is another corner's (a vehicle's): this monitor
        then neither takes nor records ``/clock``. ``/diagnostics`` reaches the monitors of a run
        through :func:`listen_to_diagnostics`. ``stand_ins``: for a node of the corner's own
        names, the full name of the vehicle's node that does its part instead (``quarter_car``:
        ``/vehicle/full_car``, whose reports carry each corner's ledger under the corner's name;
        ``rectifier_supercap``: the shared bus, which leaves the audit to the whole vehicle).
        """
        self.node = node
        self.recorder = recorder
        self.config = config
        self.namespace = namespace.rstrip("/")
        self.rate_hz = config["sim.rate_hz"]
        self.steps = step_count(config)
        self.columns: dict[str, np.ndarray] = {}
        self.keep_trace = keep_trace
        self.accumulator = MetricsAccumulator(config)
        self.energy_chain = config["active_controller.mode"] != ControllerMode.PASSIVE
        self._pending: dict[str, list[Any]] = {
            name: [] for name in ("road", "plant", "power", "voltage", "command", "force")
        }
        self._road_previous: tuple[float, float] | None = None
        self.masses = (config["quarter_car.body_mass_kg"], config["quarter_car.wheel_mass_kg"])
        self.counts = {topic.name: 0 for topic in ifc.STEP_TOPICS}
        self.last_step = {topic.name: -1 for topic in ifc.STEP_TOPICS}
        self.gaps: list[str] = []
        self.reports: dict[str, NodeReport] = {}
        self.progress_at = time.monotonic()
        handlers = {
            ifc.ROAD_PROFILE: self._road,
            ifc.PLANT_STATE: self._plant,
            ifc.FORCE_COMMAND: self._command,
            ifc.DRIVE_MODE: self._drive,
            ifc.LINKAGE_STATE: self._linkage,
            ifc.LINKAGE_FORCE: self._force,
            ifc.ENERGY_POWER: self._power,
            ifc.STORAGE_BUS: self._bus,
            ifc.STORAGE_STATE: self._storage,
        }
        self.handlers = handlers
        self._handlers_by_name = {topic.name: handler for topic, handler in handlers.items()}
        self.tap: Callable[[str, bytes], None] | None = None
        """Handed every step message the monitor takes, with its topic's full name (the Foxglove
        bridge of ``run --foxglove``)."""
        self.clock_from = clock_from or f"{self.namespace}/road_profile"
        self.stand_ins = {full: own for own, full in (stand_ins or {}).items()}
        self.shared_storage = "rectifier_supercap" in (stand_ins or {})
        self.watched = (
            tuple(handlers)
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
        if node is None:
            return
        from std_srvs.srv import Trigger

        if local_bus is not None:
            for topic in self.watched:
                local_bus.subscribe(topic.name, self._receiver(topic))
        else:
            self.subscriptions = [
                node.create_subscription(
                    topic.type,
                    self.absolute(topic.name),
                    self._receiver(topic),
                    ifc.STEP_QOS,
                    raw=True,
                )
                for topic in self.watched
            ]
        self.start_client = node.create_client(Trigger, f"{self.namespace}/road_profile/start")
        if recorder is not None:
            for topic in self.watched:
                recorder.add_topic(self.absolute(topic.name), topic.type)

    def absolute(self, name: str) -> str:
        """A topic's full name in this run's namespace."""
        return name if name.startswith("/") else f"{self.namespace}/{name}"

    def _receiver(self, topic: ifc.Topic) -> Any:
        name = topic.name
        full = self.absolute(name)

        def receive(data: bytes) -> None:
            self.feed(name, data)
            if self.recorder is not None:
                self.recorder.write(full, data, cdr.stamp_ns(data))
            if self.tap is not None:
                self.tap(full, data)

        return receive

    def feed(self, name: str, data: bytes) -> None:
        """Take one serialized step message: its values go into the metrics as they come."""
        step = ifc.step_of_bytes(data, self.rate_hz)
        if step != self.last_step[name] + 1:
            self.gaps.append(f"{name}: step {step} after {self.last_step[name]}")
        self.last_step[name] = step
        self.counts[name] += 1
        self.progress_at = time.monotonic()
        handler = self._handlers_by_name.get(name)
        if handler is not None:
            handler(step, data)

    def _queue(self, name: str, values: Any) -> None:
        pending = self._pending[name]
        pending.append(values)
        if len(pending) >= PENDING_STEPS:
            self._flush(name)

    def _flush(self, name: str) -> None:
        """Hand the values queued under ``name`` to the metrics as arrays."""
        pending = self._pending[name]
        if not pending:
            return
        columns = [np.array(column, dtype=float) for column in zip(*pending, strict=True)]
        pending.clear()
        acc = self.accumulator
        if name == "road":
            acc.add_road_arrays(*columns)
        elif name == "plant":
            acc.add_plant(*columns)
        elif name == "power":
            acc.add_energy(bus_power_w=columns[0])
        elif name == "voltage":
            acc.add_energy(bus_voltage_v=columns[0])
        elif name == "command":
            acc.add_energy(commanded_force_n=columns[0])
        else:
            acc.add_energy(linkage_force_n=columns[0])

    def _flush_all(self) -> None:
        """Flush what is still queued (the metrics are complete once every message is in)."""
        for name in self._pending:
            self._flush(name)

    def _column(self, name: str, per_instant: bool = False) -> np.ndarray:
        """The values under trace name ``name`` (NaN where no message gave one)."""
        column = self.columns.get(name)
        if column is None:
            column = self.columns[name] = np.full(self.steps + per_instant, np.nan)
        return column

    def _put(self, step: int, values: Mapping[str, float], per_instant: bool = False) -> None:
        """Store one message's values under their trace names."""
        for name, value in values.items():
            self._column(name, per_instant)[step] = value

    def _road(self, step: int, data: bytes) -> None:
        distance_m, height_m = ifc.road_profile_of(data)
        previous = self._road_previous
        if previous is not None and step <= self.steps:
            speed_mps = (distance_m - previous[0]) * self.rate_hz
            self._queue("road", (previous[0], previous[1], speed_mps))
        self._road_previous = (distance_m, height_m)
        if self.keep_trace:
            self._put(step, {"distance_m": distance_m, "height_m": height_m}, True)

    def _plant(self, step: int, data: bytes) -> None:
        state = ifc.plant_state_of(data, *self.masses)
        self._queue(
            "plant",
            (
                state.body_accel_mps2,
                state.wheel_accel_mps2,
                state.suspension_travel_m,
                state.tire_deflection_m,
                state.dynamic_tire_load_n,
                state.body_velocity_mps - state.wheel_velocity_mps,
            ),
        )
        if self.keep_trace:
            self._put(step, state._asdict())

    def _energy_signal(self, step: int, queued: str, column: str, value: float) -> None:
        """One of the energy chain's signals: into the metrics (and the trace, if kept)."""
        if self.energy_chain:
            self._queue(queued, (value,))
        if self.keep_trace:
            self._put(step, {column: value})

    def _command(self, step: int, data: bytes) -> None:
        self._energy_signal(step, "command", "commanded_force_n", ifc.force_of(data))

    def _drive(self, step: int, data: bytes) -> None:
        if self.keep_trace:
            self._put(step, {"drive_mode": Drive(ifc.drive_of(data)).code})

    def _linkage(self, step: int, data: bytes) -> None:
        if self.keep_trace:
            self._put(step, ifc.linkage_state_of(data)._asdict())

    def _force(self, step: int, data: bytes) -> None:
        self._energy_signal(step, "force", "linkage_force_n", ifc.force_of(data))

    def _power(self, step: int, data: bytes) -> None:
        power_w = ifc.energy_power_of(data).bus_power_w
        self._energy_signal(step, "power", "bus_power_w", power_w)

    def _bus(self, step: int, data: bytes) -> None:
        if self.keep_trace:
            bus = ifc.storage_bus_of(data)
            self._put(step, {"capacitor_voltage_v": bus.capacitor_voltage_v}, True)

    def _storage(self, step: int, data: bytes) -> None:
        voltage_v, current_a = ifc.storage_state_of(data)
        if self.energy_chain:
            self._queue("voltage", (voltage_v,))
        if self.keep_trace:
            self._put(step, {"bus_voltage_v": voltage_v, "bus_current_a": current_a})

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
          publishing one, so the running one goes on undisturbed.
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
        for info in self.node.get_publishers_info_by_topic(ifc.CLOCK.name):
            if info.node_name == UNKNOWN_NODE:
                continue
            publisher = f"{info.node_namespace.rstrip('/')}/{info.node_name}"
            if publisher != self.clock_from:
                return (
                    f"another graph publishes /clock in ROS domain {domain} ({publisher}); two"
                    f" clocks cannot share a domain: run this one with another ROS_DOMAIN_ID"
                )
        return None

    # State of the run -----------------------------------------------------------------------

    def expected(self, topic: ifc.Topic) -> int:
        """Messages a complete run carries on ``topic``."""
        return self.steps + 1 if topic.per_instant else self.steps

    def not_ready(self) -> list[str]:
        """Nodes (and the monitor's own subscriptions) not ready to start."""
        waiting = [
            name
            for name in NODE_NAMES
            if self._phase(name)
            not in (ifc.NodePhase.READY, ifc.NodePhase.RUNNING, ifc.NodePhase.FINISHED)
        ]
        if any(subscription.get_publisher_count() == 0 for subscription in self.subscriptions):
            waiting.append("run monitor (topics not matched)")
        if not self.start_client.service_is_ready():
            waiting.append("road_profile (~/start not offered)")
        return waiting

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
            if self._phase(name) != ifc.NodePhase.FINISHED:
                return name
        return "unknown"

    def diagnosed(self) -> str:
        """What the nodes' own diagnostics said about a stall, if anything."""
        said = [
            f"{name}: {report.message}"
            for name, report in self.reports.items()
            if report.level >= 2
        ]
        return "; ".join(said)

    # Results --------------------------------------------------------------------------------

    def trace(self) -> dict[str, np.ndarray]:
        """The run's signals in ``simulate``'s column names, one row per step (with
        ``keep_trace``; empty otherwise).
        """
        if not self.keep_trace:
            return {}
        n, column = self.steps, self._column
        period = 1.0 / self.rate_hz
        distance = column("distance_m", per_instant=True)
        trace = {
            "time_s": np.arange(n) * period,
            "distance_m": distance[:n],
            "height_m": column("height_m", per_instant=True)[:n],
            "speed_mps": np.diff(distance) / period,
            **{name: column(name) for name in QuarterCarState._fields},
            "actuator_force_n": column("linkage_force_n"),
        }
        if self.config["active_controller.mode"] != ControllerMode.PASSIVE:
            published = (name for name in ENERGY_COLUMNS if name in PUBLISHED_ENERGY_COLUMNS)
            trace.update({name: column(name) for name in published})
            trace["capacitor_voltage_v"] = column("capacitor_voltage_v", per_instant=True)[1:]
        return trace

    def has_ledgers(self) -> bool:
        """Whether every node's final report (with its energy ledger) has come."""
        return all(self._phase(name) == ifc.NodePhase.FINISHED for name in NODE_NAMES)

    def audit(self) -> EnergyAudit | None:
        """The energy audit from the nodes' final ledgers (none in passive, or without the
        ledgers).
        """
        if (
            self.config["active_controller.mode"] == ControllerMode.PASSIVE
            or not self.has_ledgers()
            or self.shared_storage
        ):
            return None
        linkage = self.reports["linkage_generator"].values
        storage = self.reports["rectifier_supercap"].values
        plant = self.reports["quarter_car"].values
        terms = {key: float(linkage[key]) for key in harvester_term_names()}
        terms.update({key: float(storage[key]) for key in STORAGE_TERMS})
        mechanical_input_j, terms = with_stops(
            float(plant["mechanical_input_j"]), terms, float(plant["end_stop_j"])
        )
        return EnergyAudit(
            mechanical_input_j,
            terms,
            steps=self.steps,
            engaged_steps=int(linkage["engaged_steps"]),
            end_stop_steps=int(linkage["end_stop_steps"]),
            peak_dc_current_a=float(linkage["peak_dc_current_a"]),
            final_capacitor_voltage_v=float(storage["final_capacitor_voltage_v"]),
            linkage_force_square_n2_s=float(linkage.get("force_square_n2_s", "nan")),
            bus_delivered_j=float(linkage.get("dc_energy_j", "nan"))
            + float(linkage.get("dc_drawn_j", "nan")),
            bus_drawn_j=float(linkage.get("dc_drawn_j", "nan")),
        )

    def progress(self, realtime: bool) -> tuple[float, int | None]:
        """Simulated seconds every node has stepped through, and the late steps the road last
        reported (``None`` in lockstep).
        """
        done = self.counts[ifc.CHAIN[-1].name] / self.rate_hz
        road = self.reports.get("road_profile")
        late = int(road.values.get("late_steps", "0")) if road is not None else 0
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
            road = self.reports["road_profile"].values
            late = int(road["late_steps"])
            facts.update(
                late_steps=late,
                late_step_fraction=late / self.steps,
                worst_lateness_ms=float(road["worst_lateness_ms"]),
                step_latency_p99_ms=float(road["step_latency_p99_ms"]),
            )
        return facts

    def metrics(self) -> dict[str, Any]:
        """The same metrics as ``simulate`` computes, from what the graph published."""
        if self.gaps:
            collision = self.collision()
            if collision is not None:
                raise GraphCollision(collision)
            raise GraphFault(f"messages were lost on the way to the run monitor: {self.gaps[0]}")
        self._flush_all()
        plant = self.reports.get("quarter_car")
        times = [
            float(plant.values[key]) if plant is not None and key in plant.values else None
            for key in ("air_time_s", "end_stop_time_s")
        ]
        return self.accumulator.metrics(self.audit(), *times)


RUN_FACTS = (
    "wall_s",
    "real_time_factor",
    "startup_s",
    "late_steps",
    "late_step_fraction",
    "worst_lateness_ms",
    "step_latency_p99_ms",
)
"""Keys of a graph run's own facts (how it ran, not what it simulated), printed beside its
metrics; the last four only for ``--realtime``.
"""


class BodyWatch:
    """Takes (and records) a full car's ``/vehicle/body/accel`` into its ride metrics."""

    def __init__(self, node: Any, body: Any, config: Config, recorder: Any) -> None:
        from suspension_regen.vehicle import BodyRide

        self.ride = BodyRide(body, float(config["sim.rate_hz"]))
        self.steps = step_count(config)
        self.count = 0
        self.rate_hz = float(config["sim.rate_hz"])
        self.gaps: list[str] = []
        self._pending: list[tuple[float, float, float]] = []
        self.recorder = recorder
        if recorder is not None:
            recorder.add_topic(ifc.BODY_ACCEL.name, ifc.BODY_ACCEL.type)
        if node is not None:
            node.create_subscription(
                ifc.BODY_ACCEL.type, ifc.BODY_ACCEL.name, self.receive, ifc.STEP_QOS, raw=True
            )

    def receive(self, data: bytes) -> None:
        step = ifc.step_of_bytes(data, self.rate_hz)
        if step != self.count:
            self.gaps.append(f"{ifc.BODY_ACCEL.name}: step {step} after {self.count - 1}")
        self.count += 1
        if self.recorder is not None:
            self.recorder.write(ifc.BODY_ACCEL.name, data, cdr.stamp_ns(data))
        self._pending.append(ifc.body_accel_of(data))
        if len(self._pending) >= PENDING_STEPS:
            self.flush()

    def flush(self) -> None:
        if self._pending:
            self.ride.add(np.array(self._pending))
            self._pending.clear()

    def complete(self) -> bool:
        return self.count >= self.steps


def shared_bus_metrics(monitors: list[RunMonitor]) -> dict[str, float]:
    """A shared bus's whole-vehicle audit from the corners' final reports (``{}`` until every
    corner's nodes have reported their ledgers)."""
    if not all(monitor.has_ledgers() for monitor in monitors):
        return {}
    chains = [m for m in monitors if m.config["active_controller.mode"] != ControllerMode.PASSIVE]
    if not chains:
        return {}
    linkages = [monitor.reports["linkage_generator"].values for monitor in chains]
    plants = [monitor.reports["quarter_car"].values for monitor in chains]
    storage = chains[0].reports["rectifier_supercap"].values
    audit = shared_bus_audit(
        [float(plant["mechanical_input_j"]) for plant in plants],
        [{key: float(linkage[key]) for key in harvester_term_names()} for linkage in linkages],
        [float(plant["end_stop_j"]) for plant in plants],
        {key: float(storage[key]) for key in STORAGE_TERMS},
        chains[0].steps,
        sum(int(linkage["engaged_steps"]) for linkage in linkages),
        sum(int(linkage["end_stop_steps"]) for linkage in linkages),
        max(float(linkage["peak_dc_current_a"]) for linkage in linkages),
        float(storage["final_capacitor_voltage_v"]),
    )
    return {"vehicle.energy_balance_error": audit.relative_error}


def vehicle_stand_ins(body: bool, shared_bus: bool) -> dict[str, str]:
    """The corners' nodes that a vehicle's own nodes under ``/vehicle`` replace, with the full
    name of each replacement: a body's ``full_car`` for the plants, a shared bus's one
    ``rectifier_supercap`` for the buses (``RunMonitor``'s ``stand_ins``)."""
    stand_ins = {}
    if body:
        stand_ins["quarter_car"] = f"{VEHICLE_MONITOR_NAMESPACE}/full_car"
    if shared_bus:
        stand_ins["rectifier_supercap"] = f"{VEHICLE_MONITOR_NAMESPACE}/rectifier_supercap"
    return stand_ins


def listen_to_diagnostics(node: Any, monitors: list[RunMonitor], recorder: Any) -> None:
    """One ``/diagnostics`` subscription for every monitor of the run, recorded once: each
    monitor keeps the statuses of its own namespace's nodes."""
    if recorder is not None:
        recorder.add_topic(
            ifc.DIAGNOSTICS.name, ifc.DIAGNOSTICS.type, transient_local=False, depth=100
        )

    def receive(message: Any) -> None:
        if recorder is not None:
            from rclpy.serialization import serialize_message

            data = serialize_message(message)
            recorder.write(ifc.DIAGNOSTICS.name, data, cdr.stamp_ns(data))
        for monitor in monitors:
            monitor.feed_diagnostics(message)

    node.create_subscription(
        ifc.DIAGNOSTICS.type, ifc.DIAGNOSTICS.name, receive, ifc.DIAGNOSTICS_QOS
    )


def process_age_s() -> float:
    """Seconds since this process was started (by the kernel's count, from the command on)."""
    with open("/proc/self/stat") as stat:
        started_ticks = int(stat.read().rsplit(")", 1)[1].split()[19])
    return time.clock_gettime(time.CLOCK_BOOTTIME) - started_ticks / os.sysconf("SC_CLK_TCK")


@dataclass(frozen=True)
class GraphRun:
    """What a graph run leaves: the metrics, the signals, the config, and how it ran.

    ``wall_s`` is the stepping alone (first step to last); ``facts`` holds the run facts
    (``RUN_FACTS``), ``wall_s`` there being the whole run from the command on.
    """

    config: Config
    metrics: dict[str, Any]
    trace: dict[str, np.ndarray]
    wall_s: float
    facts: dict[str, Any] = field(default_factory=dict)


def _prepare_child() -> None:
    """In a node's process before it starts: the default reaction to SIGINT and SIGTERM whatever
    the launcher inherited (a background job of a shell ignores SIGINT), and SIGTERM when the
    launcher dies, so no node outlives it.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    libc = ctypes.CDLL("libc.so.6", use_errno=True)
    libc.prctl(1, signal.SIGTERM)


def node_arguments(
    node: str, params_file: Path, namespace: str, realtime: bool, clock: bool = True
) -> list[str]:
    """The ROS arguments of one block node of a corner: its params file and namespace (and the
    road's start, pace and clock), on its command line or, in one process, as its own."""
    arguments = ["--ros-args", "--params-file", str(params_file), "-r", f"__ns:={namespace}"]
    if node == "road_profile":
        arguments += [
            "-p",
            "autostart:=false",
            "-p",
            f"realtime:={'true' if realtime else 'false'}",
        ]
        if not clock:
            arguments += ["-p", "publish_clock:=false"]
    return arguments


def node_command(
    node: str, params_file: Path, namespace: str, realtime: bool, clock: bool = True
) -> list[str]:
    """The command line that starts one block node under ``namespace``."""
    return [
        sys.executable,
        "-m",
        f"suspension_regen.nodes.{node}",
        *node_arguments(node, params_file, namespace, realtime, clock),
    ]


def vehicle_node_arguments(params_file: Path, vehicle_file: Path | None = None) -> list[str]:
    """The ROS arguments of a node of the whole vehicle (the full car's: with its description)."""
    arguments = [
        "--ros-args",
        "--params-file",
        str(params_file),
        "-r",
        f"__ns:={VEHICLE_MONITOR_NAMESPACE}",
    ]
    return arguments + ([] if vehicle_file is None else ["-p", f"vehicle_file:={vehicle_file}"])


@dataclass(frozen=True)
class Corner:
    """One quarter car's graph of five nodes in a run: its namespace and config. ``clock``: its
    road publishes ``/clock`` (one corner of a vehicle does, for every corner)."""

    namespace: str
    config: Config
    clock: bool = True


class _Children:
    """The node processes of a multi-process run (none until :meth:`start`)."""

    def __init__(self) -> None:
        self.processes: dict[str, subprocess.Popen[bytes]] = {}

    def start(
        self,
        params_file: Path,
        corner: Corner,
        realtime: bool,
        full_names: bool,
        nodes: tuple[str, ...] = NODE_NAMES,
    ) -> None:
        """Start one process per node of ``corner`` (of ``nodes``), each registered as soon as it
        exists (under its full name when the run has several corners)."""
        environment = ros_environment()
        for node in nodes:
            name = f"{corner.namespace}/{node}" if full_names else node
            self.processes[name] = subprocess.Popen(
                node_command(node, params_file, corner.namespace, realtime, corner.clock),
                env=environment,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
                preexec_fn=_prepare_child,  # noqa: PLW1509 - no locks taken
            )

    def start_vehicle_node(
        self, module: str, params_file: Path, vehicle_file: Path | None = None
    ) -> None:
        """Start a node of the whole vehicle under ``/vehicle`` (``full_car``: the plant of its
        four corners; ``shared_bus``: their one bus)."""
        self.processes[f"{VEHICLE_MONITOR_NAMESPACE}/{module}"] = subprocess.Popen(
            [
                sys.executable,
                "-m",
                f"suspension_regen.nodes.{module}",
                *vehicle_node_arguments(params_file, vehicle_file),
            ],
            env=ros_environment(),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            preexec_fn=_prepare_child,  # noqa: PLW1509 - no locks taken
        )

    def check(self) -> None:
        for node, process in self.processes.items():
            status = process.poll()
            if status is not None:
                error = (
                    (process.stderr.read().decode(errors="replace").strip().splitlines() or [""])[
                        -1
                    ]
                    if process.stderr
                    else ""
                )
                how = (
                    f"was killed by signal {-status}"
                    if status < 0
                    else f"exited with status {status}"
                )
                raise GraphFault(
                    f"node {node} (pid {process.pid}) {how}" + (f": {error}" if error else "")
                )

    def stop(self, meanwhile: Callable[[], None] | None = None) -> bool:
        """Ask every node to stop (SIGINT), run ``meanwhile`` (the launcher's own closing, while
        the nodes tear down their DDS participants on the other cores), kill the nodes still there
        ``STOP_GRACE_S`` after the signal; returns whether any had to be killed (they leave shared
        memory behind).
        """
        for process in self.processes.values():
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
        deadline = time.monotonic() + STOP_GRACE_S
        try:
            if meanwhile is not None:
                meanwhile()
        finally:
            killed = self._reap(deadline)
        return killed

    def _reap(self, deadline: float) -> bool:
        """Wait for every node until ``deadline``, kill those still there; whether any was."""
        killed = False
        for process in self.processes.values():
            try:
                process.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
                killed = True
            if process.stderr is not None:
                process.stderr.close()
        return killed


def run_info(config: Config, namespace: str) -> dict[str, str]:
    """What a recording stores to be re-run: the resolved config, seed, namespace, package
    version.
    """
    from suspension_regen import __version__

    return {
        "config": yaml.safe_dump(config.to_params_file(), sort_keys=False),
        "seed": str(config["road_profile.seed"]),
        "namespace": namespace,
        "rate_hz": repr(config["sim.rate_hz"]),
        "steps": str(step_count(config)),
        "package_version": __version__,
    }


def vehicle_run_info(
    corners: list[Corner], body: Any = None, shared_bus: bool = False
) -> dict[str, str]:
    """A vehicle recording's run info: the first corner's, as for one corner (so that tools that
    read one corner find it), under ``vehicle`` every corner's namespace and config, and under
    ``body`` the full car's body (when it has one), ``storage_bus: shared`` for one bus."""
    info = run_info(corners[0].config, corners[0].namespace)
    if body is not None:
        info["body"] = _plain_yaml(dataclasses.asdict(body))
    if shared_bus:
        info["storage_bus"] = "shared"
    info["vehicle"] = _plain_yaml(
        {
            corner.namespace.strip("/"): {
                "namespace": corner.namespace,
                "config": corner.config.to_params_file(),
            }
            for corner in corners
        }
    )
    return info


class _NoAliases(yaml.SafeDumper):
    """YAML without anchors: rcl's params-file parser refuses aliases (corners share values)."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def _plain_yaml(document: dict[str, Any]) -> str:
    return yaml.dump(document, Dumper=_NoAliases, sort_keys=False)


def run_graph(
    config: Config,
    namespace: str = ifc.DEFAULT_NAMESPACE,
    realtime: bool = False,
    single_process: bool = False,
    record: Path | None = None,
    progress: Progress | None = None,
    foxglove_port: int | None = None,
) -> GraphRun:
    """Run the graph on ``config`` to the end and return its metrics; with ``record``, write the
    run's bag there; ``progress`` follows the steps done (and, in real time, the late ones);
    with ``foxglove_port``, serve the graph's topics to Foxglove there while it runs.

    Raises:
        GraphFault: a node died, stalled or never became ready (the message names it).
        ConfigError: a node refused its parameters (single process).
        KeyboardInterrupt: on Ctrl-C or SIGTERM, after every node has been stopped.
    """
    corner = Corner(namespace, config)
    (outcome,) = run_corners(
        [corner], namespace, realtime, single_process, record, progress, foxglove_port
    )
    return outcome


@dataclass(frozen=True)
class VehicleRun:
    """A vehicle graph's run: each corner's, and its body's ride (``vehicle.BODY_METRICS``, with a
    body)."""

    corners: dict[str, GraphRun]
    vehicle_metrics: dict[str, float]
    """The body's ride, and a shared bus's whole-vehicle audit."""


def run_vehicle_graph(
    corners: dict[str, Config],
    body: Any = None,
    realtime: bool = False,
    single_process: bool = False,
    record: Path | None = None,
    progress: Progress | None = None,
    shared_bus: bool = False,
) -> VehicleRun:
    """A vehicle's corners as one graph (``run --vehicle``): each corner's nodes under
    ``/CORNER``, the first corner's road the one ``/clock``, one monitor and one bag for them
    all. With a ``body`` (``model.full_car.BodyParameters``) one ``full_car`` node under
    ``/vehicle`` is every corner's plant, and with ``shared_bus`` one ``rectifier_supercap``
    there is every corner's bus (the audit then the whole vehicle's). Raises as
    :func:`run_graph`."""
    names = list(corners)
    vehicle_metrics: dict[str, float] = {}
    runs = run_corners(
        [Corner(f"/{name}", corners[name], clock=name == names[0]) for name in names],
        VEHICLE_MONITOR_NAMESPACE,
        realtime,
        single_process,
        record,
        progress,
        body=body,
        vehicle_metrics=vehicle_metrics,
        shared_bus=shared_bus,
    )
    return VehicleRun(dict(zip(names, runs, strict=True)), vehicle_metrics)


def run_corners(
    corners: list[Corner],
    monitor_namespace: str,
    realtime: bool,
    single_process: bool,
    record: Path | None,
    progress: Progress | None,
    foxglove_port: int | None = None,
    body: Any = None,
    vehicle_metrics: dict[str, float] | None = None,
    shared_bus: bool = False,
) -> list[GraphRun]:
    """Run the graphs of ``corners`` together to the end (the one of :func:`run_graph` and
    :func:`run_vehicle_graph`), the run monitor under ``monitor_namespace``; what only the whole
    vehicle has (a body's ride, a shared bus's audit) goes into ``vehicle_metrics``."""
    with interruptible():
        apply_ros_environment()
        with tempfile.TemporaryDirectory(prefix="suspension-regen-run-") as scratch:
            params_files = []
            for index, corner in enumerate(corners):
                params_files.append(Path(scratch) / f"params_{index}.yaml")
                params_files[-1].write_text(_plain_yaml(corner.config.to_params_file()))
            vehicle_file = None
            if body is not None:
                from suspension_regen.nodes.full_car import write_vehicle_file

                vehicle_file = Path(scratch) / "vehicle.yaml"
                write_vehicle_file(
                    vehicle_file,
                    body,
                    {c.namespace.strip("/"): c.config.to_params_file() for c in corners},
                )
            return _run_corners(
                corners,
                params_files,
                monitor_namespace,
                realtime,
                single_process,
                record,
                progress,
                foxglove_port,
                body,
                vehicle_file,
                vehicle_metrics if vehicle_metrics is not None else {},
                shared_bus,
            )


def _run_corners(
    corners: list[Corner],
    params_files: list[Path],
    monitor_namespace: str,
    realtime: bool,
    single_process: bool,
    record: Path | None,
    progress: Progress | None,
    foxglove_port: int | None,
    body: Any,
    vehicle_file: Path | None,
    vehicle_metrics: dict[str, float],
    shared_bus: bool,
) -> list[GraphRun]:
    """:func:`run_corners` once its signal handlers and params file are in place: whatever
    happens from here on, every node is stopped and the bag closed before it returns or raises.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.signals import SignalHandlerOptions

    from suspension_regen.nodes.block_node import LocalBus
    from suspension_regen.nodes.liveness import StallWatch
    from suspension_regen.nodes.spinning import SliceSpinner

    clock_from = next(f"{corner.namespace}/road_profile" for corner in corners if corner.clock)
    context = rclpy.Context()
    children = _Children()
    recorder: BagWriter | None = None
    executor: Any = None
    nodes: list[Any] = []
    interrupted = faulted = False
    spinner: SliceSpinner | None = None
    beside = contextlib.ExitStack()
    monitors: list[RunMonitor] = []
    stand_ins = vehicle_stand_ins(body is not None, shared_bus)
    node_names = tuple(name for name in NODE_NAMES if name not in stand_ins)
    try:
        rclpy.init(
            args=["suspension-regen"],
            context=context,
            signal_handler_options=SignalHandlerOptions.NO,
        )
        if record is not None:
            info = (
                run_info(corners[0].config, corners[0].namespace)
                if len(corners) == 1
                else vehicle_run_info(corners, body, shared_bus)
            )
            recorder = BagWriter(record, info)
        executor = EventsExecutor(context=context)
        monitor_node = rclpy.create_node(
            "run_monitor", namespace=monitor_namespace, context=context
        )
        nodes.append(monitor_node)
        buses = [LocalBus() if single_process else None for _ in corners]
        for corner, bus in zip(corners, buses, strict=True):
            monitors.append(
                RunMonitor(
                    monitor_node,
                    corner.config,
                    corner.namespace,
                    recorder,
                    local_bus=bus,
                    clock_from=None if corner.clock else clock_from,
                    stand_ins=stand_ins,
                )
            )
        listen_to_diagnostics(monitor_node, monitors, recorder)
        body_watch = None
        if body is not None:
            body_watch = BodyWatch(monitor_node, body, corners[0].config, recorder)
        if foxglove_port is not None:
            from suspension_regen.nodes.foxglove_bridge import embedded_bridge

            (monitor,) = monitors
            fed = [monitor.absolute(topic.name) for topic in monitor.watched]
            bridge_node, bridge = beside.enter_context(
                embedded_bridge(context, foxglove_port, monitor.namespace, fed)
            )
            executor.add_node(bridge_node)
            monitor.tap = bridge.feed
        for corner, bus, params_file in zip(corners, buses, params_files, strict=True):
            if bus is not None:
                made = len(nodes)
                nodes.extend(  # one by one: each made before an interrupt is destroyed
                    node_class(
                        shared_values=corner.config.values,
                        local_bus=bus,
                        context=context,
                        cli_args=node_arguments(
                            node_class.block, params_file, corner.namespace, realtime, corner.clock
                        ),
                    )
                    for node_class in block_node_classes()
                    if node_class.block in node_names
                )
                bus.attach(nodes[made])  # its resume timers on the corner's own clock
            else:
                children.start(params_file, corner, realtime, len(corners) > 1, node_names)
        from suspension_regen.nodes.full_car import FullCarNode, RoutedBus
        from suspension_regen.nodes.shared_bus import SharedBusNode

        vehicle_nodes: list[tuple[type[BlockNode], str, Path | None]] = []
        if vehicle_file is not None:
            vehicle_nodes.append((FullCarNode, "full_car", vehicle_file))
        if shared_bus:
            vehicle_nodes.append((SharedBusNode, "shared_bus", None))
        for node_class, module, description in vehicle_nodes:
            if single_process:
                routed = RoutedBus(
                    {corner.namespace: bus for corner, bus in zip(corners, buses, strict=True)}
                )
                nodes.append(
                    node_class(
                        shared_values=corners[0].config.values,
                        local_bus=routed,
                        context=context,
                        cli_args=vehicle_node_arguments(params_files[0], description),
                    )
                )
            else:
                children.start_vehicle_node(module, params_files[0], description)
        for node in nodes:
            executor.add_node(node)
        spinner = SliceSpinner(executor, monitor_node)
        watch = StallWatch(children.processes)
        gc.freeze()  # what start-up built stays: full collections no longer pause the steps
        began = time.monotonic()
        started_at = 0.0
        checked_at = began
        with noted_only(wake=spinner.end_slice):
            while not all(monitor.complete() for monitor in monitors) or (
                body_watch is not None and not body_watch.complete()
            ):
                if SIGNALLED.is_set():
                    raise KeyboardInterrupt
                spinner.spin_slice()
                children.check()
                if time.monotonic() - checked_at >= COLLISION_CHECK_S:
                    checked_at = time.monotonic()
                    for monitor in monitors:
                        collision = monitor.collision()
                        if collision is not None:
                            raise GraphCollision(collision)
                for node in nodes:
                    failure = getattr(node, "failure", None)
                    if failure is not None:
                        raise failure
                if recorder is not None:
                    recorder.flush_if_due()
                    if recorder.failure is not None:
                        raise recorder.failure
                if progress is not None:
                    done = min(monitor.progress(realtime)[0] for monitor in monitors)
                    progress.update(done, monitors[0].progress(realtime)[1])
                now = time.monotonic()
                if not monitors[0].started:
                    waiting = [
                        waits if len(monitors) == 1 else f"{monitor.namespace}: {waits}"
                        for monitor in monitors
                        for waits in monitor.not_ready()
                    ]
                    if not waiting:
                        for monitor in monitors:
                            monitor.start()
                        started_at = now
                    elif now - began > STARTUP_S:
                        raise GraphFault(f"not ready after {STARTUP_S:g} s: {', '.join(waiting)}")
                else:
                    for key, monitor in enumerate(monitors):
                        stall = (
                            None
                            if monitor.complete()
                            else watch.stalled(key, monitor.progress_at, now)
                        )
                        if stall is not None:
                            waited_s, stopped = stall
                            culprit = monitor.stalled_node()
                            where = stopped or (
                                culprit if len(monitors) == 1 else monitor.absolute(culprit)
                            )
                            raise GraphFault(
                                f"node {where} stopped publishing: no progress for {waited_s:.1f} s"
                            )
        wall_s = time.monotonic() - started_at
        if body_watch is not None:
            if body_watch.gaps:
                raise GraphFault(
                    f"messages were lost on the way to the run monitor: {body_watch.gaps[0]}"
                )
            body_watch.flush()
            vehicle_metrics.update(body_watch.ride.metrics())
        if shared_bus:
            vehicle_metrics.update(shared_bus_metrics(monitors))
        outcomes = [
            GraphRun(
                config=corner.config,
                metrics=monitor.metrics(),
                trace=monitor.trace(),
                wall_s=wall_s,
                facts=monitor.run_facts(wall_s, realtime),
            )
            for corner, monitor in zip(corners, monitors, strict=True)
        ]
    except (GraphCollision, RecordingFailed):
        faulted = True
        raise
    except GraphFault as fault:
        faulted = True
        seen = next((m.seen_collision for m in monitors if m.seen_collision is not None), None)
        if seen is not None:
            raise GraphCollision(seen) from None
        said = _what_the_nodes_say(spinner, monitors)
        raise GraphFault(f"{fault}{said}") from None
    except (ExternalShutdownException, KeyboardInterrupt):
        interrupted = True
    finally:
        note_signals()  # a signal while stopping is kept for after: the run ends as interrupted
        killed = children.stop(recorder.close if recorder is not None else None)
        if executor is not None:
            executor.shutdown()
        beside.close()
        for node in nodes:
            node.destroy_node()
        if context.ok():
            rclpy.shutdown(context=context)
        if faulted or killed:
            remove_stale_shared_memory()
    if interrupted or SIGNALLED.is_set():
        SIGNALLED.clear()
        raise KeyboardInterrupt
    if recorder is not None and recorder.failure is not None:  # in closing the bag
        raise recorder.failure
    for outcome in outcomes:
        outcome.facts["wall_s"] = process_age_s()
    return outcomes


def remove_stale_shared_memory(directory: Path = SHARED_MEMORY) -> list[str]:
    """Remove the Fast DDS shared-memory files whose owner died (a killed node leaves them).

    Every segment ``fastrtps_*`` has a lock file ``*_el`` its live owners hold; one that
    can be locked has none left, so the segment, its lock and its port mutex go. A
    segment with no lock file at all (a port the survivors opened to reach the dead
    node) has no listener either and goes too. Returns the names removed.
    """
    import fcntl

    removed: list[str] = []
    if not directory.is_dir():
        return removed
    for lock in sorted(directory.glob("fastrtps_*_el")):
        try:
            handle = os.open(lock, os.O_RDWR)
        except OSError:
            continue
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(handle)
            continue
        base = lock.name.removesuffix("_el")
        for name in (base, f"sem.{base}_mutex", lock.name):
            try:
                (directory / name).unlink()
                removed.append(name)
            except FileNotFoundError:
                pass
        os.close(handle)
    for segment in sorted(directory.glob("fastrtps_*")):
        if segment.name.endswith("_el") or (directory / f"{segment.name}_el").exists():
            continue
        for path in (segment, directory / f"sem.{segment.name}_mutex"):
            try:
                path.unlink()
                removed.append(path.name)
            except FileNotFoundError:
                pass
    return removed


def _what_the_nodes_say(spinner: Any, monitors: list[RunMonitor]) -> str:
    """Give the surviving nodes' watchdogs a moment to report, and quote what they said."""
    if not monitors or spinner is None:
        return ""

    def said() -> str:
        return "; ".join(text for monitor in monitors if (text := monitor.diagnosed()))

    deadline = time.monotonic() + NOTICE_S
    while time.monotonic() < deadline and not said():
        spinner.spin_slice()
    return f"; /diagnostics: {said()}" if said() else ""


def block_node_classes() -> list[type[BlockNode]]:
    """The five block node classes, in the schema's node order."""
    from suspension_regen.nodes.active_controller import ActiveControllerNode
    from suspension_regen.nodes.linkage_generator import LinkageGeneratorNode
    from suspension_regen.nodes.quarter_car import QuarterCarNode
    from suspension_regen.nodes.rectifier_supercap import RectifierSupercapNode
    from suspension_regen.nodes.road_profile import RoadProfileNode

    classes = {
        "road_profile": RoadProfileNode,
        "quarter_car": QuarterCarNode,
        "linkage_generator": LinkageGeneratorNode,
        "rectifier_supercap": RectifierSupercapNode,
        "active_controller": ActiveControllerNode,
    }
    return [classes[name] for name in NODE_NAMES]


__all__ = ["GraphRun", "RunMonitor", "VehicleRun", "run_graph", "run_vehicle_graph"]
