"""``suspension-regen replay``: publish a recording as if live, with its recorded timing and
``/clock``.

Every recorded message goes out serialized as it was recorded, on its recorded topic
and type, at its recorded log time (simulation time for this package's bags) scaled
by ``rate``; ``/clock`` follows the log time, so nodes with ``use_sim_time`` run on the
recording's clock. ``topics`` picks some of them; ``loop`` starts over at the end.
"""

from __future__ import annotations

import importlib
import itertools
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from suspension_regen.errors import BagError
from suspension_regen.nodes.interfaces import CLOCK, STEP_QOS
from suspension_regen.tools.evaluate import corrupt, mcap_file

MAX_GAP_NS = 60 * 10**9
"""Longest pause between two messages a replay accepts: the graph publishes every step, so a
longer one is a damaged stamp, which would hold the replay for as long."""


def message_class(type_name: str) -> type:
    """The generated class of ``pkg/msg/Type``."""
    try:
        package, _, name = type_name.split("/")
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError, ValueError, TypeError):
        raise BagError(
            f"message type {type_name} is not installed here; it cannot be replayed"
        ) from None


def recorded_qos(offered: str) -> Any:
    """The QoS to replay a topic with: what its first recorded publisher offered (rosbag2 text,
    policies by name or number).

    Reliability, durability and depth are kept, as ``ros2 bag play`` keeps them; a
    topic recorded without a profile gets reliable, volatile, depth 10.
    """
    import yaml
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    def policy(kind: Any, value: Any, default: Any) -> Any:
        if isinstance(value, int):
            return kind(value)
        if isinstance(value, str) and value.upper() in kind.__members__:
            return kind[value.upper()]
        return default

    try:
        profiles = yaml.safe_load(offered) if offered else None
    except yaml.YAMLError:
        profiles = None
    profile = (
        profiles[0]
        if isinstance(profiles, list) and profiles and isinstance(profiles[0], dict)
        else {}
    )
    depth = profile.get("depth")
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth if isinstance(depth, int) and depth > 0 else 10,
        reliability=policy(
            ReliabilityPolicy, profile.get("reliability"), ReliabilityPolicy.RELIABLE
        ),
        durability=policy(DurabilityPolicy, profile.get("durability"), DurabilityPolicy.VOLATILE),
    )


def load_messages(
    path: Path, topics: Sequence[str] | None
) -> tuple[dict[str, tuple[str, str]], list[tuple[str, int, bytes]]]:
    """Each topic's type and offered QoS text, and ``(topic, log_time_ns, data)`` of a bag in
    log-time order, the recorded ``/clock`` left out.

    Raises:
        BagError: no bag, no summary, an unknown topic asked for, nothing to replay, or bytes
            so corrupt that the reader fails.
    """
    try:
        return _load_messages(path, topics)
    except BagError:
        raise
    except Exception as error:  # noqa: BLE001 - corrupt bytes break the readers in any way
        raise corrupt(path, error) from None


def _load_messages(
    path: Path, topics: Sequence[str] | None
) -> tuple[dict[str, tuple[str, str]], list[tuple[str, int, bytes]]]:
    from mcap.reader import make_reader

    with open(mcap_file(path), "rb") as handle:
        reader = make_reader(handle)
        summary = reader.get_summary()
        if summary is None:
            raise BagError(
                f"{path}: the bag has no summary (its recording was cut off); run"
                " `suspension-regen recover` on it first"
            )
        types = {
            channel.topic: (
                summary.schemas[channel.schema_id].name,
                channel.metadata.get("offered_qos_profiles", ""),
            )
            for channel in summary.channels.values()
        }
        if topics:
            unknown = sorted(set(topics) - set(types))
            if unknown:
                raise BagError(
                    f"{path}: no topic {', '.join(unknown)} in the bag; it has"
                    f" {', '.join(sorted(types))}"
                )
        chosen = [
            topic for topic in types if topic != CLOCK.name and (not topics or topic in topics)
        ]
        messages = [
            (channel.topic, message.log_time, message.data)
            for _, channel, message in reader.iter_messages(topics=chosen, log_time_order=True)
        ]
    if not messages:
        raise BagError(f"{path}: no messages to replay")
    gaps = [later[1] - earlier[1] for earlier, later in itertools.pairwise(messages)]
    if gaps and max(gaps) > MAX_GAP_NS:
        raise BagError(
            f"{path}: the messages' time stamps jump by {max(gaps) / 1e9:.3g} s (more than"
            f" {MAX_GAP_NS / 1e9:g} s: the recording is damaged); it cannot be replayed"
        )
    return {topic: types[topic] for topic in chosen}, messages


def replay(
    path: Path,
    rate: float = 1.0,
    topics: Sequence[str] | None = None,
    loop: bool = False,
    delay_s: float = 1.0,
) -> int:
    """Publish the bag's messages after ``delay_s`` (for subscribers to match); returns how many
    went out.

    Ctrl-C stops it (``KeyboardInterrupt``). The publishers linger ``delay_s`` after the
    last message, so a reader that matched late still gets the history it asks for.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rosgraph_msgs.msg import Clock

    from suspension_regen.nodes.environment import apply_ros_environment

    types, messages = load_messages(path, topics)
    apply_ros_environment()
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("replay", context=context)
    sent = 0
    try:
        publishers: dict[str, Any] = {
            topic: node.create_publisher(message_class(name), topic, recorded_qos(offered))
            for topic, (name, offered) in types.items()
        }
        clock = node.create_publisher(Clock, CLOCK.name, STEP_QOS)
        time.sleep(delay_s)
        while True:
            first = messages[0][1]
            began = time.monotonic()
            last_clock = -1
            for topic, log_time, data in messages:
                due = began + (log_time - first) / 1.0e9 / rate
                pause = due - time.monotonic()
                if pause > 0.0:
                    time.sleep(pause)
                if not context.ok():
                    raise KeyboardInterrupt
                if log_time != last_clock:
                    tick = Clock()
                    tick.clock.sec, tick.clock.nanosec = divmod(log_time, 1_000_000_000)
                    clock.publish(tick)
                    last_clock = log_time
                publishers[topic].publish(data)
                sent += 1
            if not loop:
                break
        time.sleep(delay_s)
    except ExternalShutdownException:
        raise KeyboardInterrupt from None
    finally:
        node.destroy_node()
        if context.ok():
            rclpy.shutdown(context=context)
    return sent
