"""``suspension-regen run``: the five block nodes as a graph, watched to the end, with the run's
metrics.

The nodes run in one executor in this process (``single_process``, the default: the mode that
holds real time at 1 kHz on two cores), or each as its own process, with the resolved config as
their params file. A monitor node here
subscribes to every step topic and ``/diagnostics``; once every node reports ready it
calls the road's ``~/start``, and when every topic has its messages and every node has
reported its ledger it stops the nodes (SIGINT, then SIGKILL after a grace period)
and computes the metrics from what the topics carried, as ``simulate`` does from its
trace.

Faults end the run with a message naming the node: a node process that exits, a
graph that has stalled (``graph.liveness``: a node's process stopped, or no progress
for long while the machine ran the nodes; the first topic of the step still missing names
the node that owes it, and the nodes' own watchdogs say the same on ``/diagnostics``), or
a node that is not ready after ``STARTUP_S``. A slow machine is not a stall.
"""

from __future__ import annotations

import contextlib
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from suspension_regen.collection import StepCollector
from suspension_regen.config import NODE_NAMES, Config
from suspension_regen.errors import GraphCollision, GraphFault, RecordingFailed
from suspension_regen.graph.diagnostics import listen_to_diagnostics, what_the_nodes_say
from suspension_regen.graph.launched import Launched
from suspension_regen.graph.monitor import COLLISION_CHECK_S, RunMonitor
from suspension_regen.graph.processes import (
    NO_OUTSIDE_NODES,
    VEHICLE_MONITOR_NAMESPACE,
    Corner,
    OutsideNodes,
    process_age_s,
)
from suspension_regen.graph.run_info import plain_yaml, run_info, vehicle_run_info
from suspension_regen.graph.scheduling import NORMAL, normal_policy, realtime_policy
from suspension_regen.graph.start_nodes import start_block_nodes, start_vehicle_nodes
from suspension_regen.graph.vehicle_audit import BodyWatch, shared_bus_metrics, vehicle_stand_ins
from suspension_regen.interrupts import SIGNALLED, interruptible, noted_only
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.environment import apply_ros_environment
from suspension_regen.progress import Progress
from suspension_regen.recording.bag import BagWriter

STARTUP_S = 120.0
"""How long the nodes may take to become ready: on a fresh install each compiles its block's
kernels first, one process at a time (about 45 s in all on a 2-core machine), then loads them
in well under a second."""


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


def run_graph(
    config: Config,
    namespace: str = ifc.DEFAULT_NAMESPACE,
    realtime: bool = False,
    single_process: bool = True,
    record: Path | None = None,
    progress: Progress | None = None,
    foxglove_port: int | None = None,
    outside: OutsideNodes = NO_OUTSIDE_NODES,
) -> GraphRun:
    """Run the graph on ``config`` to the end and return its metrics; with ``record``, write the
    run's bag there; ``progress`` follows the steps done (and, in real time, the late ones);
    with ``foxglove_port``, serve the graph's topics to Foxglove there while it runs; the blocks
    of ``outside`` are not started: nodes outside the graph stand in for them.

    Raises:
        GraphFault: a node died, stalled or never became ready (the message names it).
        ConfigError: a node refused its parameters (single process).
        KeyboardInterrupt: on Ctrl-C or SIGTERM, after every node has been stopped.
    """
    corner = Corner(namespace, config)
    (outcome,) = run_corners(
        [corner],
        namespace,
        realtime,
        single_process,
        record,
        progress,
        foxglove_port,
        outside=outside,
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
    single_process: bool = True,
    record: Path | None = None,
    progress: Progress | None = None,
    shared_bus: bool = False,
    outside: OutsideNodes = NO_OUTSIDE_NODES,
) -> VehicleRun:
    """A vehicle's corners as one graph (``run --vehicle``): each corner's nodes under
    ``/CORNER``, the first corner's road the one ``/clock``, one monitor and one bag for them
    all. With a ``body`` (``model.full_car.BodyParameters``) one ``full_car`` node under
    ``/vehicle`` is every corner's plant, and with ``shared_bus`` one ``rectifier_supercap``
    there is every corner's bus (the audit then the whole vehicle's). ``outside``: the corners'
    blocks that nodes outside the graph stand in for (``CORNER/BLOCK``, ``*/BLOCK``). Raises as
    :func:`run_graph`."""
    names = list(corners)
    vehicle_metrics: dict[str, float] = {}
    runs = run_corners(
        [
            Corner(f"/{name}", corners[name], clock=name == names[0], full_car=body is not None)
            for name in names
        ],
        VEHICLE_MONITOR_NAMESPACE,
        realtime,
        single_process,
        record,
        progress,
        body=body,
        vehicle_metrics=vehicle_metrics,
        shared_bus=shared_bus,
        outside=outside,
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
    outside: OutsideNodes = NO_OUTSIDE_NODES,
) -> list[GraphRun]:
    """Run the graphs of ``corners`` together to the end (the one of :func:`run_graph` and
    :func:`run_vehicle_graph`), the run monitor under ``monitor_namespace``; what only the whole
    vehicle has (a body's ride, a shared bus's audit) goes into ``vehicle_metrics``. A one-process
    real-time run steps on a real-time scheduling policy where permitted (``graph.scheduling``),
    and every real-time run says which policy it had (``scheduling``)."""
    policy = realtime_policy() if realtime and single_process else NORMAL
    try:
        with interruptible():
            apply_ros_environment()
            with tempfile.TemporaryDirectory(prefix="suspension-regen-run-") as scratch:
                params_files = []
                for index, corner in enumerate(corners):
                    params_files.append(Path(scratch) / f"params_{index}.yaml")
                    params_files[-1].write_text(plain_yaml(corner.config.to_params_file()))
                vehicle_file = None
                if body is not None:
                    from suspension_regen.nodes.full_car import write_vehicle_file

                    vehicle_file = Path(scratch) / "vehicle.yaml"
                    write_vehicle_file(
                        vehicle_file,
                        body,
                        {c.namespace.strip("/"): c.config.to_params_file() for c in corners},
                    )
                outcomes = _run_corners(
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
                    outside,
                )
    finally:
        if policy != NORMAL:
            normal_policy()
    if realtime:
        for outcome in outcomes:
            outcome.facts["scheduling"] = policy
    return outcomes


def _recorder(
    record: Path | None, corners: list[Corner], body: Any, shared_bus: bool
) -> BagWriter | None:
    """The bag the run records in (``None`` without one), its run-info record written."""
    if record is None:
        return None
    info = (
        run_info(corners[0].config, corners[0].namespace)
        if len(corners) == 1
        else vehicle_run_info(corners, body, shared_bus)
    )
    return BagWriter(record, info)


def _raise_on_faults(
    monitors: list[RunMonitor],
    nodes: list[Any],
    recorder: BagWriter | None,
    checking_collisions: bool,
) -> None:
    """A colliding graph or an outside node publishing the wrong type (when
    ``checking_collisions``), a composed node's failure, or the recorder's, raised."""
    if checking_collisions:
        for monitor in monitors:
            collision = monitor.collision()
            if collision is not None:
                raise GraphCollision(collision)
            wrong_type = monitor.outside_type_breach() if monitor.outside else None
            if wrong_type is not None:
                raise GraphFault(wrong_type)
    for node in nodes:
        failure = getattr(node, "failure", None)
        if failure is not None:
            raise failure
    if recorder is not None:
        recorder.flush_if_due()
        if recorder.failure is not None:
            raise recorder.failure


def _start_when_ready(
    monitors: list[RunMonitor], began: float, now: float, outside: OutsideNodes
) -> bool:
    """Start every corner's road once every node is ready; whether it started. A node not ready
    after ``STARTUP_S`` is a fault naming it, and so is an outside node whose topics have no
    publisher after ``outside.timeout_s``."""
    if outside.blocks and now - began > outside.timeout_s:
        missing = [topic for monitor in monitors for topic in monitor.outside_missing()]
        if missing:
            raise GraphFault(
                f"no outside node for {', '.join(sorted(outside.blocks))} after"
                f" {outside.timeout_s:g} s: nothing publishes {', '.join(missing)} (the stepping"
                " contract: docs/outside_nodes.md)"
            )
    waiting = [
        waits if len(monitors) == 1 else f"{monitor.namespace}: {waits}"
        for monitor in monitors
        for waits in monitor.not_ready()
    ]
    if not waiting:
        for monitor in monitors:
            monitor.start()
        return True
    if now - began > STARTUP_S:
        raise GraphFault(f"not ready after {STARTUP_S:g} s: {', '.join(waiting)}")
    return False


def _raise_on_stall(monitors: list[RunMonitor], watch: Any, now: float) -> None:
    """A corner without progress for longer than the stall rule allows, as a fault naming the
    node that owes the next step (or the process that stopped)."""
    from suspension_regen.graph.liveness import EVIDENCE_S

    for key, monitor in enumerate(monitors):
        if monitor.outside and not monitor.complete() and now - monitor.progress_at >= EVIDENCE_S:
            culprit = monitor.stalled_node()
            # a node stopped halfway through a publication may have reached some readers and not
            # others: a stopped outside node is named even where an inside one waits
            evidence = next(
                filter(None, map(monitor.outside_evidence, sorted(monitor.outside))), None
            )
            if culprit in monitor.outside or evidence is not None:
                outside_stall = watch.outside_stalled(monitor.progress_at, now, evidence)
                if outside_stall is not None:
                    waited_s, said = outside_stall
                    said = said or f"{monitor.outside_label(culprit)} stopped publishing"
                    raise GraphFault(f"{said}: no progress for {waited_s:.1f} s")
                continue
        stall = None if monitor.complete() else watch.stalled(key, monitor.progress_at, now)
        if stall is not None and monitor.gaps:
            raise GraphFault(f"messages were lost on the way to the run monitor: {monitor.gaps[0]}")
        if stall is not None:
            waited_s, stopped = stall
            culprit = monitor.stalled_node()
            where = stopped or (culprit if len(monitors) == 1 else monitor.absolute(culprit))
            raise GraphFault(f"node {where} stopped publishing: no progress for {waited_s:.1f} s")


def _step_to_the_end(
    monitors: list[RunMonitor],
    body_watch: Any,
    spinner: Any,
    launched: Launched,
    progress: Progress | None,
    realtime: bool,
    outside: OutsideNodes,
) -> float:
    """Spin the run until every topic has its messages, watching for faults, starting the roads
    once every node is ready; returns when stepping began (``time.monotonic``)."""
    children, nodes, recorder = launched.children, launched.nodes, launched.recorder
    from suspension_regen.graph.liveness import StallWatch

    watch = StallWatch(children.processes)
    collector = StepCollector()
    collector.start()
    began = time.monotonic()
    started_at = 0.0
    checked_at = began
    with noted_only(wake=spinner.end_slice), contextlib.ExitStack() as stack:
        stack.callback(collector.stop)
        while not all(monitor.complete() for monitor in monitors) or (
            body_watch is not None and not body_watch.complete()
        ):
            if SIGNALLED.is_set():
                raise KeyboardInterrupt
            spinner.spin_slice()
            for monitor in monitors:
                if monitor.outside_fault is not None:
                    raise GraphFault(monitor.outside_fault)
            collector.tick()
            children.check()
            checking = time.monotonic() - checked_at >= COLLISION_CHECK_S
            if checking:
                checked_at = time.monotonic()
            _raise_on_faults(monitors, nodes, recorder, checking)
            if progress is not None:
                done = min(monitor.progress(realtime)[0] for monitor in monitors)
                progress.update(done, monitors[0].progress(realtime)[1])
            now = time.monotonic()
            if not monitors[0].started:
                launched.lifecycle.tick()
                if _start_when_ready(monitors, began, now, outside):
                    started_at = now
                    collector.settled()
            else:
                _raise_on_stall(monitors, watch, now)
    return started_at


def _serve_foxglove(
    beside: contextlib.ExitStack, context: Any, executor: Any, port: int, monitors: list[RunMonitor]
) -> None:
    """Serve the one corner's topics to Foxglove from this process, fed by its run monitor."""
    from suspension_regen.nodes.foxglove_bridge import embedded_bridge

    (monitor,) = monitors
    fed = [monitor.absolute(topic.name) for topic in monitor.watched]
    bridge_node, bridge = beside.enter_context(
        embedded_bridge(context, port, monitor.namespace, fed)
    )
    executor.add_node(bridge_node)
    monitor.tap = bridge.feed


def _body_ride(body_watch: BodyWatch) -> dict[str, float]:
    """The body's ride from what the run monitor took of ``/vehicle/body``, every step of it."""
    if body_watch.gaps:
        raise GraphFault(f"messages were lost on the way to the run monitor: {body_watch.gaps[0]}")
    body_watch.flush()
    return body_watch.ride.metrics()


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
    outside: OutsideNodes,
) -> list[GraphRun]:
    """:func:`run_corners` once its signal handlers and params file are in place: whatever
    happens from here on, every node is stopped and the bag closed before it returns or raises.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from suspension_regen.nodes.transport import LocalBus

    launched = Launched(rclpy.Context())
    recorder: BagWriter | None = None
    interrupted = faulted = False
    spinner: Any = None
    monitors: list[RunMonitor] = []
    stand_ins = vehicle_stand_ins(body is not None, shared_bus)
    node_names = tuple(name for name in NODE_NAMES if name not in stand_ins)
    try:
        recorder = launched.recorder = _recorder(record, corners, body, shared_bus)
        executor, monitor_node = launched.begin(monitor_namespace)
        buses = [LocalBus() if single_process else None for _ in corners]
        monitors.extend(
            _corner_monitors(monitor_node, corners, buses, recorder, stand_ins, outside)
        )
        listen_to_diagnostics(
            monitor_node, monitors, recorder, also=launched.lifecycle.feed_diagnostics
        )
        body_watch = None
        if body is not None:
            body_watch = BodyWatch(monitor_node, body, corners[0].config, recorder)
            body_watch.taken_by = monitors
            for monitor in monitors:
                monitor.also_taken = lambda watch=body_watch: watch.count
        if foxglove_port is not None:
            _serve_foxglove(launched.beside, launched.context, executor, foxglove_port, monitors)
        start_block_nodes(launched, corners, buses, params_files, realtime, node_names, outside)
        start_vehicle_nodes(launched, corners, buses, params_files, vehicle_file, shared_bus)
        spinner = launched.spin(monitor_node)
        started_at = _step_to_the_end(
            monitors, body_watch, spinner, launched, progress, realtime, outside
        )
        wall_s = time.monotonic() - started_at
        if body_watch is not None:
            vehicle_metrics.update(_body_ride(body_watch))
        if shared_bus:
            vehicle_metrics.update(shared_bus_metrics(monitors))
        outcomes = _outcomes(corners, monitors, wall_s, realtime)
    except (GraphCollision, RecordingFailed):
        faulted = True
        raise
    except GraphFault as fault:
        faulted = True
        raise _explained(fault, monitors, spinner) from None
    except (ExternalShutdownException, KeyboardInterrupt):
        interrupted = True
    finally:
        launched.stop(faulted)
    if interrupted or SIGNALLED.is_set():
        SIGNALLED.clear()
        raise KeyboardInterrupt
    if recorder is not None and recorder.failure is not None:  # in closing the bag
        raise recorder.failure
    for outcome in outcomes:
        outcome.facts["wall_s"] = process_age_s()
    return outcomes


def _corner_monitors(
    monitor_node: Any,
    corners: list[Corner],
    buses: list[Any],
    recorder: BagWriter | None,
    stand_ins: dict[str, str],
    outside: OutsideNodes,
) -> list[RunMonitor]:
    """One run monitor per corner on the launcher's node; a corner without the clock takes the
    time from the corner that has it."""
    clock_from = next(f"{corner.namespace}/road_profile" for corner in corners if corner.clock)
    return [
        RunMonitor(
            monitor_node,
            corner.config,
            corner.namespace,
            recorder,
            local_bus=bus,
            clock_from=None if corner.clock else clock_from,
            stand_ins=stand_ins,
            outside=outside.of_corner(corner.namespace),
            corner=corner.namespace.strip("/") if len(corners) > 1 else None,
        )
        for corner, bus in zip(corners, buses, strict=True)
    ]


def _outcomes(
    corners: list[Corner],
    monitors: list[RunMonitor],
    wall_s: float,
    realtime: bool,
) -> list[GraphRun]:
    """Each corner's metrics, trace and run facts (with the blocks outside nodes stood in for,
    ``external_nodes``), once the graph has stepped to the end."""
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
    for outcome, monitor in zip(outcomes, monitors, strict=True):
        if monitor.outside:
            outcome.facts["external_nodes"] = ",".join(
                block if monitor.corner is None else f"{monitor.corner}/{block}"
                for block in sorted(monitor.outside)
            )
    return outcomes


def _explained(fault: GraphFault, monitors: list[RunMonitor], spinner: Any) -> GraphFault:
    """The fault a run ends with: a collision with another graph where a monitor saw one (a
    stall it caused would hide the cause), else the fault with what the nodes reported."""
    seen = next((m.seen_collision for m in monitors if m.seen_collision is not None), None)
    if seen is not None:
        return GraphCollision(seen)
    return GraphFault(f"{fault}{what_the_nodes_say(spinner, monitors)}")
