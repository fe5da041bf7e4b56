"""A block node's parameters as ROS sees them: schema values to and from ROS parameter values,
each key's descriptor (description and unit, range, read-only), and the keys of the params files
on a node's command line."""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)

from suspension_regen.config import SPECS, Value, load_params_file


def python_value(value: Any) -> Any:
    """A ROS parameter value as the schema's checks take it (arrays as lists of floats)."""
    if isinstance(value, (list, tuple)) or type(value).__name__ == "array":
        return [float(item) if isinstance(item, float) else item for item in value]
    return value


def descriptor(spec_key: str, name: str, read_only: bool) -> ParameterDescriptor:
    """The ROS descriptor of schema key ``spec_key`` declared as ``name``: type, description with
    its unit, what is allowed, range, read-only."""
    spec = SPECS[spec_key]
    kinds = {
        bool: ParameterType.PARAMETER_BOOL,
        int: ParameterType.PARAMETER_INTEGER,
        float: ParameterType.PARAMETER_DOUBLE,
        str: ParameterType.PARAMETER_STRING,
    }
    arrays = {
        float: ParameterType.PARAMETER_DOUBLE_ARRAY,
        str: ParameterType.PARAMETER_STRING_ARRAY,
        int: ParameterType.PARAMETER_INTEGER_ARRAY,
    }
    descriptor = ParameterDescriptor(
        name=name,
        type=arrays[spec.kind] if spec.is_list else kinds[spec.kind],
        description=f"{spec.description}" + (f" [{spec.unit}]" if spec.unit else ""),
        additional_constraints=spec.allowed(),
        read_only=read_only,
    )
    low, high = spec.minimum, spec.maximum
    if low is not None and high is not None and not spec.is_list:
        if spec.kind is float:
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(low), to_value=float(high))
            ]
        elif spec.kind is int:
            descriptor.integer_range = [IntegerRange(from_value=int(low), to_value=int(high))]
    return descriptor


def params_file_values(arguments: list[str]) -> dict[str, Value]:
    """Every key the ``--params-file`` arguments of a node's ROS arguments set (the graph's shared
    file, when the launcher started the node).
    """
    values: dict[str, Value] = {}
    for flag, path in itertools.pairwise(arguments):
        if flag == "--params-file":
            values.update(load_params_file(Path(path)))
    return values
