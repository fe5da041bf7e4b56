"""One step message as the graph hands it on: the values it carries, its serialized bytes, or both,
each made from the other only when something asks for it.

Nodes composed in one process give each other the values a message carries; only the recorder,
a matched outside DDS reader or the Foxglove bridge needs its CDR bytes, and then the message
is encoded once for all of them. A message that came over DDS is bytes, decoded only when a
reader takes its values. Either way a reader sees the same numbers: a topic's values are exactly
what its message carries (``interfaces`` defines them, topic by topic, with their codecs), so
``decode(encode(values)) == values``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from suspension_regen.nodes import cdr


class Codec:
    """How one topic's values become a message's bytes and back, and a row of numbers and back
    (for a history kept without an object a message)."""

    __slots__ = ("decode", "encode", "flatten", "rebuild", "width")

    def __init__(
        self,
        encode: Callable[[int, Any], bytes],
        decode: Callable[[bytes], Any],
        width: int,
        flatten: Callable[[Any], Sequence[float]] = tuple,
        rebuild: Callable[[list[float]], Any] = tuple,
    ) -> None:
        self.encode = encode
        """``encode(time_ns, values)``: the serialized message stamped ``time_ns``."""
        self.decode = decode
        """``decode(data)``: the values a serialized message carries."""
        self.width = width
        """How many numbers ``flatten`` gives."""
        self.flatten = flatten
        """``flatten(values)``: the values as ``width`` numbers."""
        self.rebuild = rebuild
        """``rebuild(numbers)``: the values again, equal to those flattened."""


_UNREAD: Any = object()


class StepMessage:
    """One message of a step topic: its step, its stamp, and its values or bytes (the other made
    on first use and kept)."""

    __slots__ = ("_data", "_values", "codec", "step", "time_ns")

    def __init__(self, codec: Codec, step: int, time_ns: int, values: Any) -> None:
        self.codec = codec
        self.step = step
        self.time_ns = time_ns
        self._values = values
        self._data: bytes | None = None

    @classmethod
    def received(cls, codec: Codec, data: bytes, rate_hz: float) -> StepMessage:
        """A message that came serialized (over DDS, or from a bag); its step from its stamp."""
        time_ns = cdr.stamp_ns(data)
        message = cls(codec, round(time_ns * rate_hz / 1.0e9), time_ns, _UNREAD)
        message._data = data
        return message

    @property
    def values(self) -> Any:
        """What the message carries (decoded from its bytes on first use)."""
        if self._values is _UNREAD:
            assert self._data is not None
            self._values = self.codec.decode(self._data)
        return self._values

    @property
    def data(self) -> bytes:
        """The serialized message (encoded from its values on first use)."""
        if self._data is None:
            self._data = self.codec.encode(self.time_ns, self._values)
        return self._data
