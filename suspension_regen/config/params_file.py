"""ROS 2 params files: finding the shipped ones, reading one into flat dotted keys, and the
``KEY=VALUE`` overrides of the command line.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from suspension_regen.config.parameter import GLOBAL_SECTION, NODE_NAMES, Value, check_value
from suspension_regen.config.schema import SCHEMA, SPECS
from suspension_regen.errors import ConfigError


def default_config_path(name: str = "default.yaml") -> Path:
    """``config/NAME`` of the installed package (its ament share, under the environment's prefix,
    an ament prefix, or beside the package for ``pip install --target``), else of the source
    tree.
    """
    relative = Path("share") / "suspension_regen" / "config" / name
    beside = Path(__file__).resolve().parents[2]
    prefixes = [
        Path(sys.prefix),
        *(Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p),
        beside,
    ]
    candidates = [prefix / relative for prefix in prefixes] + [beside / "config" / name]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    raise ConfigError(f"cannot find the package's config/{name}; pass --config FILE")


def _flatten(section: Mapping[str, Any], prefix: str, where: str) -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for name, value in section.items():
        if not isinstance(name, str):
            raise ConfigError(f"{where}: parameter name {name!r} is not a string")
        dotted = f"{prefix}{name}"
        if isinstance(value, dict):
            flat.update(_flatten(value, dotted + ".", where))
        else:
            flat[dotted] = value
    return flat


def _node_of_section(section: str) -> str | None:
    if section == GLOBAL_SECTION:
        return GLOBAL_SECTION
    name = section.removeprefix("/**/").removeprefix("/")
    return name if name in NODE_NAMES else None


def unknown_key(key: str, where: str) -> ConfigError:
    node = key.split(".", 1)[0]
    same_node = [spec.key for spec in SCHEMA if spec.key.split(".", 1)[0] == node]
    allowed = (
        ", ".join(same_node)
        if same_node
        else ", ".join(sorted({spec.key.split(".", 1)[0] for spec in SCHEMA}))
    )
    return ConfigError(f"{where}: unknown key {key!r}; allowed: {allowed}")


def parse_params_document(document: Any, where: str) -> dict[str, Value]:
    """Flatten and validate a ROS params-file mapping into ``{key: value}`` (no defaults)."""
    if document is None:
        return {}
    if not isinstance(document, dict):
        raise ConfigError(
            f"{where}: expected a mapping of node names to 'ros__parameters', got"
            f" {type(document).__name__}"
        )
    values: dict[str, Value] = {}
    for section, body in document.items():
        node = _node_of_section(str(section))
        if node is None:
            allowed = ", ".join((GLOBAL_SECTION, *NODE_NAMES))
            raise ConfigError(f"{where}: unknown node section {section!r}; allowed: {allowed}")
        if (
            not isinstance(body, dict)
            or set(body) != {"ros__parameters"}
            or not isinstance(body["ros__parameters"], dict)
        ):
            raise ConfigError(
                f"{where}: section {section!r} must hold exactly one mapping, 'ros__parameters'"
            )
        prefix = "" if node == GLOBAL_SECTION else node + "."
        for key, value in _flatten(body["ros__parameters"], prefix, where).items():
            spec = SPECS.get(key)
            if spec is None or (node == GLOBAL_SECTION) != (spec.node == GLOBAL_SECTION):
                raise unknown_key(key, where)
            try:
                values[key] = check_value(spec, value)
            except ConfigError as error:
                raise ConfigError(f"{where}: {error}") from None
    return values


def load_params_file(path: Path) -> dict[str, Value]:
    """Read and validate a ROS params file (no defaults filled in)."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: config file not found") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as error:
        raise ConfigError(f"{path}: cannot read config file ({error.__class__.__name__})") from None
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{path}: malformed YAML{line}; expected a ROS 2 params file") from None
    return parse_params_document(document, str(path))


def _widen(value: Any) -> Any:
    """An integer, or a number YAML 1.1 reads as text (``2e-6``, ``nan``, ``inf``), as the float a
    ``--set`` user meant.
    """
    if type(value) is int:
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def parse_override(text: str) -> tuple[str, Value]:
    """Parse one ``--set key=value`` (value in YAML syntax; integers widen to floats where a float
    is declared).
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError(f"--set {text!r}: expected KEY=VALUE, for example road_profile.grade=C")
    spec = SPECS.get(key)
    if spec is None:
        raise unknown_key(key, "--set")
    try:
        value = yaml.safe_load(raw) if raw.strip() else raw
    except yaml.YAMLError:
        raise ConfigError(
            f"--set {key}: cannot parse value {raw!r}; expected {spec.allowed()}"
        ) from None
    if spec.kind is float:
        value = [_widen(v) for v in value] if isinstance(value, list) else _widen(value)
    if spec.kind is str and not isinstance(value, (str, list)):
        value = str(raw.strip())
    try:
        return key, check_value(spec, value)
    except ConfigError as error:
        raise ConfigError(f"--set {error}") from None
