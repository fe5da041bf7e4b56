"""Suspension controllers: what the actuator force of each exchange step is.

``passive`` is the conventional suspension: the viscous damper is part of the plant
and there is no actuator, so the force is zero at every step.
"""

from __future__ import annotations

from typing import Protocol

from suspension_regen.model.quarter_car import QuarterCarState


class Controller(Protocol):
    """A controller maps the plant state at the start of a step to the actuator force over it."""

    def step(self, plant: QuarterCarState) -> float:
        """Actuator force in N for this step (positive pushes the body up)."""
        ...


class PassiveController:
    """No actuator: the conventional damper alone."""

    def step(self, plant: QuarterCarState) -> float:
        """Always zero force."""
        return 0.0


def make_controller(mode: str) -> Controller:
    """Build the controller named by ``active_controller.mode``."""
    if mode == "passive":
        return PassiveController()
    raise ValueError(f"unknown controller mode {mode!r}; allowed: passive")
