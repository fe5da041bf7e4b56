"""A one-process real-time run steps on a real-time scheduling policy where the system permits.

On a 2-core machine shared with other work, the stepping thread waits for a core whenever another
process holds both: measured, a one-process ``--realtime`` run beside ten outside readers of five
topics (whose process took a whole core taking the messages) had 4 % of its steps late under the
normal policy, 0.3 % at ``nice -10`` and 0.005 % on ``SCHED_FIFO`` (``bench_outside_readers.py
--realtime``). The policy is asked for before ROS starts, so the threads ROS and DDS start
after it (the executor's, the transports') inherit it: left on the normal policy, they held up
the stepping thread's messages (1.2 % of the steps late beside the same readers). A one-process
run starts no process. Without the
permission (``CAP_SYS_NICE`` or an ``RLIMIT_RTPRIO`` of at least :data:`REALTIME_PRIORITY`) the
run keeps the normal policy and says so in its run facts (``scheduling``).
"""

from __future__ import annotations

import contextlib
import os

__all__ = ["NORMAL", "REALTIME_PRIORITY", "normal_policy", "realtime_policy"]

REALTIME_PRIORITY = 10
"""The ``SCHED_FIFO`` priority of a real-time run: above every normal process, low among the
real-time ones (the kernel's own threads and audio servers run at 50 and more)."""
NORMAL = "normal"


def realtime_policy() -> str:
    """Put the calling thread (and the threads it starts from now on) on ``SCHED_FIFO`` at
    :data:`REALTIME_PRIORITY`; the policy in force, as the run facts name it."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(REALTIME_PRIORITY))
    except (AttributeError, OSError):
        return NORMAL
    return f"fifo {REALTIME_PRIORITY}"


def normal_policy() -> None:
    """The calling thread back on the normal policy (after the run)."""
    with contextlib.suppress(AttributeError, OSError):
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
