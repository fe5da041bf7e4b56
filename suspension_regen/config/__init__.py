"""Run configuration: the parameter schema, ROS params files and validation.

The package holds the schema (``parameter``, one ``sections`` module per owning block,
``schema``), the cross-key ``rules``, ``params_file`` reading and ``resolved`` configs; this
module names what the rest of the package uses.

One schema serves the offline runner, the CLI and (later) the ROS nodes. A config
file is a ROS 2 params file::

    /**:
      ros__parameters:
        sim:
          rate_hz: 1000.0
    road_profile:
      ros__parameters:
        grade: B

Keys are flat and dotted: ``sim.rate_hz`` applies to every node (the ``/**``
section), ``road_profile.grade`` is parameter ``grade`` of node ``road_profile``.
Types are as strict as ROS's: ``250`` is an integer and is refused where a double
is declared (write ``250.0``).
"""

from suspension_regen.config.parameter import (
    GLOBAL_SECTION,
    NODE_NAMES,
    ParameterSpec,
    Value,
    check_value,
)
from suspension_regen.config.params_file import (
    default_config_path,
    load_params_file,
    parse_override,
    parse_params_document,
)
from suspension_regen.config.resolved import (
    HARVEST_ONLY_CAR,
    Config,
    resolve,
    resolve_values,
    with_values,
)
from suspension_regen.config.rules import check_consistency
from suspension_regen.config.schema import LIVE_KEYS, SCHEMA, SPECS

__all__ = [
    "GLOBAL_SECTION",
    "HARVEST_ONLY_CAR",
    "LIVE_KEYS",
    "NODE_NAMES",
    "SCHEMA",
    "SPECS",
    "Config",
    "ParameterSpec",
    "Value",
    "check_consistency",
    "check_value",
    "default_config_path",
    "load_params_file",
    "parse_override",
    "parse_params_document",
    "resolve",
    "resolve_values",
    "with_values",
]
