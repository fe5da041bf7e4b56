"""The bridge's ``foxglove-sdk`` server: started at the lowest CPU priority, watched for clients
whose outbox is full, and stopped without waiting on a client that stopped reading."""

from __future__ import annotations

import contextlib
import logging
import os
import threading
from collections.abc import Sequence
from typing import Any

STOP_WAIT_S = 2.0
SERVER_NICENESS = 19
"""The server's own threads (encoding and sending to clients) run at the lowest CPU priority:
on a machine the graph keeps busy, a watcher gets what the graph leaves."""


def stop_servers(servers: Sequence[Any], wait_s: float = STOP_WAIT_S) -> None:
    """Stop the servers, waiting at most ``wait_s`` for each: the SDK's ``stop`` waits for a
    client that stopped reading (up to about 50 s here), and the graph's end must not."""
    for server in servers:
        stopping = threading.Thread(target=server.stop, name="foxglove-stop", daemon=True)
        stopping.start()
        stopping.join(wait_s)


class OutboxWatch(logging.Handler):
    """Counts the SDK's reports that a client's outbox is full, per client: from then on the
    server drops that client's oldest messages (the SDK reports the event, not each message it
    drops)."""

    LOGGER = "foxglove.websocket.connected_client"

    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.full: dict[str, int] = {}

    def emit(self, record: logging.LogRecord) -> None:
        text = record.getMessage()
        if text.startswith("outbox for client ") and text.endswith(" full"):
            client = text.removeprefix("outbox for client ").removesuffix(" full")
            self.full[client] = self.full.get(client, 0) + 1


OUTBOX_WATCH = OutboxWatch()


def _watch_outboxes() -> None:
    """Route the SDK's log to :data:`OUTBOX_WATCH` only (before the first server starts; the
    SDK takes its log level once per process)."""
    import foxglove

    logger = logging.getLogger("foxglove")
    if OUTBOX_WATCH not in logger.handlers:
        logger.addHandler(OUTBOX_WATCH)
        logger.propagate = False
        logger.setLevel(logging.INFO)
        foxglove.set_log_level("INFO")


def server_factory(host: str, port: int, servers: list[Any]) -> Any:
    """What starts the bridge's server (time and parameters, cdr) for a listener; each server
    started is appended to ``servers``, which the caller stops."""
    import foxglove

    _watch_outboxes()

    def start(listener: Any) -> Any:
        before = _threads()
        server = foxglove.start_server(
            name="suspension_regen",
            host=host,
            port=port,
            capabilities=[foxglove.Capability.Time, foxglove.Capability.Parameters],
            server_listener=listener,
            supported_encodings=["cdr"],
        )
        servers.append(server)
        for thread_id in _threads() - before:
            with contextlib.suppress(OSError):
                os.setpriority(os.PRIO_PROCESS, thread_id, SERVER_NICENESS)
        return server

    return start


def _threads() -> set[int]:
    """Ids of this process's threads (Linux)."""
    try:
        return {int(name) for name in os.listdir("/proc/self/task")}
    except OSError:
        return set()
