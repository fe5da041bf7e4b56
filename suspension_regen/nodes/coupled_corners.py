"""What a vehicle corner's linkage and controller take of the other corners under the pipelined
exchange when the corner's plant is the full car (``full_car`` parameter): the body carries every
corner's force to every corner, so they correct the full car's prediction of their corner with
every corner's change of force over the step (``quarter_car/state_per_corner_newton``,
``model.full_car.full_car_predict``), as ``model.full_car_chain``'s pipelined loop does."""

from __future__ import annotations

import dataclasses
from typing import Any

from suspension_regen.model.kinds import CORNERS
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.nodes.block_node import Input
from suspension_regen.nodes.interfaces import (
    LINKAGE_FORCE,
    PLANT_CORNER_SENSITIVITY,
    PLANT_PREDICTION,
    PLANT_SENSITIVITY,
    corner_topic,
    corrected_corner_state,
)


def corner_of(namespace: str) -> str:
    """The vehicle corner a node's namespace names (``/front_left``)."""
    corner = namespace.strip("/")
    if corner not in CORNERS:
        raise ValueError(
            f"namespace {namespace!r}: a corner of a full car runs under one of"
            f" {', '.join('/' + name for name in CORNERS)}"
        )
    return corner


class CoupledCorners:
    """One corner's view of the four corners' forces: the inputs it steps on in place of its own
    plant's sensitivity, and its state from the full car's prediction corrected with every
    corner's change of force."""

    def __init__(self, namespace: str, inputs: tuple[Input, ...], own_force_heard: bool) -> None:
        """``inputs``: the node's pipelined inputs, whose ``quarter_car/state_per_newton`` this
        replaces; ``own_force_heard``: whether the node hears its own corner's force as an input
        (the controller) rather than making it (the linkage)."""
        self.corner = corner_of(namespace)
        self.index = CORNERS.index(self.corner)
        self.force_topics = [
            LINKAGE_FORCE.name
            if corner == self.corner
            else corner_topic(corner, LINKAGE_FORCE).name
            for corner in CORNERS
        ]
        heard = [
            Input(corner_topic(corner, LINKAGE_FORCE), lag=1, first_step=1)
            for corner in CORNERS
            if corner != self.corner
        ]
        kept = [
            dataclasses.replace(item, topic=PLANT_CORNER_SENSITIVITY)
            if item.topic == PLANT_SENSITIVITY
            else item
            for item in inputs
        ]
        if own_force_heard and not any(item.topic == LINKAGE_FORCE for item in kept):
            kept.append(Input(LINKAGE_FORCE, lag=1, first_step=1))
        self.inputs = (*kept, *heard)
        self.own_force_heard = own_force_heard
        self._last_n = [0.0] * len(CORNERS)
        self._before_n = [0.0] * len(CORNERS)

    def state(
        self,
        messages: dict[str, Any],
        own_force_n: float,
        body_mass_kg: float,
        wheel_mass_kg: float,
    ) -> QuarterCarState:
        """The corner's state at ``t_k``: the full car's prediction stamped ``t_k-1`` corrected
        with each corner's force over the step from ``t_k-1`` (``own_force_n`` the corner's own,
        where it makes it) against the one before."""
        for index, name in enumerate(self.force_topics):
            heard = index != self.index or self.own_force_heard
            self._before_n[index] = self._last_n[index]
            self._last_n[index] = messages[name] if heard else own_force_n
        changes = [last - before for last, before in zip(self._last_n, self._before_n, strict=True)]
        return corrected_corner_state(
            messages[PLANT_PREDICTION.name],
            messages[PLANT_CORNER_SENSITIVITY.name],
            changes,
            body_mass_kg,
            wheel_mass_kg,
        )
