"""The node processes of a multi-process run: each node's command line and ROS arguments, starting
them with the launcher's death as their own, and stopping them within a grace (``ChildProcesses``).
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from suspension_regen.config import NODE_NAMES, Config
from suspension_regen.errors import GraphFault
from suspension_regen.nodes.environment import ros_environment
from suspension_regen.nodes.interfaces import MONITOR_WINDOW_STEPS
from suspension_regen.nodes.registry import node_module

VEHICLE_MONITOR_NAMESPACE = "/vehicle"
"""Where a vehicle's run monitor and ``full_car`` node run (each corner's nodes run under the
corner's name)."""


@dataclass(frozen=True)
class OutsideNodes:
    """The blocks that nodes outside the graph stand in for (``run --external``): the launcher
    starts none of them, waits up to ``timeout_s`` for publishers of their topics, and takes
    their messages over DDS like any node's. ``blocks``: block names (``active_controller``) for
    a run of one corner; for a vehicle, ``CORNER/BLOCK`` for one corner's or ``*/BLOCK`` for
    every corner's."""

    blocks: frozenset[str] = frozenset()
    timeout_s: float = 30.0

    def of_corner(self, corner: str) -> frozenset[str]:
        """The blocks outside nodes stand in for in the corner under namespace ``corner``
        (``/suspension``, or a vehicle's ``/front_left``)."""
        name = corner.strip("/")
        return frozenset(
            entry.rsplit("/", 1)[-1]
            for entry in self.blocks
            if "/" not in entry or entry.rsplit("/", 1)[0] in ("*", name)
        )

    def topics(self, corner: str) -> frozenset[str]:
        """The step topics (relative names) the outside nodes of a corner publish."""
        from suspension_regen.nodes.interfaces import STEP_TOPICS

        blocks = self.of_corner(corner)
        return frozenset(topic.name for topic in STEP_TOPICS if topic.publisher in blocks)


NO_OUTSIDE_NODES = OutsideNodes()
"""Every block started by the launcher."""


@dataclass(frozen=True)
class Corner:
    """One quarter car's graph of five nodes in a run: its namespace and config. ``clock``: its
    road publishes ``/clock`` (one corner of a vehicle does, for every corner)."""

    namespace: str
    config: Config
    clock: bool = True
    full_car: bool = False
    """Its plant is the vehicle's full car (``/vehicle/full_car``), not a quarter car of its own."""


STOP_GRACE_S = 1.2
"""How long a stopping node may take before it is killed (a run ends within 2 s of Ctrl-C)."""


def process_age_s() -> float:
    """Seconds since this process was started (by the kernel's count, from the command on)."""
    with open("/proc/self/stat") as stat:
        started_ticks = int(stat.read().rsplit(")", 1)[1].split()[19])
    return time.clock_gettime(time.CLOCK_BOOTTIME) - started_ticks / os.sysconf("SC_CLK_TCK")


def prepare_child() -> None:
    """In a node's process before it starts: the default reaction to SIGINT and SIGTERM whatever
    the launcher inherited (a background job of a shell ignores SIGINT), and SIGTERM when the
    launcher dies, so no node outlives it.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    libc = ctypes.CDLL("libc.so.6", use_errno=True)
    libc.prctl(1, signal.SIGTERM)


def node_arguments(
    node: str,
    params_file: Path,
    namespace: str,
    realtime: bool,
    clock: bool = True,
    monitor_window_steps: int = 0,
    managed: bool = False,
    full_car: bool = False,
) -> list[str]:
    """The ROS arguments of one block node of a corner: its params file and namespace (and the
    road's start, pace, clock and window on the run monitor), on its command line or, in one
    process, as its own; ``managed``: it waits for the launcher's lifecycle transitions;
    ``full_car``: the corner's plant is its vehicle's full car."""
    arguments = ["--ros-args", "--params-file", str(params_file), "-r", f"__ns:={namespace}"]
    if managed:
        arguments += ["-p", "managed:=true"]
    if full_car:
        arguments += ["-p", "full_car:=true"]
    if node == "road_profile":
        arguments += [
            "-p",
            "autostart:=false",
            "-p",
            f"realtime:={'true' if realtime else 'false'}",
        ]
        if not clock:
            arguments += ["-p", "publish_clock:=false"]
        if monitor_window_steps:
            arguments += ["-p", f"monitor_window_steps:={monitor_window_steps}"]
    return arguments


def node_command(
    node: str,
    params_file: Path,
    namespace: str,
    realtime: bool,
    clock: bool = True,
    full_car: bool = False,
) -> list[str]:
    """The command line that starts one block node under ``namespace`` in a process of its own
    (whose road keeps within ``MONITOR_WINDOW_STEPS`` of the launcher's run monitor), managed:
    it waits for the launcher's lifecycle transitions."""
    return [
        sys.executable,
        "-m",
        node_module(node),
        *node_arguments(
            node,
            params_file,
            namespace,
            realtime,
            clock,
            MONITOR_WINDOW_STEPS,
            managed=True,
            full_car=full_car,
        ),
    ]


def vehicle_node_arguments(
    params_file: Path, vehicle_file: Path | None = None, managed: bool = False
) -> list[str]:
    """The ROS arguments of a node of the whole vehicle (the full car's: with its description);
    ``managed``: it waits for the launcher's lifecycle transitions."""
    arguments = [
        "--ros-args",
        "--params-file",
        str(params_file),
        "-r",
        f"__ns:={VEHICLE_MONITOR_NAMESPACE}",
    ]
    if managed:
        arguments += ["-p", "managed:=true"]
    return arguments + ([] if vehicle_file is None else ["-p", f"vehicle_file:={vehicle_file}"])


class ChildProcesses:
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
                node_command(
                    node, params_file, corner.namespace, realtime, corner.clock, corner.full_car
                ),
                env=environment,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
                preexec_fn=prepare_child,  # noqa: PLW1509 - no locks taken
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
                node_module(module),
                *vehicle_node_arguments(params_file, vehicle_file, managed=True),
            ],
            env=ros_environment(),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            preexec_fn=prepare_child,  # noqa: PLW1509 - no locks taken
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
