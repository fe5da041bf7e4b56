"""The keys of other blocks a node needs before it can build its model (the plant for the LQR
design, the strut's mass, the mode): from the params file the launcher gave every node where it
holds them, else asked of the owning nodes' parameter services.

A service response can be lost while the server has not yet matched this client's response
reader, so the first request may never be answered: a request unanswered for
``REMOTE_RETRY_S`` is asked again.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient

from suspension_regen.config import SPECS, Value, check_value
from suspension_regen.nodes.node_parameters import python_value

REMOTE_RETRY_S = 1.0


class RemoteKeys:
    """Per owning node, the keys ``wanted`` of it, fetched by :meth:`fetch` until
    :meth:`complete`."""

    def __init__(
        self, node: Any, wanted: Mapping[str, tuple[str, ...]], shared: Mapping[str, Value]
    ) -> None:
        """``node``: the asking node (the clients are its); ``shared``: the keys of the params
        file every node of the graph was given, which need no round trip."""
        self._wanted = dict(wanted)
        self._shared = dict(shared)
        self._values: dict[str, dict[str, Value]] = {}
        self._clients = {owner: AsyncParameterClient(node, owner) for owner in self._wanted}
        self._pending: dict[str, tuple[Any, float]] = {}

    def complete(self) -> bool:
        """Whether every owning node's keys are known."""
        return len(self._values) == len(self._wanted)

    def values(self) -> dict[str, Value]:
        """The keys known so far, of every owning node."""
        return {key: value for values in self._values.values() for key, value in values.items()}

    def fetch(self) -> None:
        """Take what the shared params file holds, and ask each owning node whose keys are still
        missing (again, where a request has gone unanswered for ``REMOTE_RETRY_S``)."""
        now = time.monotonic()
        for owner, client in self._clients.items():
            keys = self._wanted[owner]
            if owner not in self._values and all(key in self._shared for key in keys):
                self._values[owner] = {key: self._shared[key] for key in keys}
            if owner in self._values or not client.services_are_ready():
                continue
            pending = self._pending.get(owner)
            if pending is not None:
                future, sent = pending
                if now - sent < REMOTE_RETRY_S:
                    continue
                future.cancel()
            future = client.get_parameters([SPECS[key].name for key in keys])
            self._pending[owner] = (future, now)
            future.add_done_callback(
                lambda done, owner=owner, keys=keys: self._answered(owner, keys, done)
            )

    def _answered(self, owner: str, keys: tuple[str, ...], future: Any) -> None:
        if future.cancelled() or owner in self._values:
            return
        self._pending.pop(owner, None)
        response = future.result()
        if response is None or len(response.values) != len(keys):
            return
        self._values[owner] = {
            key: check_value(SPECS[key], python_value(parameter_value_to_python(message)))
            for key, message in zip(keys, response.values, strict=True)
        }
