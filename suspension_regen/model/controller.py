"""Suspension controllers: what the actuator force of each exchange step is.

``passive`` is the conventional suspension: the viscous damper is part of the plant
and there is no actuator. In ``regen`` the linkage and generator replace the damper
and only harvest: their force comes from the generator's load alone, and the
controller adds nothing.
"""

from __future__ import annotations

from typing import Protocol

from suspension_regen.model.quarter_car import QuarterCarState


class Controller(Protocol):
    """A controller maps the plant state at the start of a step to the actuator force over it."""

    def step(self, plant: QuarterCarState) -> float:
        """Actuator force in N for this step (positive pushes the body up)."""
        ...


class NoCommand:
    """No commanded force: the conventional damper (`passive`) or the harvester's own load (`regen`)."""

    def step(self, plant: QuarterCarState) -> float:
        """Always zero force."""
        return 0.0


def make_controller(mode: str) -> Controller:
    """Build the controller named by ``active_controller.mode``."""
    if mode in ("passive", "regen"):
        return NoCommand()
    raise ValueError(f"unknown controller mode {mode!r}; allowed: passive, regen")
