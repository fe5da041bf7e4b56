"""``main()`` of a block node's own process: ROS up, the node spun until it is shut down (Ctrl-C,
SIGTERM), everything torn down, and the process ended with the node's exit status."""

from __future__ import annotations

import os
import sys
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.utilities import get_default_context

from suspension_regen.collection import StepCollector
from suspension_regen.errors import ConfigError, DivergenceError
from suspension_regen.nodes.block_node import BlockNode
from suspension_regen.nodes.interfaces import NodePhase
from suspension_regen.nodes.node_parameters import params_file_values
from suspension_regen.nodes.spinning import SliceSpinner


def run_node(node_class: type[BlockNode], args: list[str] | None = None) -> int:
    """``main()`` of a block node: start, spin until shut down (Ctrl-C, SIGTERM), clean up, and end
    the process with its exit status.

    The events executor spins in slices (:class:`SliceSpinner`): its ``spin()`` busy-waits and
    does not see the shutdown a signal triggers. Once the executor, the node and its DDS
    participant are destroyed (their shared memory released), the process leaves at once: the
    interpreter's and Fast DDS's own teardown took over a second per process when a vehicle's
    twenty nodes stopped together on two cores, past the launcher's grace.
    """
    arguments = args if args is not None else sys.argv
    rclpy.init(args=arguments)
    node: BlockNode | None = None
    executor: Any = None
    collector = StepCollector()
    status = 0
    try:
        node = node_class(shared_values=params_file_values(arguments))
        executor = EventsExecutor()
        executor.add_node(node)
        collector.start()
        spinner = SliceSpinner(executor, node)
        settled = False
        while rclpy.ok():
            spinner.spin_slice()
            if not settled and node.phase == NodePhase.RUNNING:
                collector.settled()
                settled = True
            collector.tick()
    except ConfigError as error:
        print(f"{node_class.block}: error: {error}", file=sys.stderr)
        status = 2
    except DivergenceError as error:
        print(f"{node_class.block}: error: {error}", file=sys.stderr)
        status = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        collector.stop()
        if executor is not None:
            executor.shutdown()  # it holds the context, which then could not release its DDS
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
        get_default_context().destroy()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
