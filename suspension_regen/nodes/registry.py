"""Where each block's node lives: its module (the one a node process runs with ``-m``) and its
class, in the schema's node order; the one table the launcher starts nodes from."""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from suspension_regen.config import NODE_NAMES

if TYPE_CHECKING:
    from suspension_regen.nodes.block_node import BlockNode

NODE_CLASSES: dict[str, tuple[str, str]] = {
    "road_profile": ("suspension_regen.nodes.road_profile", "RoadProfileNode"),
    "quarter_car": ("suspension_regen.nodes.quarter_car", "QuarterCarNode"),
    "linkage_generator": ("suspension_regen.nodes.linkage_generator", "LinkageGeneratorNode"),
    "rectifier_supercap": ("suspension_regen.nodes.rectifier_supercap", "RectifierSupercapNode"),
    "active_controller": ("suspension_regen.nodes.active_controller", "ActiveControllerNode"),
}
"""Each block's node: the module its process runs and the class in it (imported on use, so a
node's process loads only its own)."""


VEHICLE_NODE_MODULES: dict[str, str] = {
    "full_car": "suspension_regen.nodes.full_car",
    "shared_bus": "suspension_regen.nodes.shared_bus",
}
"""The nodes of a whole vehicle's (the full car's plant, the corners' one bus), by name."""


def node_module(node: str) -> str:
    """The module a node's process runs (``python -m MODULE``): a block's, or a vehicle's."""
    return NODE_CLASSES[node][0] if node in NODE_CLASSES else VEHICLE_NODE_MODULES[node]


def block_node_classes() -> list[type[BlockNode]]:
    """The five block node classes, in the schema's node order."""
    classes = []
    for name in NODE_NAMES:
        module, class_name = NODE_CLASSES[name]
        classes.append(getattr(importlib.import_module(module), class_name))
    return classes
