"""How nodes composed in one process hand each other their step messages: the ``Bus`` they read
and write through, the ``LocalBus`` that delivers them in order without DDS, and the
``HeldWriter`` that publishes a topic on DDS only for outside readers."""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from suspension_regen.nodes.step_message import Codec, StepMessage


class Bus(Protocol):
    """What a node composed in the launcher's process reads and writes its step topics through
    (a ``LocalBus``, or a vehicle's buses seen as one)."""

    def subscribe(self, topic_name: str, reader: Callable[[StepMessage], None]) -> None: ...

    def publish(self, topic_name: str, message: StepMessage) -> None: ...

    def drain(self) -> None: ...


class LocalBus:
    """Hands each step message to the readers in this process directly (a single-process graph).

    rclpy has no intra-process path: a delivery through DDS costs 7-22 us here, most of a
    step. Nodes composed in one process give their co-located readers the message itself
    (``StepMessage``: its values, encoded only if a reader needs its bytes) through this bus
    instead of DDS subscriptions, and publish on DDS only for outside readers
    (``HeldWriter``). Deliveries are queued and handed out in order from one loop, so a node is
    never re-entered while it steps; after ``SLICE_S`` of wall time the loop yields to the
    executor (a periodic timer resumes it: the events executor takes no guard conditions), so
    timers, services and signals are served.
    """

    SLICE_S = 0.02
    RESUME_S = 5e-4
    """How soon the executor resumes deliveries a time slice left queued."""

    def __init__(self) -> None:
        self._readers: dict[str, list[Callable[[StepMessage], None]]] = {}
        self._queue: deque[tuple[Callable[[StepMessage], None], StepMessage]] = deque()
        self._draining = False
        self._node: Any = None
        self._resume: Any = None

    def attach(self, node: Any) -> None:
        """Let ``node``'s executor resume the deliveries a time slice left queued: one periodic
        timer for the run. (A one-shot timer per resume, created and destroyed by the thousand,
        piles up in the events executor, which then stalls: seen in a vehicle's runs.)"""
        self._node = node
        self._resume = node.create_timer(self.RESUME_S, self._resumed)

    def _resumed(self) -> None:
        if self._queue:
            self.drain()

    def subscribe(self, topic_name: str, reader: Callable[[StepMessage], None]) -> None:
        self._readers.setdefault(topic_name, []).append(reader)

    def publish(self, topic_name: str, message: StepMessage) -> None:
        """Queue ``message`` for every reader of the topic (:meth:`drain` hands it over)."""
        for reader in self._readers.get(topic_name, ()):
            self._queue.append((reader, message))

    def drain(self) -> None:
        """Deliver what is queued, for one time slice at most; a node calls it when it is done
        stepping (and a reader's own call, from inside the loop, returns at once).
        """
        if self._draining:
            return
        self._draining = True
        deadline = time.monotonic() + self.SLICE_S
        queue = self._queue
        delivered = 0
        try:
            while queue:
                reader, message = queue.popleft()
                reader(message)
                delivered += 1
                if delivered % 64 == 0 and time.monotonic() > deadline:
                    break
        finally:
            self._draining = False


class HeldWriter:
    """A step topic's DDS writer in a one-process graph, written to only once an outside reader
    has matched it.

    The graph's own readers take the topic from the ``LocalBus``, so until another stack
    subscribes a DDS publication reaches nobody and only costs the step its time (and its
    message's encoding). Meanwhile the writer keeps the last ``depth`` messages itself, as the
    writer's transient-local history would, and publishes them, in order, when the first reader
    matches: that reader gets what the topic's QoS promises a late joiner, and every reader after
    it is served by DDS as before. The history is kept as rows of numbers (the codec's
    ``flatten``), not as message objects: a thousand objects a second per topic outliving the
    young generation made each collection walk them, 5 to 10 ms a second in a real-time run.
    """

    def __init__(self, depth: int, codec: Codec) -> None:
        self.publisher: Any = None
        self.open = False
        self._codec = codec
        self._times = np.zeros(depth, dtype=np.int64)
        self._rows = np.zeros((depth, codec.width))
        self._next = 0
        self._count = 0

    def publish(self, message: StepMessage) -> None:
        """Publish ``message`` on DDS once a reader has matched; until then keep it."""
        if self.open:
            self.publisher.publish(message.data)
            return
        index = self._next
        self._times[index] = message.time_ns
        if self._codec.width:
            self._rows[index] = self._codec.flatten(message.values)
        self._next = (index + 1) % len(self._times)
        self._count = min(self._count + 1, len(self._times))

    def matched(self, info: Any) -> None:
        """The writer's matched event: on the first reader, publish what was kept and open."""
        if self.open or info.current_count <= 0:
            return
        depth, codec = len(self._times), self._codec
        for back in range(self._count, 0, -1):
            index = (self._next - back) % depth
            values = codec.rebuild(self._rows[index].tolist())
            self.publisher.publish(codec.encode(int(self._times[index]), values))
        self._count = 0
        self.open = True

    def get_subscription_count(self) -> int:
        """The DDS readers matched (the graph's own, on the local bus, are not among them)."""
        return int(self.publisher.get_subscription_count())
