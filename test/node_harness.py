"""One block node composed on a local bus in this process, fed its inputs message by message and
heard on its outputs: what each node's own tests use to check that it steps its block as the
offline runner does."""

from collections.abc import Callable, Iterable
from typing import Any

import rclpy
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

from suspension_regen.config import GLOBAL_SECTION, SCHEMA, Config
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.codecs import codec_of
from suspension_regen.nodes.step_message import StepMessage
from suspension_regen.nodes.transport import LocalBus


class Composed:
    """``node_class`` configured with ``config`` (its own keys as ROS parameters, the others as
    the launcher's shared values) and active, on a bus of its own; :attr:`heard` holds the values
    of each output topic, by step."""

    def __init__(
        self,
        node_class: Any,
        config: Config,
        outputs: Iterable[ifc.Topic],
        **node_parameters: Any,
    ) -> None:
        """``node_parameters``: the node's own parameters beyond the schema's (the road's
        ``autostart``, ``lead_steps``, ...)."""
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.rate_hz = config["sim.rate_hz"]
        own = [spec for spec in SCHEMA if spec.node in (node_class.block, GLOBAL_SECTION)]
        self.bus = LocalBus()
        self.node = node_class(
            shared_values=config.values,
            local_bus=self.bus,
            context=self.context,
            parameter_overrides=[
                *(Parameter(spec.name, value=config[spec.key]) for spec in own),
                *(Parameter(name, value=value) for name, value in node_parameters.items()),
            ],
        )
        self.heard: dict[str, dict[int, Any]] = {}
        for topic in outputs:
            self.bus.subscribe(topic.name, self._keeper(self.heard.setdefault(topic.name, {})))
        assert self.node.trigger_configure() == TransitionCallbackReturn.SUCCESS
        assert self.node.trigger_activate() == TransitionCallbackReturn.SUCCESS

    @staticmethod
    def _keeper(taken: dict[int, Any]) -> Callable[[StepMessage], None]:
        def keep(message: StepMessage) -> None:
            taken[message.step] = message.values

        return keep

    def give(self, topic: ifc.Topic, step: int, values: Any) -> None:
        """Step ``step``'s message of an input topic, handed over at once."""
        time_ns = ifc.time_ns_of(step, self.rate_hz)
        self.bus.publish(topic.name, StepMessage(codec_of(topic), step, time_ns, values))
        self.bus.drain()

    def close(self) -> None:
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
