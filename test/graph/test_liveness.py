"""The stall rule tells a stopped or hung node from a slow machine (``graph.liveness``), judged on
real processes: a busy one, a sleeping one and a stopped one."""

import os
import signal
import subprocess
import sys
import time

import pytest

from suspension_regen.graph.liveness import (
    EVIDENCE_S,
    STALL_S,
    STUCK_S,
    StallWatch,
    participant_process,
    process_state,
)


@pytest.fixture
def busy():
    process = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    yield process
    process.kill()
    process.wait()


def test_a_live_slow_process_is_no_stall_until_it_has_made_no_progress_for_long(busy):
    watch = StallWatch({"quarter_car": busy})
    assert watch.stalled(0, progress_at=0.0, now=5 * STALL_S) is None
    assert watch.stalled(0, progress_at=0.0, now=STUCK_S - 0.1) is None
    assert watch.stalled(0, progress_at=0.0, now=STUCK_S) == (STUCK_S, None)


def test_a_stopped_process_is_named_once_the_run_has_waited_a_stall(busy):
    watch = StallWatch({"road_profile": busy})
    os.kill(busy.pid, signal.SIGSTOP)
    try:
        deadline = time.monotonic() + 2.0  # the kernel stops it a moment after the signal
        while process_state(busy.pid) not in ("T", "t") and time.monotonic() < deadline:
            time.sleep(0.01)
        assert process_state(busy.pid) in ("T", "t")
        assert watch.stalled(0, progress_at=0.0, now=0.5 * STALL_S) is None
        assert watch.stalled(0, progress_at=0.0, now=STALL_S) == (STALL_S, "road_profile")
    finally:
        os.kill(busy.pid, signal.SIGCONT)
    assert process_state(busy.pid) not in ("T", "t")


def test_one_process_counts_only_the_time_its_loop_was_scheduled():
    """Turns of the loop 2 s apart (the machine kept the process waiting) count 0.1 s each; turns
    every 50 ms count in full, and a second of them is a stall."""
    starved = StallWatch({})
    assert all(starved.stalled(0, 0.0, now=2.0 * turn) is None for turn in range(1, 8))
    scheduled = StallWatch({})
    verdicts = [scheduled.stalled(0, 0.0, now=0.05 * turn) for turn in range(1, 22)]
    assert verdicts[:19] == [None] * 19 and verdicts[-1] is not None


def test_progress_resets_the_count():
    watch = StallWatch({})
    for turn in range(1, 19):
        assert watch.stalled(0, 0.0, now=0.05 * turn) is None
    assert all(watch.stalled(0, 0.9, now=0.9 + 0.05 * turn) is None for turn in range(1, 19))


def test_a_process_that_is_gone_has_no_state():
    done = subprocess.run([sys.executable, "-c", "pass"], check=True)
    assert done.returncode == 0
    assert process_state(2**22 + 12345) is None


def fast_dds_gid(pid: int) -> bytes:
    """An endpoint GUID as Fast DDS makes one in process ``pid`` (vendor, host, process id's
    low 16 bits, then the participant's and the entity's ids)."""
    return b"\x01\x0f" + b"\x78\xfd" + (pid & 0xFFFF).to_bytes(2, "little") + bytes(10)


def test_an_outside_node_is_found_by_its_participant_and_another_vendors_is_not():
    pid = os.getpid()
    alike = [int(e) for e in os.listdir("/proc") if e.isdigit() and int(e) & 0xFFFF == pid & 0xFFFF]
    assert participant_process(fast_dds_gid(pid)) == (pid if alike == [pid] else None)
    assert participant_process(b"\x01\x10" + bytes(14)) is None


def test_an_outside_node_with_evidence_is_named_at_a_stall_and_without_at_stuck():
    assert StallWatch.outside_stalled(0.0, EVIDENCE_S - 0.01, "gone") is None
    assert StallWatch.outside_stalled(0.0, EVIDENCE_S, "gone") == (EVIDENCE_S, "gone")
    assert StallWatch.outside_stalled(0.0, STUCK_S - 0.01, None) is None
    assert StallWatch.outside_stalled(0.0, STUCK_S, None) == (STUCK_S, None)
