"""Energy-regenerating vehicle suspension simulated as a ROS 2 node graph.

Layers, bottom up (``docs/development.md``): ``model`` (the physics, no ROS); ``config`` (the
schema, params files, rules); ``recording`` (the bag format); ``blocks``, ``metrics`` and the
offline runners (``simulation``, ``vehicle``, ``ride``); ``nodes`` (the rclpy nodes); ``graph``
(launching and supervising a run); ``tools`` (evaluate, replay, recover) and ``studies``; ``cli``.
Errors are in ``errors``.
"""

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "bench_rig",
    "blocks",
    "cli",
    "collection",
    "config",
    "console",
    "convergence",
    "data",
    "errors",
    "files",
    "graph",
    "identify",
    "interrupts",
    "metrics",
    "model",
    "nodes",
    "plots",
    "progress",
    "recording",
    "reference",
    "ride",
    "simulation",
    "studies",
    "tools",
    "trace_columns",
    "vehicle",
]
