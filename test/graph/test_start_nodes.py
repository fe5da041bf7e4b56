"""A run's nodes started in this process: each corner's block nodes, less those an outside node
stands in for, composed on the corner's bus under its namespace, managed by the launcher's
lifecycle driver."""

import pytest

from suspension_regen.config import NODE_NAMES, resolve
from suspension_regen.graph.launched import Launched
from suspension_regen.graph.processes import NO_OUTSIDE_NODES, Corner, OutsideNodes
from suspension_regen.graph.run_info import plain_yaml
from suspension_regen.graph.start_nodes import start_block_nodes
from suspension_regen.nodes.transport import LocalBus


@pytest.mark.parametrize(
    ("outside", "started"),
    [
        (NO_OUTSIDE_NODES, NODE_NAMES),
        (
            OutsideNodes(frozenset({"active_controller"})),
            tuple(name for name in NODE_NAMES if name != "active_controller"),
        ),
    ],
)
def test_a_corners_nodes_are_composed_under_its_namespace_and_managed(tmp_path, outside, started):
    import rclpy

    config = resolve(None, [], 0.01)
    params_file = tmp_path / "params.yaml"
    params_file.write_text(plain_yaml(config.to_params_file()))
    launched = Launched(rclpy.Context())
    try:
        launched.begin("/start_nodes_test")
        corner = Corner("/start_nodes_test", config)
        start_block_nodes(
            launched, [corner], [LocalBus()], [params_file], False, NODE_NAMES, outside
        )
        composed = launched.nodes[1:]  # the launcher's own node first
        assert [node.get_name() for node in composed] == list(started)
        assert {node.get_namespace() for node in composed} == {"/start_nodes_test"}
        assert all(node.managed and node.local_bus is not None for node in composed)
        assert all(node.lifecycle_state() == "unconfigured" for node in composed)
    finally:
        launched.stop(faulted=False)
    assert not launched.context.ok()
