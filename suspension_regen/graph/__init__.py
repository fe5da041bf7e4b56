"""Launching and supervising a run of the graph: the node processes, the run monitor, the
vehicle's whole-car audit, the stall rule, the run-info record, Fast DDS's shared-memory
clean-up, a real-time run's scheduling policy, and ``run_graph`` / ``run_vehicle_graph`` over
them (``run``)."""

__all__ = [
    "diagnostics",
    "launched",
    "lifecycle",
    "liveness",
    "monitor",
    "processes",
    "run",
    "run_info",
    "scheduling",
    "shared_memory",
    "start_nodes",
    "step_values",
    "vehicle_audit",
]
