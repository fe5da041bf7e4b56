"""The package's errors: each names what was wrong and, where it can, what is allowed.

The command line turns ``ConfigError`` and ``BagError`` into one line on stderr and exit
status 2, and ``GraphFault`` (``RecordingFailed`` among them) and ``DivergenceError`` into one
line and exit status 1.
"""

from __future__ import annotations

__all__ = [
    "BagError",
    "ConfigError",
    "DivergenceError",
    "GraphCollision",
    "GraphFault",
    "RecordingFailed",
]


class ConfigError(ValueError):
    """A config file, key or value that cannot be used; the message says what is allowed."""


class BagError(ValueError):
    """A bag path or file that cannot be used; the message says why."""


class DivergenceError(ArithmeticError):
    """A run whose numbers blew up: the message names the step and the block."""


class GraphFault(RuntimeError):
    """The graph could not finish; the message names the node."""


class GraphCollision(GraphFault):
    """Another graph in the same ROS domain collides with this one (a second clock, or the same
    namespace); the message names it and the remedy."""


class RecordingFailed(GraphFault):
    """The recorder could not write its bag any more (a full disk, a device gone): the message
    names the bag, the cause and how to recover what was written."""
