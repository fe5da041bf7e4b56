"""The bus's node steps its block as the offline runner does: the bus before any charge at step
0, then each step's charge taken and the bus for the next step and the step's state published
(its floats as BatteryState carries them); a full capacitor's shunt is warned of once."""

import pytest
from node_harness import Composed
from sensor_msgs.msg import BatteryState

from suspension_regen.blocks import build_rectifier_supercap, step_count
from suspension_regen.config import resolve
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.rectifier_supercap import RectifierSupercapNode


def charge_at(step):
    return 0.002 * (1 + step % 3), 1e-4 * (1 + step % 3)


def run(overrides, duration_s=0.03):
    config = resolve(None, overrides, duration_s)
    bus = Composed(RectifierSupercapNode, config, (ifc.STORAGE_BUS, ifc.STORAGE_STATE))
    steps = step_count(config)
    for step in range(steps):
        charge_c, square_a2s = charge_at(step)
        bus.give(ifc.DC_OUTPUT, step, ifc.DcOutput(charge_c, square_a2s, 0.0))
    return config, bus, steps


def test_each_step_takes_its_charge_and_publishes_the_bus_for_the_next():
    config, bus, steps = run([])
    try:
        block = build_rectifier_supercap(config)
        heard_bus = bus.heard[ifc.STORAGE_BUS.name]
        assert sorted(heard_bus) == list(range(steps + 1))
        for step in range(steps):
            assert heard_bus[step] == pytest.approx(
                (*block.thevenin(), block.capacitor_voltage_v), rel=1e-14
            )
            stepped = block.step(*charge_at(step))
            state = bus.heard[ifc.STORAGE_STATE.name][step]
            assert state.capacitor_voltage_v == pytest.approx(stepped.capacitor_voltage_v, rel=1e-6)
            assert state.voltage_v == pytest.approx(stepped.terminal_voltage_v, rel=1e-6)
        ledger = bus.node.ledger_values()
        assert ledger["final_capacitor_voltage_v"] == block.capacitor_voltage_v
        assert ledger["load_j"] == pytest.approx(block.ledger.load_j, rel=1e-14)
        assert bus.node.warnings == []
    finally:
        bus.close()


def test_a_full_capacitor_is_warned_of_once():
    _, bus, _ = run(["rectifier_supercap.initial_voltage_v=48.0"], duration_s=0.02)
    try:
        assert len(bus.node.warnings) == 1 and "shunted" in bus.node.warnings[0]
        state = bus.heard[ifc.STORAGE_STATE.name][5]
        assert state.power_supply_health == BatteryState.POWER_SUPPLY_HEALTH_OVERVOLTAGE
    finally:
        bus.close()
