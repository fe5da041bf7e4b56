"""A full car's corner under the pipelined exchange: the inputs its linkage and controller step
on, and its state from the full car's prediction corrected with every corner's force."""

import pytest

from suspension_regen.model.kinds import CORNERS
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.nodes.active_controller import ActiveControllerNode
from suspension_regen.nodes.coupled_corners import CoupledCorners, corner_of
from suspension_regen.nodes.interfaces import (
    LINKAGE_FORCE,
    PLANT_CORNER_SENSITIVITY,
    PLANT_PREDICTION,
    PLANT_SENSITIVITY,
    corner_sensitivity,
    corner_sensitivity_of,
    plant_joints,
)
from suspension_regen.nodes.linkage_generator import LinkageGeneratorNode

MASSES = (300.0, 40.0)


def joints(values, force):
    return plant_joints(QuarterCarState(*values), 0.0, *MASSES, force)


def test_the_linkage_hears_the_other_corners_forces_and_the_controller_all_four():
    linkage = CoupledCorners("/rear_left", LinkageGeneratorNode.pipelined_inputs, False)
    controller = CoupledCorners("/rear_left", ActiveControllerNode.pipelined_inputs, True)
    for coupled, own_heard in ((linkage, False), (controller, True)):
        names = [item.topic.name for item in coupled.inputs]
        assert PLANT_SENSITIVITY.name not in names and PLANT_CORNER_SENSITIVITY.name in names
        assert PLANT_PREDICTION.name in names
        others = [f"/{corner}/{LINKAGE_FORCE.name}" for corner in CORNERS if corner != "rear_left"]
        assert set(others) <= set(names)
        assert (LINKAGE_FORCE.name in names) is own_heard
        assert "/rear_left/linkage/force" not in names
        assert all(item.lag == 1 and item.first_step == 1 for item in coupled.inputs[-3:])


def test_a_corners_state_is_its_prediction_moved_by_every_corners_change_of_force():
    """Step 1 corrects with each force against zero, step 2 with each force's change since."""
    coupled = CoupledCorners("/front_right", LinkageGeneratorNode.pipelined_inputs, False)
    prediction = [0.1 * (field + 1) for field in range(9)]
    per_newton = [[1e-4 * (corner + 1) * (field + 1) for field in range(9)] for corner in range(4)]
    sensitivity_bytes = corner_sensitivity(
        0, [joints(per_newton[corner], float(corner == 1)) for corner in range(4)]
    )
    messages = {
        PLANT_PREDICTION.name: joints(prediction, 0.0),
        PLANT_CORNER_SENSITIVITY.name: corner_sensitivity_of(sensitivity_bytes),
    }
    forces = {"front_left": 100.0, "rear_left": -50.0, "rear_right": 20.0}
    own = 300.0
    for step_forces in (forces, {key: 2.0 * value for key, value in forces.items()}):
        for corner, force in step_forces.items():
            messages[f"/{corner}/{LINKAGE_FORCE.name}"] = force
        state = coupled.state(messages, own, *MASSES)
        changes = [
            step_forces["front_left"],
            own,
            step_forces["rear_left"],
            step_forces["rear_right"],
        ]
        if step_forces is not forces:
            changes = [change / 2.0 for change in changes]
            changes[1] = 0.0
        expected = [
            prediction[field] + sum(per_newton[c][field] * changes[c] for c in range(4))
            for field in range(9)
        ]
        assert list(state) == pytest.approx(expected, rel=1e-12)


def test_a_full_car_corner_outside_a_corners_namespace_is_refused():
    with pytest.raises(ValueError, match="runs under one of /front_left"):
        corner_of("/suspension")
