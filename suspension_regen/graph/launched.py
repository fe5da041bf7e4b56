"""What a run has started in this process, and the one way it is all stopped: the node processes,
the nodes composed here (and what drives their lifecycle), the events executor, the recorder,
the servers beside the graph and the ROS context."""

from __future__ import annotations

import contextlib
from typing import Any

from suspension_regen.graph.lifecycle import LifecycleDriver
from suspension_regen.graph.processes import ChildProcesses
from suspension_regen.graph.shared_memory import remove_stale_shared_memory
from suspension_regen.interrupts import note_signals
from suspension_regen.recording.bag import BagWriter


class Launched:
    """What a run has started, for :meth:`stop` to end whatever happened: the node processes
    and the nodes in this process, the executor, the recorder, the servers beside the graph
    (Foxglove) and the ROS context."""

    def __init__(self, context: Any) -> None:
        self.context = context
        self.children = ChildProcesses()
        self.nodes: list[Any] = []
        self.recorder: BagWriter | None = None
        self.executor: Any = None
        self.lifecycle = LifecycleDriver()
        """Takes the nodes started here, and the node processes, through their lifecycle."""
        self.monitor_node: Any = None
        """The launcher's own node (the run monitors', and the lifecycle services' client)."""
        self.beside = contextlib.ExitStack()

    def begin(self, monitor_namespace: str) -> tuple[Any, Any]:
        """ROS in this run's own context (its signal handlers left to ours), the events
        executor, and the launcher's own node under ``monitor_namespace``."""
        import rclpy
        from rclpy.experimental import EventsExecutor
        from rclpy.signals import SignalHandlerOptions

        rclpy.init(
            args=["suspension-regen"],
            context=self.context,
            signal_handler_options=SignalHandlerOptions.NO,
        )
        self.executor = EventsExecutor(context=self.context)
        monitor_node = rclpy.create_node(
            "run_monitor", namespace=monitor_namespace, context=self.context
        )
        self.nodes.append(monitor_node)
        self.monitor_node = monitor_node
        return self.executor, monitor_node

    def spin(self, monitor_node: Any) -> Any:
        """Every node started in this process on the executor, spun in slices."""
        from suspension_regen.nodes.spinning import SliceSpinner

        for node in self.nodes:
            self.executor.add_node(node)
        return SliceSpinner(self.executor, monitor_node)

    def stop(self, faulted: bool) -> None:
        """Stop every node and close the bag; after a fault or a node that had to be killed,
        remove the shared memory no live process holds."""
        import rclpy

        note_signals()  # a signal while stopping is kept for after: the run ends as interrupted
        recorder = self.recorder
        killed = self.children.stop(recorder.close if recorder is not None else None)
        if self.executor is not None:
            self.executor.shutdown()
        self.beside.close()
        for node in self.nodes:
            node.destroy_node()
        if self.context.ok():
            rclpy.shutdown(context=self.context)
        if faulted or killed:
            remove_stale_shared_memory()
