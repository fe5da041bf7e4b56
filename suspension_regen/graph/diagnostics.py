"""The run's one ``/diagnostics`` subscription, shared by every corner's monitor and recorded
once, and the nodes' own words quoted beside a fault."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from suspension_regen.graph.monitor import RunMonitor
from suspension_regen.nodes import cdr
from suspension_regen.nodes import interfaces as ifc

NOTICE_S = 1.2
"""How long after a run's last progress a fault waits for the other nodes' own reports before
stopping them: their watchdogs speak after half a second of quiet, and the wait ends at the
first report, so a stopped node is still named within 2 s."""


def listen_to_diagnostics(
    node: Any,
    monitors: list[RunMonitor],
    recorder: Any,
    also: Callable[[Any], None] | None = None,
) -> None:
    """One ``/diagnostics`` subscription for every monitor of the run, recorded once: each
    monitor keeps the statuses of its own namespace's nodes (and ``also`` is given every
    array)."""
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
        if also is not None:
            also(message)

    node.create_subscription(
        ifc.DIAGNOSTICS.type, ifc.DIAGNOSTICS.name, receive, ifc.DIAGNOSTICS_QOS
    )


def what_the_nodes_say(spinner: Any, monitors: list[RunMonitor]) -> str:
    """Give the surviving nodes' watchdogs until :data:`NOTICE_S` after the run's last
    progress to report, and quote what they said."""
    if not monitors or spinner is None:
        return ""

    def said() -> str:
        return "; ".join(text for monitor in monitors if (text := monitor.diagnosed()))

    deadline = min(time.monotonic(), *(monitor.progress_at for monitor in monitors)) + NOTICE_S
    while time.monotonic() < deadline and not said():
        spinner.spin_slice()
    return f"; /diagnostics: {said()}" if said() else ""
