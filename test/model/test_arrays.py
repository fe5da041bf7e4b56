"""A block's named slots read and write its state array in place, as floats."""

import numpy as np

from suspension_regen.model.arrays import Slot


class Block:
    speed = Slot(0)
    total = Slot(1, "ledger")

    def __init__(self):
        self.state = np.array([2.5, 0.0])
        self.ledger = np.zeros(3)


def test_a_slot_reads_and_writes_its_place_in_its_array():
    block = Block()
    assert block.speed == 2.5 and isinstance(block.speed, float)
    block.speed = 4.0
    block.total = -1.0
    assert block.state.tolist() == [4.0, 0.0]
    assert block.ledger.tolist() == [0.0, -1.0, 0.0]
    kept = block.state
    block.speed = 5.0
    assert kept[0] == 5.0  # in place: a compiled step sees the new value
