"""The shared storage bus of a vehicle (``storage_bus: shared``): one ``rectifier_supercap`` node
under ``/vehicle`` for the four corners.

Each step it takes every corner's ``linkage/dc_output`` and steps the one bus on their summed
charge and ``int I^2 dt`` (each corner's bridge delivered into the bus as it stood after the
previous step, the exchange's Thevenin source, and booked its own ``R_s I^2``), then publishes the
bus and its state on every corner's ``storage/bus`` and ``storage/state``, so each corner's road,
controller and linkage read it as their own.
"""

from __future__ import annotations

from typing import Any

from suspension_regen.model.kinds import CORNERS
from suspension_regen.nodes.block_node import Input
from suspension_regen.nodes.interfaces import DC_OUTPUT, STORAGE_BUS, STORAGE_STATE, corner_topic
from suspension_regen.nodes.node_main import run_node
from suspension_regen.nodes.rectifier_supercap import RectifierSupercapNode


class SharedBusNode(RectifierSupercapNode):
    """The car's one bus, fed by every corner."""

    inputs = tuple(Input(corner_topic(corner, DC_OUTPUT)) for corner in CORNERS)
    bus_topics = tuple(corner_topic(corner, STORAGE_BUS) for corner in CORNERS)
    state_topics = tuple(corner_topic(corner, STORAGE_STATE) for corner in CORNERS)

    def delivered(self, messages: dict[str, Any]) -> tuple[float, float]:
        outputs = [messages[item.topic.name] for item in self.inputs]
        return (
            sum(dc.dc_charge_c for dc in outputs),
            sum(dc.dc_square_a2s for dc in outputs),
        )


def main(args: list[str] | None = None) -> int:
    """Console entry point ``shared_bus``."""
    return run_node(SharedBusNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
