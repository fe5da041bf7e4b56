"""A vehicle's one bus: each step it waits for every corner's charge, steps the bus on their sum,
and gives every corner the same bus and state on the corner's own topics."""

import pytest
from node_harness import Composed

from suspension_regen.blocks import build_rectifier_supercap, step_count
from suspension_regen.config import resolve
from suspension_regen.model.kinds import CORNERS
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.interfaces import corner_topic
from suspension_regen.nodes.shared_bus import SharedBusNode

OUTPUTS = tuple(corner_topic(corner, ifc.STORAGE_BUS) for corner in CORNERS)


def test_every_corner_gets_the_bus_stepped_on_the_sum_of_their_charges():
    config = resolve(None, [], 0.01)
    bus = Composed(SharedBusNode, config, OUTPUTS)
    try:
        block = build_rectifier_supercap(config)
        for step in range(step_count(config)):
            charges = [(0.001 * (index + 1), 1e-5 * (index + 1)) for index in range(4)]
            for corner, (charge, square) in zip(CORNERS[:3], charges, strict=False):
                bus.give(
                    corner_topic(corner, ifc.DC_OUTPUT), step, ifc.DcOutput(charge, square, 0.0)
                )
            heard = bus.heard[OUTPUTS[0].name]
            assert max(heard) == step  # the fourth corner's charge is still to come
            bus.give(corner_topic(CORNERS[3], ifc.DC_OUTPUT), step, ifc.DcOutput(*charges[3], 0.0))
            block.step(sum(c for c, _ in charges), sum(s for _, s in charges))
            expected = (*block.thevenin(), block.capacitor_voltage_v)
            for topic in OUTPUTS:
                assert bus.heard[topic.name][step + 1] == pytest.approx(expected, rel=1e-14)
    finally:
        bus.close()
