"""The run-info record a bag carries (``RUN_INFO``): the config, the namespace and, for a vehicle,
the body and corners, as plain YAML.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import yaml

from suspension_regen.blocks import step_count
from suspension_regen.config import Config
from suspension_regen.graph.processes import Corner


def run_info(config: Config, namespace: str) -> dict[str, str]:
    """What a recording stores to be re-run: the resolved config, seed, namespace, package
    version.
    """
    from suspension_regen import __version__

    return {
        "config": yaml.safe_dump(config.to_params_file(), sort_keys=False),
        "seed": str(config["road_profile.seed"]),
        "namespace": namespace,
        "rate_hz": repr(config["sim.rate_hz"]),
        "steps": str(step_count(config)),
        "package_version": __version__,
    }


def vehicle_run_info(
    corners: list[Corner], body: Any = None, shared_bus: bool = False
) -> dict[str, str]:
    """A vehicle recording's run info: the first corner's, as for one corner (so that tools that
    read one corner find it), under ``vehicle`` every corner's namespace and config, and under
    ``body`` the full car's body (when it has one), ``storage_bus: shared`` for one bus."""
    info = run_info(corners[0].config, corners[0].namespace)
    if body is not None:
        info["body"] = plain_yaml(dataclasses.asdict(body))
    if shared_bus:
        info["storage_bus"] = "shared"
    info["vehicle"] = plain_yaml(
        {
            corner.namespace.strip("/"): {
                "namespace": corner.namespace,
                "config": corner.config.to_params_file(),
            }
            for corner in corners
        }
    )
    return info


class _NoAliases(yaml.SafeDumper):
    """YAML without anchors: rcl's params-file parser refuses aliases (corners share values)."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def plain_yaml(document: dict[str, Any]) -> str:
    return yaml.dump(document, Dumper=_NoAliases, sort_keys=False)
