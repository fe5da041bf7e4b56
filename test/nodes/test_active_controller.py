"""The controller's node steps its block as the offline runner does (each step's command from the
plant's state and the bus as it stood), and refuses a live change into or out of ``passive``,
a different suspension."""

import pytest
from node_harness import Composed
from rclpy.parameter import Parameter

from suspension_regen.blocks import build_controller
from suspension_regen.config import SPECS, resolve
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.active_controller import ActiveControllerNode
from suspension_regen.simulation import simulate


@pytest.fixture
def drive():
    config = resolve(None, ["road_profile.grade=C", "active_controller.mode=energy_aware"], 0.05)
    controller = Composed(ActiveControllerNode, config, (ifc.FORCE_COMMAND, ifc.DRIVE_MODE))
    yield config, simulate(config).trace, controller
    controller.close()


def test_each_command_is_the_blocks_for_that_state_and_bus(drive):
    config, trace, controller = drive
    block = build_controller(config)
    masses = (config["quarter_car.body_mass_kg"], config["quarter_car.wheel_mass_kg"])
    for step in range(len(trace["time_s"])):
        state = QuarterCarState(*(trace[name][step] for name in QuarterCarState._fields))
        voltage = 40.0 + 0.1 * step
        controller.give(ifc.PLANT_STATE, step, ifc.plant_joints(state, 0.0, *masses, 0.0))
        controller.give(ifc.STORAGE_BUS, step, ifc.StorageBus(voltage, 0.1, voltage))
        heard = ifc.plant_state_of(ifc.plant_joints(state, 0.0, *masses, 0.0), *masses)
        expected = block.step(heard, voltage)
        assert controller.heard[ifc.FORCE_COMMAND.name][step] == expected.force_n, step
        assert controller.heard[ifc.DRIVE_MODE.name][step] == expected.drive, step
    assert any(controller.heard[ifc.FORCE_COMMAND.name].values())


def test_a_live_change_into_passive_is_refused_and_another_mode_taken(drive):
    _, _, controller = drive
    name = SPECS["active_controller.mode"].name
    (refused,) = controller.node.set_parameters([Parameter(name, value="passive")])
    assert not refused.successful and "passive is a different suspension" in refused.reason
    (taken,) = controller.node.set_parameters([Parameter(name, value="active_skyhook")])
    assert taken.successful
