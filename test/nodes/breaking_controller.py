"""The example controller, made to break the stepping contract once, at step ``at_step``: for
the tests of what the graph says of an outside node that does (``test_outside_node.py``).

    python breaking_controller.py --ros-args -p breach:=BREACH -p at_step:=100

``BREACH``, what the node does wrong:

- ``late_stamp``: the force command of that step is stamped half a step late;
- ``not_finite``: its force is not a number;
- ``repeated_step``: it answers that step with the previous step's stamp;
- ``wrong_type``: the node publishes its force command as ``std_msgs/Float64``.
"""

from __future__ import annotations

import math
from typing import Any

from example_module import example
from std_msgs.msg import Float64


class _Breaking:
    """A force publisher that breaks its message of one step, as ``breach`` says."""

    def __init__(self, publisher, breach: str, at_step: int, period_ns: int) -> None:
        self.publisher, self.breach, self.at_step = publisher, breach, at_step
        self.period_ns = period_ns
        self.published = 0

    def publish(self, command) -> None:
        if self.published == self.at_step:
            if self.breach == "late_stamp":
                command.header.stamp.nanosec += self.period_ns // 2
            elif self.breach == "not_finite":
                command.wrench.force.z = math.nan
            elif self.breach == "repeated_step":
                command.header.stamp.nanosec -= self.period_ns
        self.published += 1
        self.publisher.publish(command)


class _AsFloat:
    """A force publisher of the wrong type: the force alone, as ``std_msgs/Float64``."""

    def __init__(self, publisher) -> None:
        self.publisher = publisher

    def publish(self, command) -> None:
        self.publisher.publish(Float64(data=command.wrench.force.z))


class BreakingController(example.SkyhookController):
    def __init__(self) -> None:
        super().__init__()
        breach = self.declare_parameter("breach", "not_finite").value
        at_step = self.declare_parameter("at_step", 100).value
        rate_hz = self.declare_parameter("rate_hz", 1000.0).value
        self.force_pub: Any
        if breach == "wrong_type":
            self.destroy_publisher(self.force_pub)
            namespace = self.get_parameter("graph_namespace").value
            self.force_pub = _AsFloat(
                self.create_publisher(
                    Float64, f"{namespace}/controller/force_command", example.STEP_QOS
                )
            )
        else:
            self.force_pub = _Breaking(self.force_pub, breach, at_step, round(1e9 / rate_hz))


if __name__ == "__main__":
    example.main(BreakingController)
