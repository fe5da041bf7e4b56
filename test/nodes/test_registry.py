"""The one table of the graph's nodes: every block of the schema has its node class, in the
schema's node order, each living in the module its process runs."""

from suspension_regen.config import NODE_NAMES
from suspension_regen.nodes.registry import (
    NODE_CLASSES,
    VEHICLE_NODE_MODULES,
    block_node_classes,
    node_module,
)


def test_every_block_has_its_node_class_in_the_schemas_order():
    classes = block_node_classes()
    assert [node_class.block for node_class in classes] == list(NODE_NAMES)
    for node_class in classes:
        assert node_class.__module__ == node_module(node_class.block)


def test_the_vehicle_nodes_run_their_own_modules():
    assert set(VEHICLE_NODE_MODULES) == {"full_car", "shared_bus"}
    assert not set(VEHICLE_NODE_MODULES) & set(NODE_CLASSES)
    assert node_module("full_car") == "suspension_regen.nodes.full_car"
