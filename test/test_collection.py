"""Cyclic garbage on a run's own schedule: the automatic collector is off while a run steps,
garbage cycles are still collected by the ticks, and the process gets its collector back as it
had it."""

import gc
import time

from suspension_regen import collection
from suspension_regen.collection import StepCollector


class Cycle:
    """An object that refers to itself: only the cyclic collector frees it."""

    alive = 0

    def __init__(self) -> None:
        self.me = self
        Cycle.alive += 1

    def __del__(self) -> None:
        Cycle.alive -= 1


def test_the_collector_is_off_while_stepping_and_the_ticks_collect_cycles(monkeypatch):
    monkeypatch.setattr(collection, "COLLECT_EVERY_S", 0.05)
    collector = StepCollector()
    assert gc.isenabled()
    collector.start()
    try:
        assert not gc.isenabled()
        collector.settled()
        Cycle.alive = 0
        for _ in range(5000):
            Cycle()
        assert Cycle.alive == 5000  # nothing collects them on its own now
        collector.tick()
        assert Cycle.alive == 5000  # not due yet
        time.sleep(0.06)
        collector.tick()
        assert Cycle.alive == 0
    finally:
        collector.stop()
        gc.unfreeze()
    assert gc.isenabled()


def test_a_process_that_had_no_collector_gets_none_back():
    gc.disable()
    try:
        collector = StepCollector()
        collector.start()
        collector.stop()
        assert not gc.isenabled()
    finally:
        gc.enable()
        gc.unfreeze()
