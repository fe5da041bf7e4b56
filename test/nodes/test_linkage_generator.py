"""The linkage-generator's node steps its block as the offline runner does: each step's force,
bus charge, linkage state and power from the plant's state, the command, the drive and the bus
as it stood; a passive car's node publishes zeros; an inverter drive on a compliant linkage is
warned of and run as a diode bridge."""

import pytest
from node_harness import Composed

from suspension_regen.blocks import build_linkage_generator
from suspension_regen.config import resolve
from suspension_regen.model.kinds import Drive, TorsionModel
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.linkage_generator import LinkageGeneratorNode
from suspension_regen.simulation import simulate

OUTPUTS = (ifc.LINKAGE_FORCE, ifc.DC_OUTPUT, ifc.LINKAGE_STATE, ifc.ENERGY_POWER)


def fed(overrides, drive=None):
    """The node given a grade C drive's plant states, commands and drives, and a bus; and the
    block stepped on what the node heard."""
    config = resolve(
        None, ["road_profile.grade=C", "road_profile.speed_kmh=60.0", *overrides], 0.05
    )
    trace = simulate(config).trace
    node = Composed(LinkageGeneratorNode, config, OUTPUTS)
    masses = (config["quarter_car.body_mass_kg"], config["quarter_car.wheel_mass_kg"])
    block = build_linkage_generator(config) if config.has_energy_chain else None
    rigid = config["linkage_generator.torsion_model"] == TorsionModel.RIGID
    expected = []
    for step in range(len(trace["time_s"])):
        state = QuarterCarState(*(trace[name][step] for name in QuarterCarState._fields))
        joints = ifc.plant_joints(state, 0.0, *masses, 0.0)
        command = float(trace["commanded_force_n"][step]) if "commanded_force_n" in trace else 0.0
        step_drive = drive or (
            list(Drive)[int(trace["drive_mode"][step])] if "drive_mode" in trace else Drive.OFF
        )
        node.give(ifc.PLANT_STATE, step, joints)
        node.give(ifc.FORCE_COMMAND, step, command)
        node.give(ifc.DRIVE_MODE, step, step_drive)
        node.give(ifc.STORAGE_BUS, step, ifc.StorageBus(45.0, 0.2, 45.0))
        if block is not None:
            heard = ifc.plant_state_of(joints, *masses)
            expected.append(
                block.step(
                    heard.suspension_travel_m,
                    heard.body_velocity_mps - heard.wheel_velocity_mps,
                    heard.body_accel_mps2 - heard.wheel_accel_mps2,
                    45.0,
                    0.2,
                    command,
                    step_drive if rigid else Drive.OFF,  # what the node runs it as
                )
            )
    return node, block, expected


def test_each_step_publishes_the_blocks_response():
    node, block, expected = fed([])
    try:
        forces = node.heard[ifc.LINKAGE_FORCE.name]
        for step, harvest in enumerate(expected):
            assert forces[step] == harvest.force_n, step
            assert node.heard[ifc.DC_OUTPUT.name][step] == (
                harvest.dc_charge_c,
                harvest.dc_square_a2s,
                harvest.dc_energy_j,
            )
            power = node.heard[ifc.ENERGY_POWER.name][step]
            assert power.bus_power_w == pytest.approx(harvest.dc_energy_j * 1000.0, rel=1e-12)
        assert any(forces.values())
        assert node.node.ledger_values()["gear_j"] == block.ledger.gear_j
    finally:
        node.close()


def test_a_passive_cars_node_publishes_zeros_and_books_nothing():
    node, block, _ = fed(["active_controller.mode=passive"])
    try:
        assert block is None
        assert set(node.heard[ifc.LINKAGE_FORCE.name].values()) == {0.0}
        assert node.node.ledger_values() == {}
    finally:
        node.close()


def test_an_inverter_drive_on_a_compliant_linkage_runs_as_a_diode_bridge_and_says_so():
    compliant = [
        "linkage_generator.torsion_model=thin_walled_cylinder",
        "active_controller.mode=regen",
    ]
    node, _, expected = fed(
        [*compliant, "linkage_generator.clutch=one_way"], drive=Drive.REGENERATE
    )
    try:
        assert any("needs a rigid linkage" in warning for warning in node.node.warnings)
        forces = node.heard[ifc.LINKAGE_FORCE.name]
        assert [forces[step] for step in range(len(expected))] == [h.force_n for h in expected]
    finally:
        node.close()
