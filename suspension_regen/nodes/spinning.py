"""Spinning rclpy's events executor in slices that end on time, however busy it is.

The events executor honours a spin's ``timeout_sec`` only once its queue runs empty. A
single-process lockstep graph never lets it run empty (every step's callback queues the
next), so a spin with a timeout did not return while the graph stepped, and the loop around
it never saw a signal, a fault or the end. Here a steady-clock timer completes each slice's
future, and the executor stops as soon as that timer's callback has run.
"""

from __future__ import annotations

from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.task import Future

__all__ = ["SLICE_S", "SliceSpinner"]

SLICE_S = 0.05
"""How long one slice spins at most (the loop's reaction time to a signal or a fault)."""


class SliceSpinner:
    """Spins ``executor`` one slice at a time; ``node`` (any node on it) holds the slice timer."""

    def __init__(self, executor: Any, node: Any, slice_s: float = SLICE_S) -> None:
        self._executor = executor
        self._slice_s = slice_s
        self._future = Future()
        self._timer = node.create_timer(
            slice_s, self.end_slice, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )

    def end_slice(self) -> None:
        """End the slice under way as soon as the callback running now returns (a signal's
        handler calls it)."""
        if not self._future.done():
            self._future.set_result(None)

    def spin_slice(self) -> None:
        """Run the executor's callbacks for about one slice, then return (sooner if idle)."""
        self._future = Future()
        self._executor.spin_until_future_complete(self._future, timeout_sec=self._slice_s)
