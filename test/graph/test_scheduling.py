"""A one-process real-time run's scheduling policy: ``SCHED_FIFO`` where permitted, for the
threads started after it too (ROS's and DDS's), the normal policy where not permitted. Each check
runs in a process of its own, so the test's own policy never changes."""

import os
import subprocess
import sys

import pytest

from suspension_regen.graph.scheduling import NORMAL, REALTIME_PRIORITY

PROBE = """
import os, sys, threading
from suspension_regen.graph.scheduling import normal_policy, realtime_policy
if sys.argv[1] == "nobody":
    os.setuid(65534)
print(realtime_policy())
print(os.sched_getscheduler(0) == os.SCHED_FIFO)
thread = threading.Thread(target=lambda: print(os.sched_getscheduler(0) == os.SCHED_FIFO))
thread.start()
thread.join()
normal_policy()
print(os.sched_getscheduler(0) == os.SCHED_OTHER)
"""


def probe(who: str) -> list[str]:
    done = subprocess.run(
        [sys.executable, "-c", PROBE, who], capture_output=True, text=True, check=True, timeout=60
    )
    return done.stdout.split("\n")[:4]


def permitted() -> bool:
    """Whether this process could take a real-time policy (root, or a high enough limit)."""
    import resource

    return os.geteuid() == 0 or resource.getrlimit(resource.RLIMIT_RTPRIO)[0] >= REALTIME_PRIORITY


@pytest.mark.skipif(not permitted(), reason="no permission for a real-time policy here")
def test_where_permitted_the_run_and_the_threads_it_starts_step_on_fifo_and_go_back_after():
    policy, fifo, thread_fifo, back = probe("self")
    assert policy == f"fifo {REALTIME_PRIORITY}"
    assert fifo == "True" and thread_fifo == "True" and back == "True"


@pytest.mark.skipif(os.geteuid() != 0, reason="only root can become an unprivileged user")
def test_without_the_permission_the_run_keeps_the_normal_policy():
    policy, fifo, thread_fifo, back = probe("nobody")
    assert policy == NORMAL
    assert fifo == "False" and thread_fifo == "False" and back == "True"
