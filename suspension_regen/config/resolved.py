"""A resolved run configuration: defaults, then a params file, then overrides, all checked; and
the presets, named sets of overrides.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from suspension_regen.config.parameter import GLOBAL_SECTION, Value, check_value
from suspension_regen.config.params_file import (
    default_config_path,
    load_params_file,
    parse_override,
    unknown_key,
)
from suspension_regen.config.rules import check_consistency
from suspension_regen.config.schema import SCHEMA, SPECS
from suspension_regen.model.kinds import ControllerMode

HARVEST_ONLY_CAR: tuple[str, ...] = (
    "active_controller.mode=regen",
    "linkage_generator.clutch=one_way",
    "linkage_generator.stroke_ratio=0.5",
    "rectifier_supercap.rated_voltage_v=32.0",
    "rectifier_supercap.initial_voltage_v=12.0",
    "rectifier_supercap.load_resistance_ohm=100.0",
)
"""Overrides of the default config that make the harvest-only car: the paper's one-way clutch at a
0.5 lever, a 32 V supercapacitor starting at 12 V.
"""


@dataclass(frozen=True)
class Config:
    """A complete, validated set of parameter values (defaults filled in)."""

    values: Mapping[str, Value]
    source: str = "defaults"
    overrides: tuple[str, ...] = field(default=())

    def __getitem__(self, key: str) -> Any:
        return self.values[key]

    @property
    def has_energy_chain(self) -> bool:
        """Whether the linkage, generator and bus replace the damper (every mode but
        ``passive``)."""
        return bool(self.values["active_controller.mode"] != ControllerMode.PASSIVE)

    def to_params_file(self) -> dict[str, Any]:
        """The config as a ROS 2 params-file mapping, nested per node; ``/**/NODE`` sections match
        the node in any namespace.
        """
        document: dict[str, Any] = {}
        for spec in SCHEMA:
            section_name = (
                spec.node if spec.node == GLOBAL_SECTION else f"{GLOBAL_SECTION}/{spec.node}"
            )
            section = document.setdefault(section_name, {"ros__parameters": {}})["ros__parameters"]
            *parents, leaf = spec.name.split(".")
            for part in parents:
                section = section.setdefault(part, {})
            section[leaf] = self.values[spec.key]
        return document


def with_values(config: Config, values: Mapping[str, Value]) -> Config:
    """A copy of ``config`` with ``values`` set, each checked against the schema and all together
    for consistency.
    """
    merged = dict(config.values)
    for key, value in values.items():
        if key not in SPECS:
            raise unknown_key(key, "with_values")
        merged[key] = check_value(SPECS[key], value)
    check_consistency(merged)
    return Config(values=merged, source=config.source, overrides=config.overrides)


def resolve(
    path: Path | None = None,
    overrides: list[str] | tuple[str, ...] = (),
    duration_s: float | None = None,
) -> Config:
    """Defaults, then the params file, then ``--set`` overrides, then ``--duration``; all
    validated.
    """
    source = path if path is not None else default_config_path()
    return resolve_values(load_params_file(source), str(source), overrides, duration_s)


def resolve_values(
    file_values: Mapping[str, Value],
    source: str,
    overrides: list[str] | tuple[str, ...] = (),
    duration_s: float | None = None,
) -> Config:
    """:func:`resolve` of a params file already read (``file_values``, from ``source``): for a
    process that has the file's values but not the file (a study's worker)."""
    values: dict[str, Value] = {spec.key: spec.default for spec in SCHEMA}
    values.update(file_values)
    for text in overrides:
        key, value = parse_override(text)
        values[key] = value
    if duration_s is not None:
        values["sim.duration_s"] = check_value(SPECS["sim.duration_s"], float(duration_s))
    check_consistency(values)
    return Config(values=values, source=source, overrides=tuple(overrides))
