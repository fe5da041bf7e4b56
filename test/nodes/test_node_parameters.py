"""A schema key as ROS sees it: its descriptor's type, description with unit, allowed values and
range; ROS arrays back to lists; the keys of the params files on a node's command line."""

import array

from rcl_interfaces.msg import ParameterType

from suspension_regen.config import SPECS, default_config_path, load_params_file
from suspension_regen.nodes.node_parameters import descriptor, params_file_values, python_value


def test_a_float_keys_descriptor_carries_its_unit_and_range():
    spec = SPECS["quarter_car.body_mass_kg"]
    described = descriptor(spec.key, spec.name, read_only=True)
    assert described.type == ParameterType.PARAMETER_DOUBLE
    assert described.read_only and "[kg]" in described.description
    (span,) = described.floating_point_range
    assert (span.from_value, span.to_value) == (spec.minimum, spec.maximum)


def test_a_choice_keys_descriptor_names_what_is_allowed():
    spec = SPECS["linkage_generator.clutch"]
    described = descriptor(spec.key, spec.name, read_only=False)
    assert described.type == ParameterType.PARAMETER_STRING and not described.read_only
    for choice in ("one_way", "locked", "dual"):
        assert choice in described.additional_constraints
    assert not described.floating_point_range and not described.integer_range


def test_ros_arrays_become_lists_and_scalars_stay():
    assert python_value(array.array("d", [1.0, 2.5])) == [1.0, 2.5]
    assert python_value(("B", "C")) == ["B", "C"]
    assert python_value(3.0) == 3.0


def test_the_params_files_on_a_nodes_command_line_give_their_keys():
    shipped = default_config_path()
    arguments = ["node", "--ros-args", "-p", "x:=1", "--params-file", str(shipped)]
    assert params_file_values(arguments) == load_params_file(shipped)
    assert params_file_values(["node", "--ros-args"]) == {}
