"""Telling a dead or stopped node from a slow machine, while a run waits for its next message.

A wall-clock rule alone ("no message for a second") names a node that did nothing wrong when
the machine is busy with other work: a vehicle's twenty processes and two CPU-bound programs
beside them share two cores, and a second without a message is then ordinary. The evidence
used instead:

- **One process per node.** A node whose process has died is caught by the launcher as it
  exits. One that was stopped (SIGSTOP, a debugger) is in the kernel's state ``T``: named once
  the run has made no progress for :data:`STALL_S`, when the other nodes' watchdogs have
  spoken. A node that is alive and runnable is slow, not dead, until the run has made no
  progress for :data:`STUCK_S`.
- **Outside nodes** (``run --external``), whose processes the launcher did not start: one is
  named once the run has made no progress for :data:`EVIDENCE_S` when nothing publishes its topics
  any more (gone) or its process is in state ``T`` (found by its DDS participant:
  :func:`participant_process`), else, like any node, after :data:`STUCK_S`.
- **One process.** Every node runs in the launcher's own process, so whenever the launcher's loop
  runs, the nodes could have run too: only the time the loop itself was scheduled counts
  toward :data:`STALL_S` (an interval between two turns of the loop counts as one slice at
  most, however long the machine kept the process waiting).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = [
    "EVIDENCE_S",
    "STALL_S",
    "STUCK_S",
    "StallWatch",
    "participant_process",
    "process_state",
]

STALL_S = 1.0
"""No progress for this long, with a node's process stopped (or the one process's loop running
all along), is a stall."""
EVIDENCE_S = 0.5
"""No progress for this long, with an outside node gone or its process stopped, is a stall: that
evidence no busy machine gives, and an outside node has no watchdog of the graph's to wait for."""
STUCK_S = 15.0
"""No progress for this long is a stall whatever the processes' states (a hung node)."""
TURN_S = 0.1
"""The most one turn of the launcher's loop counts toward a single-process stall."""


def process_state(pid: int) -> str | None:
    """The kernel's one-letter state of process ``pid`` (``R``, ``S``, ``T`` ...), ``None`` if it
    is gone."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return None


FAST_DDS_VENDOR = b"\x01\x0f"
"""The first two bytes of every GUID Fast DDS (eProsima) makes."""


def participant_process(gid: bytes) -> int | None:
    """The process on this machine whose Fast DDS participant made the endpoint GUID ``gid``:
    Fast DDS writes the low 16 bits of the process id into bytes 4 and 5 of the GUID, so it is
    the one process here whose id has those bits (``None`` if another vendor's, or not exactly
    one)."""
    if gid[:2] != FAST_DDS_VENDOR:
        return None
    low_bits = int.from_bytes(gid[4:6], "little")
    found = [int(entry) for entry in os.listdir("/proc") if entry.isdigit()]
    candidates = [pid for pid in found if pid & 0xFFFF == low_bits]
    return candidates[0] if len(candidates) == 1 else None


@dataclass
class _Quiet:
    progress_at: float
    checked_at: float
    scheduled_s: float = 0.0


class StallWatch:
    """Judges, at each turn of the launcher's loop, whether a run without progress has stalled.

    ``processes`` maps each node process's name (as a fault names it) to its ``Popen``; empty
    for a single-process run.
    """

    def __init__(self, processes: Mapping[str, Any]) -> None:
        self._processes = processes
        self._quiet: dict[int, _Quiet] = {}

    def stalled(self, key: int, progress_at: float, now: float) -> tuple[float, str | None] | None:
        """``None`` while the run with ``key`` (last progress at ``progress_at``) is not stalled;
        otherwise how long it has made no progress and the stopped process's name, if one is.
        """
        quiet = self._quiet.get(key)
        if quiet is None or quiet.progress_at != progress_at:
            quiet = self._quiet[key] = _Quiet(progress_at, max(progress_at, now))
        quiet.scheduled_s += min(now - quiet.checked_at, TURN_S)
        quiet.checked_at = now
        waited_s = now - progress_at
        if waited_s >= STUCK_S:
            return waited_s, None
        if not self._processes:
            return (waited_s, None) if quiet.scheduled_s >= STALL_S else None
        if waited_s < STALL_S:
            return None
        for name, process in self._processes.items():
            if process_state(process.pid) in ("T", "t"):
                return waited_s, name
        return None

    @staticmethod
    def outside_stalled(
        progress_at: float, now: float, evidence: str | None
    ) -> tuple[float, str | None] | None:
        """``None`` while a run whose missing step an outside node owes is not stalled; otherwise
        how long it has made no progress and ``evidence`` (the node gone or its process
        stopped), which names it after :data:`EVIDENCE_S` instead of :data:`STUCK_S`."""
        waited_s = now - progress_at
        if waited_s >= STUCK_S or (evidence is not None and waited_s >= EVIDENCE_S):
            return waited_s, evidence
        return None
