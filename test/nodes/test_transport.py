"""The local bus of a one-process graph: every reader gets every message in the order published,
as values, a reader that publishes is never re-entered, and a long queue yields after a time
slice; a held writer encodes and publishes only once an outside reader matches."""

import time

from suspension_regen.nodes.step_message import Codec, StepMessage
from suspension_regen.nodes.transport import HeldWriter, LocalBus

ENCODED: list[bytes] = []


def _encode(time_ns, values):
    ENCODED.append(values)
    return values


RAW = Codec(_encode, lambda data: data, 0)
"""Messages whose values are their bytes; every encoding is counted."""


def m(data: bytes) -> StepMessage:
    return StepMessage(RAW, 0, 0, data)


def _encode_number(time_ns, values):
    ENCODED.append(values)
    return bytes([values, time_ns])


NUMBER = Codec(_encode_number, lambda data: data[0], 1, lambda v: (float(v),), lambda n: int(n[0]))
"""Messages carrying one small number (kept by a held writer as a row of numbers)."""


def n(value: int) -> StepMessage:
    return StepMessage(NUMBER, value, 10 + value, value)


def test_every_reader_gets_every_message_in_order():
    bus = LocalBus()
    first: list[bytes] = []
    second: list[bytes] = []
    bus.subscribe("a", lambda message: first.append(message.values))
    bus.subscribe("a", lambda message: second.append(message.values))
    bus.subscribe("b", lambda message: second.append(message.values))
    for data in (b"1", b"2"):
        bus.publish("a", m(data))
    bus.publish("b", m(b"3"))
    bus.publish("nobody", m(b"4"))
    bus.drain()
    assert first == [b"1", b"2"]
    assert second == [b"1", b"2", b"3"]
    assert ENCODED == []  # handed on as values: nothing was encoded


def test_a_reader_that_publishes_is_not_re_entered_and_order_is_kept():
    bus = LocalBus()
    seen: list[tuple[str, bytes]] = []
    depth = [0]

    def relay(message):
        data = message.values
        depth[0] += 1
        assert depth[0] == 1, "re-entered"
        seen.append(("relay", data))
        if data == b"x":
            bus.publish("out", m(b"y"))
            bus.drain()  # from inside the loop: returns at once
        depth[0] -= 1

    bus.subscribe("in", relay)
    bus.subscribe("out", lambda message: seen.append(("out", message.values)))
    bus.publish("in", m(b"x"))
    bus.publish("in", m(b"z"))
    bus.drain()
    assert seen == [("relay", b"x"), ("relay", b"z"), ("out", b"y")]


def test_a_long_queue_yields_after_its_time_slice():
    bus = LocalBus()
    delivered: list[bytes] = []

    def slow(message):
        time.sleep(0.001)
        delivered.append(message.values)

    bus.subscribe("t", slow)
    for index in range(1000):
        bus.publish("t", m(index.to_bytes(2, "little")))
    started = time.monotonic()
    bus.drain()
    assert time.monotonic() - started < 0.5
    assert 0 < len(delivered) < 1000
    while len(delivered) < 1000:
        bus.drain()
    assert [int.from_bytes(d, "little") for d in delivered] == list(range(1000))


class FakeWriter:
    def __init__(self):
        self.sent: list[bytes] = []

    def publish(self, data):
        self.sent.append(data)


class Matched:
    def __init__(self, count):
        self.current_count = count


def test_a_held_writer_publishes_nothing_until_a_reader_matches_then_the_last_depth_in_order():
    held = HeldWriter(3, NUMBER)
    held.publisher = FakeWriter()
    ENCODED.clear()
    for index in range(5):
        held.publish(n(index))
    assert held.publisher.sent == [] and ENCODED == []
    held.matched(Matched(0))
    assert held.publisher.sent == [] and not held.open
    held.matched(Matched(1))
    held.publish(n(5))
    assert held.publisher.sent == [bytes([i, 10 + i]) for i in (2, 3, 4, 5)]  # values and stamps
    assert len(ENCODED) == 4  # only what was published was encoded
    held.matched(Matched(0))  # once open it stays open: a later reader is DDS's to serve
    held.publish(n(6))
    assert held.publisher.sent[-1] == bytes([6, 16])
