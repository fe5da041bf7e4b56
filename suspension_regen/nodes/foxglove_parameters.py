"""Foxglove's parameter panel over the graph's nodes' own parameter services, and the server's
callbacks (``Listener``) that hand its requests to the bridge's ROS thread."""

from __future__ import annotations

import concurrent.futures
import queue
from collections.abc import Sequence
from typing import Any

PARAMETER_TIMEOUT_S = 2.0
"""How long the server's thread waits for a node's parameter service."""


class Parameters:
    """Foxglove's parameter panel over the graph's nodes' own parameter services.

    A parameter is named ``NODE.KEY`` with the node's full name (``/suspension/road_profile.
    speed_kmh``). The server asks on its own thread; the calls to the nodes' services run on the
    ROS thread (``serve``), chained on their futures, and the asking thread waits for the
    answer. A value a node refuses keeps its old value, and the node's reason goes to the
    client as a status message.
    """

    def __init__(self, node: Any, namespace: str) -> None:
        self.node = node
        self.namespace = namespace
        self.clients: dict[str, Any] = {}
        self.jobs: queue.SimpleQueue[tuple[Any, concurrent.futures.Future[Any]]] = (
            queue.SimpleQueue()
        )
        self.types: dict[str, type] = {}

    def graph_nodes(self) -> list[str]:
        """Full names of the graph's block nodes that are up."""
        from suspension_regen.config import NODE_NAMES

        return sorted(
            f"{space.rstrip('/')}/{name}"
            for name, space in self.node.get_node_names_and_namespaces()
            if space == self.namespace and name in NODE_NAMES
        )

    def client(self, full_name: str) -> Any:
        from rclpy.parameter_client import AsyncParameterClient

        if full_name not in self.clients:
            self.clients[full_name] = AsyncParameterClient(self.node, full_name)
        return self.clients[full_name]

    def call(self, job: Any, timeout_s: float = PARAMETER_TIMEOUT_S) -> Any:
        """Run ``job(done)`` on the ROS thread and wait for what it hands ``done``; resent once
        (a service's first response can be lost before it matches the client)."""
        for _ in range(2):
            answer: concurrent.futures.Future[Any] = concurrent.futures.Future()
            self.jobs.put((job, answer))
            try:
                return answer.result(timeout=timeout_s)
            except concurrent.futures.TimeoutError:
                continue
        raise TimeoutError("the graph's nodes did not answer")

    def serve(self) -> None:
        """Start the jobs the server's thread queued (on the ROS thread)."""
        while True:
            try:
                job, answer = self.jobs.get_nowait()
            except queue.Empty:
                return
            job(answer.set_result)

    def get(self, names: Sequence[str]) -> list[tuple[str, Any]]:
        """``(name, value)`` of the named parameters, or of every parameter of the graph."""
        from rclpy.parameter import parameter_value_to_python

        wanted = set(names)

        def job(done: Any) -> None:
            nodes = self.graph_nodes()
            found: list[tuple[str, Any]] = []
            pending = set(nodes)
            if not nodes:
                done(found)

            def listed(full_name: str, future: Any) -> None:
                result = future.result()
                keys = [
                    key
                    for key in result.result.names
                    if not wanted or f"{full_name}.{key}" in wanted
                ]
                got = self.client(full_name).get_parameters(keys)
                got.add_done_callback(lambda values: received(full_name, keys, values))

            def received(full_name: str, keys: list[str], future: Any) -> None:
                for key, value in zip(keys, future.result().values, strict=True):
                    python = parameter_value_to_python(value)
                    self.types[f"{full_name}.{key}"] = type(python)
                    found.append((f"{full_name}.{key}", python))
                pending.discard(full_name)
                if not pending:
                    done(sorted(found))

            for full_name in nodes:
                future = self.client(full_name).list_parameters()
                future.add_done_callback(lambda f, n=full_name: listed(n, f))

        return list(self.call(job))

    def set(self, values: Sequence[tuple[str, Any]]) -> list[str]:
        """Set each ``(name, value)`` through its node; returns the reasons of the refusals."""
        from rclpy.parameter import Parameter

        by_node: dict[str, list[Any]] = {}
        for name, given in values:
            full_name, _, key = name.partition(".")
            whole = self.types.get(name) is int and isinstance(given, float) and given.is_integer()
            by_node.setdefault(full_name, []).append(
                Parameter(key, value=int(given) if whole else given)
            )

        def job(done: Any) -> None:
            reasons: list[str] = []
            pending = set(by_node)
            if not pending:
                done(reasons)
            for full_name, parameters in by_node.items():

                def answered(future: Any, full_name: str = full_name) -> None:
                    reasons.extend(
                        f"{full_name}: {result.reason}"
                        for result in future.result().results
                        if not result.successful
                    )
                    pending.discard(full_name)
                    if not pending:
                        done(reasons)

                self.client(full_name).set_parameters(parameters).add_done_callback(answered)

        return list(self.call(job))


class Listener:
    """The server's callbacks, handed to the ROS thread through a queue."""

    def __init__(
        self,
        requests: queue.SimpleQueue[tuple[str, int, int]],
        parameters: Parameters | None = None,
        server: Any = None,
    ) -> None:
        self.requests = requests
        self.parameters = parameters
        self.server = server

    def on_get_parameters(
        self, client: Any, param_names: list[str], request_id: str | None = None
    ) -> list[Any]:
        from foxglove.websocket import Parameter

        if self.parameters is None:
            return []
        try:
            return [
                Parameter(name, value=value) for name, value in self.parameters.get(param_names)
            ]
        except TimeoutError:
            return []

    def on_set_parameters(
        self, client: Any, parameters: list[Any], request_id: str | None = None
    ) -> list[Any]:
        from foxglove.websocket import Parameter, StatusLevel

        if self.parameters is None:
            return []
        changes = [(parameter.name, parameter.get_value()) for parameter in parameters]
        try:
            reasons = self.parameters.set(changes)
            for reason in reasons:
                if self.server is not None:
                    self.server[0].publish_status(reason, StatusLevel.Error)
            now = dict(self.parameters.get([name for name, _ in changes]))
        except TimeoutError:
            return []
        return [Parameter(name, value=now[name]) for name, _ in changes if name in now]

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self.requests.put(("subscribe", client.id, channel.id))

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        self.requests.put(("unsubscribe", client.id, channel.id))
