"""A step message is encoded only when its bytes are asked for, decoded only when its values
are, and each at most once."""

from suspension_regen.nodes.step_message import Codec, StepMessage

CALLS: list[str] = []


def encode(time_ns, values):
    CALLS.append("encode")
    return bytes(8) + time_ns.to_bytes(8, "little") + bytes([values])


def decode(data):
    CALLS.append("decode")
    return data[-1]


CODEC = Codec(encode, decode, 1, lambda v: (float(v),), lambda n: int(n[0]))


def test_values_are_encoded_once_and_only_when_asked():
    CALLS.clear()
    message = StepMessage(CODEC, 7, 7_000_000, 42)
    assert message.values == 42 and CALLS == []
    data = message.data
    assert message.data is data and CALLS == ["encode"]


def test_bytes_are_decoded_once_and_only_when_asked_and_carry_their_step():
    CALLS.clear()
    data = bytes(4) + (7).to_bytes(4, "little") + (0).to_bytes(4, "little") + bytes(4) + bytes([9])
    message = StepMessage.received(CODEC, data, 1.0)
    assert (message.step, message.time_ns) == (7, 7_000_000_000) and CALLS == []
    assert message.data is data
    assert message.values == 9 and message.values == 9 and CALLS == ["decode"]
