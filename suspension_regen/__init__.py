"""Energy-regenerating vehicle suspension simulated as a ROS 2 node graph.

Subpackages: ``model`` (the physics, no ROS), ``nodes`` (the rclpy nodes and the
launcher), ``recording`` (bags: write, evaluate, replay, recover). Modules beside them
compose the blocks (``blocks``, ``simulation``), configure runs (``config``), compute
metrics (``metrics``) and form the command line (``cli``). Errors are in ``errors``.
"""

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "bench_rig",
    "blocks",
    "cli",
    "config",
    "data",
    "errors",
    "files",
    "identify",
    "interrupts",
    "metrics",
    "model",
    "nodes",
    "plots",
    "recording",
    "ride",
    "simulation",
]
