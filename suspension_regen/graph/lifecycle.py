"""The launcher's side of its nodes' lifecycle. The block nodes it composes in its own process
are managed (``managed: true``): it takes them through ``configure`` and ``activate``
(``nodes.block_node`` maps them onto its phases) before the road is asked to start, calling the
transitions directly. The node processes of a multi-process run take the two transitions
themselves: driven through ``~/change_state`` they had to be asked again and again, a
service's first responses being lost until its server has matched the client (``docs/graph.md``,
"Managed nodes")."""

from __future__ import annotations

from typing import Any


class LifecycleDriver:
    """Takes the block nodes composed in the launcher's process through ``configure`` and
    ``activate``."""

    def __init__(self) -> None:
        self._composed: list[Any] = []

    def add_composed(self, node: Any) -> None:
        """A managed block node in this process."""
        self._composed.append(node)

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
