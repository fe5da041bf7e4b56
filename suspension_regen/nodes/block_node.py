"""What every block node shares: parameters from the schema, lockstep inputs, diagnostics (its
process's ``main()`` is ``node_main.run_node``).

A block node declares its own section's keys and the shared ``sim.*`` keys as ROS
parameters, with descriptors (description and unit, range, read-only unless the key
may change live), and refuses a bad value at start (one line on stderr, exit 2) or at
run time (``set_parameters`` fails with the reason). Keys of other blocks it needs (the
plant model for the LQR design, the strut's mass, the mode) it asks of their nodes'
parameter services before it starts (``remote_keys``).

Lifecycle: every block node is a managed node (``rclpy.lifecycle``), with the standard services
and transitions mapped onto its phases: ``configure`` builds the model from the parameters (the
node is then ``inactive``, phase ``configuring``), ``activate`` lets it step (phase ``ready``
once its topics are matched, then ``running``), ``deactivate`` holds it between steps (the
lockstep holds the graph), ``cleanup`` drops the model and the steps taken, ``shutdown`` ends
it. With ``managed: false`` (the default for a node started by hand) it takes ``configure`` and
``activate`` itself as soon as it can; the launcher starts its nodes with ``managed: true`` and
drives them (``graph.lifecycle``), and so may any orchestrating stack.

Lockstep: each input topic's messages are held by step; when every input of the next
step is there, :meth:`BlockNode.on_step` runs and publishes that step's outputs. There
is no wall-clock pacing (the road node paces in real-time mode). A watchdog reports
on ``/diagnostics`` when the next step's input has not come for ``stall_timeout_s``,
naming the topic and the node that owes it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, cast

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter

from suspension_regen.blocks import step_count, warm_up
from suspension_regen.config import (
    GLOBAL_SECTION,
    SCHEMA,
    SPECS,
    Config,
    Value,
    check_consistency,
    check_value,
)
from suspension_regen.errors import ConfigError, DivergenceError
from suspension_regen.model.kinds import Exchange
from suspension_regen.nodes.codecs import codec_of
from suspension_regen.nodes.interfaces import (
    DIAGNOSTICS,
    DIAGNOSTICS_QOS,
    PIPELINE_TOPICS,
    STEP_QOS,
    STEP_TOPICS,
    NodePhase,
    Topic,
    stamp,
    time_ns_of,
)
from suspension_regen.nodes.ledgers import encoded
from suspension_regen.nodes.node_parameters import descriptor, python_value
from suspension_regen.nodes.remote_keys import RemoteKeys
from suspension_regen.nodes.step_message import Codec, StepMessage
from suspension_regen.nodes.transport import Bus, HeldWriter

TOPICS_BY_NAME = {topic.name: topic for topic in (*STEP_TOPICS, *PIPELINE_TOPICS)}

HEARTBEAT_S = 1.0
WATCHDOG_PERIOD_S = 0.1


@dataclass(frozen=True)
class Input:
    """A topic a node steps on: the message stamped step ``s`` is used at step ``s + lag``, from
    ``first_step`` on.
    """

    topic: Topic
    lag: int = 0
    first_step: int = 0
    ahead: int = 0
    """With ``ahead`` > 0 the step also takes the messages stamped up to ``ahead`` steps later
    (the road under the wheel a step on), as a tuple of values from the one it uses up; steps
    past the node's run take only the first."""
    early: bool = False
    """Steps before ``first_step`` read, without using it up, the message ``first_step`` uses
    (the bus as it stood at the start, for the first step of a pipelined run)."""


def require_finite(*values: float) -> None:
    """A block's output must stay finite; a run whose state is no longer finite has diverged.

    Raises:
        FloatingPointError: a value is NaN or infinite (the node names its step and block).
    """
    if not math.isfinite(sum(values)):  # a NaN, or infinities of either sign, make it NaN or inf
        raise FloatingPointError("its output is no longer finite")


class BlockNode(LifecycleNode):
    """A block of the suspension as a lockstep ROS node; subclasses say what they read, step and
    publish.
    """

    block: str = ""
    live_keys: frozenset[str] = frozenset()
    remote_keys: ClassVar[dict[str, tuple[str, ...]]] = {}
    inputs: tuple[Input, ...] = ()
    pipelined_inputs: tuple[Input, ...] | None = None
    """What it steps on under ``sim.exchange: pipelined``, where that differs from ``inputs``."""
    steps_past_the_run: int = 0
    """Steps beyond the run's ``N`` this node still takes (the road's and the plant's closing
    instant t_N).
    """

    def __init__(
        self,
        shared_values: Mapping[str, Value] | None = None,
        local_bus: Bus | None = None,
        outside_topics: frozenset[str] = frozenset(),
        **node_options: Any,
    ) -> None:
        """``shared_values``: the keys of the params file every node of the graph was given (the
        launcher's), so that another node's keys need no parameter-service round trip;
        ``local_bus``: the inputs come from nodes in this process, through it, but for
        ``outside_topics``, which nodes outside the graph publish (``run --external``): those
        come over DDS.
        """
        super().__init__(self.block, **node_options)
        self._remote = RemoteKeys(self, self.remote_keys, shared_values or {})
        self.values = self._declare_schema_parameters()
        self.pipelined = self.values.get("sim.exchange") == Exchange.PIPELINED
        self.declare_parameter(
            "full_car",
            False,
            ParameterDescriptor(
                description=(
                    "This corner's plant is its vehicle's full car (/vehicle/full_car), whose"
                    " body carries every corner's force to every corner"
                ),
                read_only=True,
            ),
        )
        self.full_car = bool(self.get_parameter("full_car").value)
        if self.pipelined:
            self.inputs = self.exchange_inputs()
        self.declare_parameter(
            "stall_timeout_s",
            0.5,
            ParameterDescriptor(
                description=(
                    "Wall seconds without the next step's input before the node reports a stall"
                ),
                read_only=True,
            ),
        )
        self.stall_timeout_s = float(self.get_parameter("stall_timeout_s").value)
        self.declare_parameter(
            "managed",
            False,
            ParameterDescriptor(
                description=(
                    "Wait for the lifecycle transitions configure and activate (an orchestrator's,"
                    " or the launcher's) instead of taking them as soon as it can"
                ),
                read_only=True,
            ),
        )
        self.managed = bool(self.get_parameter("managed").value)
        self.active = False
        self.rate_hz = cast(float, self.values["sim.rate_hz"])
        self.period_s = 1.0 / self.rate_hz
        self.run_steps = step_count(Config(self._config_values()))
        self.last_step = self.run_steps - 1 + self.steps_past_the_run
        self.phase = NodePhase.CONFIGURING
        self.next_step = 0
        self.config: Config | None = None
        self._pending_live: dict[str, Value] = {}
        self._buffers: dict[str, dict[int, Any]] = {item.topic.name: {} for item in self.inputs}
        self._step_publishers: dict[str, Any] = {}
        self._codecs: dict[str, Codec] = {}
        self._last_progress = time.monotonic()
        self._last_report = 0.0
        self._stalled_on: str | None = None
        self.warnings: list[str] = []
        self._diagnostics = self.create_publisher(
            DiagnosticArray, DIAGNOSTICS.name, DIAGNOSTICS_QOS
        )
        self.local_bus = local_bus
        self.failure: DivergenceError | None = None
        """Why a node composed in the launcher's process stopped stepping, if it failed."""
        self._input_plan: list[tuple[str, dict[int, Any], int, int, int, bool]] = []
        """Per input, once configured: topic, buffer, lag, first step, steps ahead and whether
        earlier steps read ahead (the stepping loop's)."""
        self._outside_inputs = [item for item in self.inputs if item.topic.name in outside_topics]
        for item in self.inputs:
            if local_bus is not None and item.topic.name not in outside_topics:
                local_bus.subscribe(item.topic.name, self._receiver(item, local=True))
            else:
                self.create_subscription(
                    item.topic.type,
                    item.topic.name,
                    self._receiver(item, local=False),
                    STEP_QOS,
                    raw=True,
                )
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_timer(WATCHDOG_PERIOD_S, self._watch)

    # Parameters -------------------------------------------------------------------------------

    def _own_specs(self) -> list[tuple[str, str]]:
        """``(key, ROS name)`` of every schema key this node declares."""
        return [
            (spec.key, spec.name) for spec in SCHEMA if spec.node in (self.block, GLOBAL_SECTION)
        ]

    def _declare_schema_parameters(self) -> dict[str, Value]:
        values: dict[str, Value] = {}
        for key, name in self._own_specs():
            spec = SPECS[key]
            raw = self.declare_parameter(
                name, spec.default, ParameterDescriptor(dynamic_typing=True)
            ).value
            value = check_value(spec, python_value(raw))
            self.undeclare_parameter(name)
            self.declare_parameter(
                name, value, descriptor(key, name, key not in self.live_keys), ignore_override=True
            )
            values[key] = value
        check_consistency(
            {**{spec.key: spec.default for spec in SCHEMA}, **values}, available=values.keys()
        )
        return values

    def _config_values(self) -> dict[str, Value]:
        merged: dict[str, Value] = {spec.key: spec.default for spec in SCHEMA}
        merged.update(self._remote.values())
        merged.update(self.values)
        return merged

    def _known_keys(self) -> set[str]:
        """Keys this node holds: its own, and those it asked of other nodes."""
        return set(self.values) | set(self._remote.values())

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        names = {name: key for key, name in self._own_specs()}
        changes: dict[str, Value] = {}
        try:
            for parameter in parameters:
                key = names.get(parameter.name)
                if key is None:
                    continue
                changes[key] = check_value(SPECS[key], python_value(parameter.value))
            if changes:
                tentative = {**self._config_values(), **self._pending_live, **changes}
                check_consistency(tentative, available=self._known_keys())
                self.check_live(changes, tentative)
        except ConfigError as error:
            self.warn(f"rejected parameter change: {error}")
            return SetParametersResult(successful=False, reason=str(error))
        self._pending_live.update(changes)
        return SetParametersResult(successful=True)

    def check_live(self, changes: dict[str, Value], tentative: dict[str, Value]) -> None:
        """Refuse a live change this block cannot take (raise ``ConfigError``); the schema checks
        have passed.
        """

    def apply_live(self, changes: dict[str, Value], config: Config) -> None:
        """Take accepted live changes into the model, before the step they first apply to."""

    # Start-up ---------------------------------------------------------------------------------

    def publisher(self, topic: Topic) -> Any:
        """Create (once) the publisher of one of this node's topics; composed on a local bus, a
        writer that publishes on DDS only once an outside reader matches (``HeldWriter``)."""
        if topic.name not in self._step_publishers:
            self._codecs[topic.name] = codec_of(topic)
            if self.local_bus is None:
                self._step_publishers[topic.name] = self.create_publisher(
                    topic.type, topic.name, STEP_QOS
                )
            else:
                held = HeldWriter(STEP_QOS.depth, self._codecs[topic.name])
                held.publisher = self.create_publisher(
                    topic.type,
                    topic.name,
                    STEP_QOS,
                    event_callbacks=PublisherEventCallbacks(matched=held.matched),
                )
                self._step_publishers[topic.name] = held
        return self._step_publishers[topic.name]

    def time_ns(self, step: int) -> int:
        """``t_step`` in integer nanoseconds, the stamp of the step's messages."""
        return time_ns_of(step, self.rate_hz)

    def send(self, topic: Topic, step: int, values: Any) -> None:
        """Publish step ``step``'s message of ``topic``, carrying ``values`` (the topic's codec in
        ``interfaces`` says what they are): on DDS as bytes; composed on a local bus, as values to
        the readers in this process, and encoded only for a reader that needs the bytes."""
        writer, codec = self._step_publishers[topic.name], self._codecs[topic.name]
        message = StepMessage(codec, step, time_ns_of(step, self.rate_hz), values)
        if self.local_bus is None:
            writer.publish(message.data)
        else:
            writer.publish(message)
            self.local_bus.publish(topic.name, message)

    def configure(self, config: Config) -> None:
        """Build the model blocks once every parameter is known."""

    def _try_configure(self) -> None:
        if self.config is not None:
            return
        self._remote.fetch()
        if not self._remote.complete():
            return
        config = Config(self._config_values(), source=f"node {self.get_fully_qualified_name()}")
        check_consistency(config.values, available=self._known_keys())
        self.config = config
        self._input_plan = [
            (
                item.topic.name,
                self._buffers[item.topic.name],
                self.lag_of(item),
                item.first_step,
                item.ahead,
                item.early,
            )
            for item in self.inputs
        ]
        if self.block:
            warm_up(config, self.block)
        self.configure(config)
        self._try_steps()

    # Lifecycle --------------------------------------------------------------------------------

    def lifecycle_state(self) -> str:
        """The lifecycle state's label (``unconfigured``, ``inactive``, ``active``, ...)."""
        return str(self._state_machine.current_state[1])

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Build the model; a node still waiting for another node's keys fails the transition
        (it may be asked again)."""
        self._try_configure()
        return (
            TransitionCallbackReturn.SUCCESS
            if self.config is not None
            else TransitionCallbackReturn.FAILURE
        )

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.active = True
        self._try_steps()
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.active = False
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Back to the start: no model, no step taken, no input held."""
        self.config = None
        self.next_step = 0
        self.phase = NodePhase.CONFIGURING
        for buffer in self._buffers.values():
            buffer.clear()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.active = False
        return TransitionCallbackReturn.SUCCESS

    def _LifecycleNodeMixin__change_state(self, transition_id: int) -> TransitionCallbackReturn:
        """A transition, refused (``FAILURE``, the service's ``success: false``) where the current
        state has none of that id: rclpy's state machine raises there, and raised inside the
        ``~/change_state`` service the error would end the node (an orchestrator's request
        sent twice, or the launcher's repeated after a lost response, is such a request)."""
        from rclpy.impl.implementation_singleton import rclpy_implementation

        try:
            result: TransitionCallbackReturn = super()._LifecycleNodeMixin__change_state(  # type: ignore[misc]
                transition_id
            )
        except rclpy_implementation.RCLError:
            return TransitionCallbackReturn.FAILURE
        return result

    def destroy_node(self) -> None:
        """Destroy the node, its lifecycle state machine first: the machine holds the node's
        handle, and a node it keeps alive keeps its DDS participant (and Fast DDS's shared
        memory files) past the process's end."""
        self._state_machine.destroy_when_not_in_use()
        super().destroy_node()

    def _take_own_transitions(self) -> None:
        """An unmanaged node's own ``configure`` and ``activate``, as soon as each can succeed."""
        state = self.lifecycle_state()
        if state == "unconfigured" and self.trigger_configure() == TransitionCallbackReturn.SUCCESS:
            state = "inactive"
        if state == "inactive" and self.next_step == 0:
            self.trigger_activate()

    def exchange_inputs(self) -> tuple[Input, ...]:
        """What it steps on under ``sim.exchange: pipelined`` (``pipelined_inputs``, or
        ``inputs`` where they are the same); a corner's node of a full car may take more."""
        return self.pipelined_inputs if self.pipelined_inputs is not None else self.inputs

    def is_ready(self) -> bool:
        """Active, configured, every publisher matched by the graph's readers, every input by its
        publisher.
        """
        if self.config is None or not self.active:
            return False
        if self.local_bus is not None:
            return all(self.count_publishers(item.topic.name) > 0 for item in self._outside_inputs)
        for topic_name, publisher in self._step_publishers.items():
            if publisher.get_subscription_count() < len(_readers(topic_name, self.pipelined)):
                return False
        return all(self.count_publishers(item.topic.name) > 0 for item in self.inputs)

    # Lockstep ---------------------------------------------------------------------------------

    def _receiver(self, item: Input, local: bool) -> Callable[[Any], None]:
        """The reader of one input: a local bus hands it messages, DDS their bytes."""
        buffer = self._buffers[item.topic.name]
        codec = codec_of(item.topic)

        def receive(message: StepMessage) -> None:
            step = message.step
            buffer[step] = message
            now = self.next_step - self.lag_of(item)
            early = item.early and self.next_step < item.first_step
            if now <= step <= now + item.ahead or (early and step == item.first_step - item.lag):
                self._try_steps()

        def receive_bytes(data: bytes) -> None:
            receive(StepMessage.received(codec, data, self.rate_hz))

        return receive if local else receive_bytes

    def lag_of(self, item: Input) -> int:
        """How many steps before the one it feeds an input's message is stamped."""
        return item.lag

    def _needed_step(self, item: Input, step: int) -> int | None:
        """The stamp step of ``item``'s message that ``step`` needs, or ``None`` if it needs
        none.
        """
        needed = step - self.lag_of(item)
        return needed if step >= item.first_step and needed >= 0 else None

    def may_step(self, step: int) -> bool:
        """Whether the node may take ``step`` now that its inputs are there (the road waits for its
        start).
        """
        return True

    def _try_steps(self) -> None:
        self._step_while_possible()
        if self.local_bus is not None:
            self.local_bus.drain()

    def _step_while_possible(self) -> None:
        if self.config is None or not self.active or self.phase == NodePhase.FINISHED:
            return
        plan = self._input_plan
        while self.next_step <= self.last_step:
            step = self.next_step
            messages: dict[str, Any] = {}
            taken: list[tuple[dict[int, Any], int]] = []
            for name, buffer, lag, first_step, ahead, early in plan:
                if step < first_step and early:
                    first = buffer.get(first_step - lag)
                    if first is None:
                        return
                    messages[name] = first.values
                    continue
                needed = step - lag
                if step < first_step or needed < 0:
                    continue
                message = buffer.get(needed)
                if message is None:
                    return
                if ahead and step < self.run_steps:
                    values = [message.values]
                    for offset in range(1, ahead + 1):
                        later = buffer.get(needed + offset)
                        if later is None:
                            return
                        values.append(later.values)
                    messages[name] = tuple(values)
                else:
                    messages[name] = message.values
                taken.append((buffer, needed))
            if not self.may_step(step):
                return
            for buffer, needed in taken:
                del buffer[needed]
            if self._pending_live:
                changes, self._pending_live = self._pending_live, {}
                self.values.update(changes)
                self.config = Config(self._config_values(), source=self.config.source)
                self.apply_live(changes, self.config)
            self.phase = NodePhase.RUNNING
            try:
                self.on_step(step, messages)
            except (ArithmeticError, ValueError) as error:
                failure = DivergenceError(
                    f"step {step}: the {self.block} block failed ({error.__class__.__name__}:"
                    f" {error}); the run diverged"
                )
                if self.local_bus is None:
                    raise failure from None
                self.failure = failure  # the launcher in this process raises it after its spin
                self.phase = NodePhase.FINISHED
                return
            self.next_step = step + 1
            self._last_progress = time.monotonic()
            if self._stalled_on is not None:
                self._stalled_on = None
                self.report(DiagnosticStatus.OK, "running again")
        self.phase = NodePhase.FINISHED
        self.report(DiagnosticStatus.OK, "finished", encoded(self.ledger_values()))

    def on_step(self, step: int, messages: dict[str, Any]) -> None:
        """Take one step with its inputs (by topic name) and publish its outputs."""
        raise NotImplementedError

    def stamp(self, step: int) -> Any:
        """``t_step`` as a message time."""
        return stamp(step, self.rate_hz)

    # Health -----------------------------------------------------------------------------------

    def ledger_values(self) -> dict[str, float | int]:
        """Energy and counters this block books over a run, reported when it finishes (its keys
        in ``nodes.ledgers``, encoded there)."""
        return {}

    def health_values(self) -> dict[str, str]:
        """State worth showing in every report."""
        return {}

    def warn(self, message: str) -> None:
        """Report a warning now and keep it in later reports."""
        if message not in self.warnings:
            self.warnings.append(message)
        self.report(DiagnosticStatus.WARN, message)

    def report(self, level: int, message: str, extra: dict[str, str] | None = None) -> None:
        """Publish this node's status on ``/diagnostics``."""
        self._last_report = time.monotonic()
        if self.phase in (NodePhase.CONFIGURING, NodePhase.READY):
            self.phase = NodePhase.READY if self.is_ready() else NodePhase.CONFIGURING
        values = {
            "phase": self.phase,
            "lifecycle": self.lifecycle_state(),
            "step": str(self.next_step),
            "steps": str(self.run_steps),
            **self.health_values(),
            **(extra or {}),
        }
        if self.warnings:
            values["warnings"] = " | ".join(self.warnings)
        status = DiagnosticStatus(
            level=level,
            name=self.get_fully_qualified_name(),
            message=message,
            hardware_id="suspension_regen",
            values=[KeyValue(key=key, value=value) for key, value in values.items()],
        )
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.stamp(min(self.next_step, self.last_step + 1))
        self._diagnostics.publish(array)

    def _watch(self) -> None:
        if not self.managed:
            self._take_own_transitions()
        elif self.config is None:
            self._remote.fetch()  # so that an orchestrator's configure, asked again, succeeds
        now = time.monotonic()
        if self.phase in (NodePhase.CONFIGURING, NodePhase.READY):
            if now - self._last_report > 0.2:
                self.report(DiagnosticStatus.OK, "ready" if self.is_ready() else "configuring")
            return
        if self.phase == NodePhase.FINISHED:
            if now - self._last_report > HEARTBEAT_S:
                self.report(DiagnosticStatus.OK, "finished", encoded(self.ledger_values()))
            return
        waited = now - self._last_progress
        if waited > self.stall_timeout_s:
            missing = self._missing_input(self.next_step)
            if missing is not None and (
                self._stalled_on != missing.name or now - self._last_report > HEARTBEAT_S
            ):
                self._stalled_on = missing.name
                gone = self.count_publishers(missing.name) == 0
                owner = missing.publisher or "its publisher"
                detail = f"{owner} is gone" if gone else f"{owner} has stopped publishing"
                self.report(
                    DiagnosticStatus.ERROR,
                    f"stalled at step {self.next_step}: no {missing.name} for {waited:.1f} s;"
                    f" {detail}",
                    {"stalled_on": owner},
                )
                return
        if now - self._last_report > HEARTBEAT_S:
            self.report(DiagnosticStatus.WARN if self.warnings else DiagnosticStatus.OK, "running")

    def _missing_input(self, step: int) -> Topic | None:
        for item in self.inputs:
            needed = self._needed_step(item, step)
            if needed is None and item.early and step < item.first_step:
                needed = item.first_step - item.lag
            if needed is None:
                continue
            ahead = item.ahead if step < self.run_steps else 0
            buffer = self._buffers[item.topic.name]
            if any(needed + offset not in buffer for offset in range(ahead + 1)):
                return item.topic
        return None


def _readers(topic_name: str, pipelined: bool) -> tuple[str, ...]:
    """The graph's readers of a step topic under the exchange, by its name or its full name
    under a vehicle's corner (``/front_left/quarter_car/state``)."""
    topic = TOPICS_BY_NAME.get(topic_name) or TOPICS_BY_NAME.get(topic_name.split("/", 2)[-1])
    return () if topic is None else topic.readers_in(pipelined)
