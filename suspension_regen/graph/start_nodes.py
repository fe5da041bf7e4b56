"""A run's nodes started: each corner's block nodes, and the whole vehicle's, composed in this
process on their local buses or started as processes, each handed to the lifecycle driver."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from suspension_regen.graph.launched import Launched
from suspension_regen.graph.processes import (
    VEHICLE_MONITOR_NAMESPACE,
    Corner,
    OutsideNodes,
    node_arguments,
    vehicle_node_arguments,
)
from suspension_regen.model.kinds import Exchange
from suspension_regen.nodes.registry import block_node_classes

if TYPE_CHECKING:
    from suspension_regen.nodes.block_node import BlockNode


def start_block_nodes(
    launched: Launched,
    corners: list[Corner],
    buses: list[Any],
    params_files: list[Path],
    realtime: bool,
    node_names: tuple[str, ...],
    outside: OutsideNodes,
) -> None:
    """Each corner's block nodes (of ``node_names``, less the corner's outside ones): composed here
    on its local bus (appended to the launched nodes one by one, so that each made before an
    interrupt is destroyed), or started as processes."""
    nodes, children, context = launched.nodes, launched.children, launched.context
    lifecycle = launched.lifecycle
    for corner, bus, params_file in zip(corners, buses, params_files, strict=True):
        outside_blocks = outside.of_corner(corner.namespace)
        started = tuple(name for name in node_names if name not in outside_blocks)
        if bus is not None:
            made = len(nodes)
            node_bus = bus
            if corner.full_car and corner.config["sim.exchange"] == Exchange.PIPELINED:
                # its linkage and controller hear every corner's force
                from suspension_regen.nodes.full_car import RoutedBus

                node_bus = RoutedBus(
                    {each.namespace: own for each, own in zip(corners, buses, strict=True)},
                    own=corner.namespace,
                )
            nodes.extend(
                node_class(
                    shared_values=corner.config.values,
                    local_bus=node_bus,
                    outside_topics=outside.topics(corner.namespace),
                    context=context,
                    cli_args=node_arguments(
                        node_class.block,
                        params_file,
                        corner.namespace,
                        realtime,
                        corner.clock,
                        managed=True,
                        full_car=corner.full_car,
                    ),
                )
                for node_class in block_node_classes()
                if node_class.block in started
            )
            for node in nodes[made:]:
                lifecycle.add_composed(node)
            if len(nodes) > made:
                bus.attach(nodes[made])  # its resume timers on the corner's own clock
        else:
            children.start(params_file, corner, realtime, len(corners) > 1, started)
            for name in started:
                lifecycle.add_process(
                    launched.monitor_node, f"{corner.namespace.rstrip('/')}/{name}"
                )


def start_vehicle_nodes(
    launched: Launched,
    corners: list[Corner],
    buses: list[Any],
    params_files: list[Path],
    vehicle_file: Path | None,
    shared_bus: bool,
) -> None:
    """The whole vehicle's nodes under ``/vehicle``: the full car (with a body) and the shared
    bus, composed on the corners' routed buses or started as processes."""
    nodes, children, context = launched.nodes, launched.children, launched.context
    from suspension_regen.nodes.full_car import FullCarNode, RoutedBus
    from suspension_regen.nodes.shared_bus import SharedBusNode

    vehicle_nodes: list[tuple[type[BlockNode], str, Path | None]] = []
    if vehicle_file is not None:
        vehicle_nodes.append((FullCarNode, "full_car", vehicle_file))
    if shared_bus:
        vehicle_nodes.append((SharedBusNode, "shared_bus", None))
    lifecycle = launched.lifecycle
    for node_class, module, description in vehicle_nodes:
        if buses[0] is not None:
            routed = RoutedBus(
                {corner.namespace: bus for corner, bus in zip(corners, buses, strict=True)}
            )
            nodes.append(
                node_class(
                    shared_values=corners[0].config.values,
                    local_bus=routed,
                    context=context,
                    cli_args=vehicle_node_arguments(params_files[0], description, managed=True),
                )
            )
            lifecycle.add_composed(nodes[-1])
        else:
            children.start_vehicle_node(module, params_files[0], description)
            lifecycle.add_process(launched.monitor_node, f"{VEHICLE_MONITOR_NAMESPACE}/{module}")
