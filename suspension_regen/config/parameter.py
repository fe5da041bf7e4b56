"""One parameter's declaration (type, default, unit, allowed values, meaning) and the check of a
value against it; the node names that own the keys.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, cast

from suspension_regen.errors import ConfigError

NODE_NAMES = (
    "road_profile",
    "quarter_car",
    "linkage_generator",
    "rectifier_supercap",
    "active_controller",
)
GLOBAL_SECTION = "/**"

Value = bool | int | float | str | list[str] | list[float]


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: type, default, unit, allowed values and meaning."""

    key: str
    default: Value
    unit: str
    description: str
    minimum: float | None = None
    maximum: float | None = None
    minimum_exclusive: bool = False
    choices: tuple[str, ...] | None = None

    @property
    def node(self) -> str:
        """The node owning the key, or ``/**`` for keys every node shares."""
        head = self.key.split(".", 1)[0]
        return head if head in NODE_NAMES else GLOBAL_SECTION

    @property
    def name(self) -> str:
        """The ROS parameter name inside its node."""
        return self.key if self.node == GLOBAL_SECTION else self.key.split(".", 1)[1]

    @property
    def kind(self) -> type:
        """Python type of the value (for lists, of each element)."""
        value = self.default[0] if isinstance(self.default, list) else self.default
        return type(value)

    @property
    def is_list(self) -> bool:
        """Whether the value is an array parameter."""
        return isinstance(self.default, list)

    def _shown(self, bound: float) -> str:
        return str(int(bound)) if self.kind is int else f"{bound:g}"

    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        if self.choices is not None:
            return "one of " + ", ".join(self.choices)
        kind = {float: "float", int: "integer", str: "string", bool: "boolean"}[self.kind]
        article = "an" if kind == "integer" else "a"
        if self.minimum is None and self.maximum is None:
            bounds = ""
        else:
            low = "(" if self.minimum_exclusive else "["
            lo = "-inf" if self.minimum is None else self._shown(self.minimum)
            hi = "inf" if self.maximum is None else self._shown(self.maximum)
            bounds = f" in {low}{lo}, {hi}]"
        return f"a list of {kind}s{bounds}" if self.is_list else f"{article} {kind}{bounds}"


def _describe(value: Any) -> str:
    return f"{type(value).__name__} {value!r}"


def check_value(spec: ParameterSpec, value: Any) -> Value:
    """Return ``value`` if ``spec`` allows it.

    Raises:
        ConfigError: wrong type, NaN or infinity, out of range, or not a choice.
    """
    if spec.is_list:
        if not isinstance(value, list) or not value:
            raise ConfigError(
                f"{spec.key}: {_describe(value)} is not allowed; expected {spec.allowed()}"
                " (non-empty)"
            )
        items = [
            _check_scalar(spec, item, f"{spec.key}[{index}]") for index, item in enumerate(value)
        ]
        return cast(Value, items)
    return _check_scalar(spec, value, spec.key)


def _check_scalar(spec: ParameterSpec, value: Any, where: str) -> bool | int | float | str:
    kind = spec.kind
    wrong_type = type(value) is not kind
    if wrong_type:
        hint = f" (write {float(value)!r})" if kind is float and type(value) is int else ""
        raise ConfigError(
            f"{where}: {_describe(value)} has the wrong type; expected {spec.allowed()}{hint}"
        )
    if spec.choices is not None and value not in spec.choices:
        raise ConfigError(f"{where}: {value!r} is not allowed; expected {spec.allowed()}")
    if kind in (int, float):
        if not math.isfinite(value):
            raise ConfigError(
                f"{where}: {value!r} is not a finite number; expected {spec.allowed()}"
            )
        below = spec.minimum is not None and (
            value <= spec.minimum if spec.minimum_exclusive else value < spec.minimum
        )
        above = spec.maximum is not None and value > spec.maximum
        if below or above:
            raise ConfigError(f"{where}: {value!r} is out of range; expected {spec.allowed()}")
    return cast(bool | int | float | str, value)
