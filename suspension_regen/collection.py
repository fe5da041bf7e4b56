"""Cyclic garbage collected on a run's own schedule, between steps, instead of whenever the
interpreter's allocation counters say.

A stepping graph allocates a few dozen short-lived objects a step. Reference counting frees
nearly all of them, yet every 700 allocations the interpreter runs a young collection, and now
and then an older one: measured in a one-process real-time run at 1 kHz, 299 young, 26 middle
and 2 full collections in 20 s, taking 1 to 7 ms each (27 ms for a full one), which made 1.3 %
of the steps late. While a run steps, the automatic collector is off and :meth:`StepCollector.tick`
runs a young-and-middle collection once a second, between steps; a full one is left for the end
of the run. What start-up built is frozen first (``gc.freeze``), so no collection walks it.
"""

from __future__ import annotations

import gc
import time

COLLECT_EVERY_S = 1.0
"""Wall seconds between the collections of a stepping run."""


class StepCollector:
    """The collector of one process while its graph steps."""

    def __init__(self) -> None:
        self._due = 0.0
        self._active = False
        self._was_enabled = True

    def start(self) -> None:
        """Freeze what exists and turn the automatic collector off."""
        gc.freeze()
        self._was_enabled = gc.isenabled()
        gc.disable()
        self._active = True
        self._due = time.monotonic() + COLLECT_EVERY_S

    def settled(self) -> None:
        """Freeze what the start-up built since :meth:`start` too (the nodes, their blocks, the
        modules they imported): the first collection while stepping walked 59 000 such objects
        for 21 ms."""
        if self._active:
            gc.freeze()
            self._due = time.monotonic() + COLLECT_EVERY_S

    def tick(self) -> None:
        """Collect the young and middle generations if a second has passed since the last."""
        if self._active and time.monotonic() >= self._due:
            gc.collect(1)
            self._due = time.monotonic() + COLLECT_EVERY_S

    def stop(self) -> None:
        """The automatic collector as the process had it before :meth:`start`."""
        if self._active:
            self._active = False
            if self._was_enabled:
                gc.enable()
