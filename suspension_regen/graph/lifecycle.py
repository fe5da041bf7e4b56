"""The launcher's side of its nodes' lifecycle: every node it starts is managed (``managed:
true``), and it takes each through ``configure`` and ``activate`` (``nodes.block_node`` maps them
onto its phases) before the road is asked to start.

The nodes composed in the launcher's process are driven by their transitions, called directly.
The node processes of a multi-process run are driven through their ``~/change_state`` services,
as any orchestrating stack would drive them. What state a process is in is read from its
``/diagnostics`` (every status carries ``lifecycle``), not from the service's answer: a service's
first responses are lost until its server has matched the client, so a request that has had no
answer is sent again after ``RESEND_S``, and a request that arrives twice is refused by the node
(``success: false``), never fatal."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

RESEND_S = 0.2
"""How long a transition request may go unanswered, its node's state unchanged, before it is
sent again."""


_START_UP_ORDER = ("unconfigured", "inactive", "active")


def _further(known: str | None, reported: str) -> str | None:
    """The further on in start-up of two states: a status sent before a transition, arriving
    after its answer, does not take the node back."""
    if reported not in _START_UP_ORDER:
        return known
    if known in _START_UP_ORDER and _START_UP_ORDER.index(known) > _START_UP_ORDER.index(reported):
        return known
    return reported


@dataclass
class _Process:
    """A managed node in a process of its own, as the launcher sees it."""

    client: Any
    state: str | None = None
    """Its lifecycle state, from its last ``/diagnostics`` or a transition's answer."""
    asked: str | None = None
    """The transition asked last (``configure``, ``activate``)."""
    asked_at: float = 0.0
    pending: Any = None
    """The future of the last request, until it is answered or sent again."""


class LifecycleDriver:
    """Takes the launcher's managed nodes through ``configure`` and ``activate``: those composed
    in its process directly, those in processes of their own through their services."""

    def __init__(self) -> None:
        self._composed: list[Any] = []
        self._processes: dict[str, _Process] = {}

    def add_composed(self, node: Any) -> None:
        """A managed block node in this process."""
        self._composed.append(node)

    def add_process(self, launcher_node: Any, full_name: str) -> None:
        """A managed block node in a process of its own, named ``full_name`` (with its
        namespace), driven through ``full_name/change_state`` from ``launcher_node``."""
        from lifecycle_msgs.srv import ChangeState

        client = launcher_node.create_client(ChangeState, f"{full_name}/change_state")
        self._processes[full_name] = _Process(client)

    def feed_diagnostics(self, message: Any) -> None:
        """Take the lifecycle states a ``/diagnostics`` array reports."""
        for status in message.status:
            process = self._processes.get(status.name)
            if process is None:
                continue
            for item in status.values:
                if item.key == "lifecycle":
                    process.state = _further(process.state, item.value)

    def tick(self) -> None:
        """Take every node that is not yet active one transition further where it can (a node
        that still waits for another node's keys refuses ``configure`` and is asked again)."""
        for node in self._composed:
            state = node.lifecycle_state()
            if state == "unconfigured":
                node.trigger_configure()
                state = node.lifecycle_state()
            if state == "inactive":
                node.trigger_activate()
        now = time.monotonic()
        for process in self._processes.values():
            self._drive(process, now)

    def _drive(self, process: _Process, now: float) -> None:
        """Ask ``process`` for its next transition, unless a request for it is still fresh."""
        from lifecycle_msgs.msg import Transition
        from lifecycle_msgs.srv import ChangeState

        if process.pending is not None and process.pending.done():
            response = process.pending.result()
            if response is not None and response.success:
                reached = "inactive" if process.asked == "configure" else "active"
                process.state = _further(process.state, reached)
            process.pending = None
        wanted = {"unconfigured": "configure", "inactive": "activate"}.get(
            process.state or "unconfigured"  # as a managed node starts, before its first report
        )
        if wanted is None or not process.client.service_is_ready():
            return
        if wanted == process.asked and now - process.asked_at < RESEND_S:
            return
        if process.pending is not None:
            process.client.remove_pending_request(process.pending)
        request = ChangeState.Request()
        request.transition.id = (
            Transition.TRANSITION_CONFIGURE
            if wanted == "configure"
            else Transition.TRANSITION_ACTIVATE
        )
        process.asked, process.asked_at = wanted, now
        process.pending = process.client.call_async(request)
