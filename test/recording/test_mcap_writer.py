"""The MCAP writer against the reference reader: summary, statistics, CRCs, message indexes, a
cut-off file.
"""

import io
import struct
import zlib

import pytest
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader

from suspension_regen.recording.mcap_writer import McapWriter

TOPICS = {"/a": 1, "/b": 1, "/c": 2}


def written(chunk_bytes=256, finish=True):
    stream = io.BytesIO()
    writer = McapWriter(stream, chunk_bytes=chunk_bytes)
    writer.start("ros2", "test")
    writer.add_metadata("run", {"seed": "7", "config": "x: 1"})
    schemas = [
        writer.add_schema("pkg/msg/One", "ros2msg", b"float64 x\n"),
        writer.add_schema("pkg/msg/Two", "ros2msg", b"int32 y\n"),
    ]
    channels = {
        topic: writer.add_channel(topic, "cdr", schemas[schema - 1], {"k": topic})
        for topic, schema in TOPICS.items()
    }
    sent = []
    for step in range(100):
        for topic, channel in channels.items():
            if topic == "/c" and step % 3:
                continue
            time_ns = 1_000_000 * (step + 1) + (500 if topic == "/b" else 0)
            data = struct.pack("<Id", step, step * 0.5) + bytes(step % 7)
            writer.add_message(channel, step, time_ns, data)
            sent.append((topic, time_ns, step, data))
    late = (channels["/a"], 99, 10, b"late")
    writer.add_message(*late)
    sent.append(("/a", 10, 99, b"late"))
    if finish:
        writer.finish()
    return stream.getvalue(), sent, writer


def test_reference_reader_reads_summary_and_every_message_with_crcs_checked():
    data, sent, _ = written()
    reader = make_reader(io.BytesIO(data), validate_crcs=True)
    summary = reader.get_summary()
    assert summary is not None
    assert {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()} == {
        "/a": "pkg/msg/One",
        "/b": "pkg/msg/One",
        "/c": "pkg/msg/Two",
    }
    assert all(
        c.metadata == {"k": c.topic} and c.message_encoding == "cdr"
        for c in summary.channels.values()
    )
    statistics = summary.statistics
    assert statistics is not None
    assert statistics.message_count == len(sent)
    assert statistics.message_start_time == 10 and statistics.message_end_time == 100_000_500
    by_topic = {c.id: c.topic for c in summary.channels.values()}
    assert {by_topic[k]: v for k, v in statistics.channel_message_counts.items()} == {
        t: sum(1 for s in sent if s[0] == t) for t in TOPICS
    }
    assert statistics.chunk_count == len(summary.chunk_indexes) > 5
    assert [m.name for m in reader.iter_metadata()] == ["run"] and next(
        reader.iter_metadata()
    ).metadata["seed"] == "7"
    read = [
        (channel.topic, message.log_time, message.sequence, message.data)
        for _, channel, message in reader.iter_messages(log_time_order=False)
    ]
    assert sorted(read) == sorted(sent)
    in_order = [message.log_time for _, _, message in reader.iter_messages(log_time_order=True)]
    assert in_order == sorted(in_order)
    window = list(reader.iter_messages(topics=["/c"], start_time=30_500_000, end_time=60_500_000))
    assert [m.sequence for _, _, m in window] == [30, 33, 36, 39, 42, 45, 48, 51, 54, 57]


def record_at(data, offset):
    opcode, length = struct.unpack_from("<BQ", data, offset)
    return opcode, data[offset + 9 : offset + 9 + length]


def test_every_message_index_entry_points_at_its_message():
    data, sent, _ = written()
    summary = make_reader(io.BytesIO(data)).get_summary()
    assert summary is not None
    checked = 0
    for chunk_index in summary.chunk_indexes:
        opcode, body = record_at(data, chunk_index.chunk_start_offset)
        assert opcode == 0x06 and 9 + len(body) == chunk_index.chunk_length
        start_ns, end_ns, size, crc, compression_bytes = struct.unpack_from("<QQQII", body)
        assert compression_bytes == 0
        (records_bytes,) = struct.unpack_from("<Q", body, 32)
        records = body[40 : 40 + records_bytes]
        assert size == len(records) == records_bytes and crc == zlib.crc32(records)
        times = []
        for channel_id, offset in chunk_index.message_index_offsets.items():
            opcode, index = record_at(data, offset)
            assert opcode == 0x07 and struct.unpack_from("<H", index)[0] == channel_id
            (entries_bytes,) = struct.unpack_from("<I", index, 2)
            entries = struct.unpack_from(f"<{entries_bytes // 8}Q", index, 6)
            for time_ns, position in zip(entries[::2], entries[1::2], strict=True):
                opcode, _length, channel, _, log_time = struct.unpack_from(
                    "<BQHIQ", records, position
                )
                assert (opcode, channel, log_time) == (0x05, channel_id, time_ns)
                times.append(time_ns)
                checked += 1
        assert (
            (start_ns, end_ns)
            == (chunk_index.message_start_time, chunk_index.message_end_time)
            == (min(times), max(times))
        )
    assert checked == len(sent)


def test_a_file_cut_anywhere_reads_back_up_to_its_last_closed_chunk():
    data, sent, writer = written(finish=False)
    for cut in (len(data), len(data) - 3, len(data) // 2):
        got = []
        try:
            for record in StreamReader(io.BytesIO(data[:cut]), skip_magic=False).records:
                if isinstance(record, Message):
                    got.append(record.sequence)  # noqa: PERF401 - kept up to where the cut breaks the read
        except Exception:  # noqa: BLE001 - the reader fails where the cut is, however it fails
            pass
        assert 0 < len(got) <= len(sent)
        assert got == [s[2] for s in sent[: len(got)]]
    assert writer.message_count == len(sent)


def test_empty_file_is_valid_and_has_no_messages():
    stream = io.BytesIO()
    writer = McapWriter(stream, chunk_bytes=1024)
    writer.start("ros2", "test")
    writer.finish()
    reader = make_reader(io.BytesIO(stream.getvalue()), validate_crcs=True)
    summary = reader.get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == 0
    assert list(reader.iter_messages()) == []


@pytest.mark.parametrize("chunk_bytes", [1, 1 << 20])
def test_chunk_size_does_not_change_what_is_read(chunk_bytes):
    data, sent, _ = written(chunk_bytes=chunk_bytes)
    read = [
        (c.topic, m.log_time, m.sequence, m.data)
        for _, c, m in make_reader(io.BytesIO(data), validate_crcs=True).iter_messages(
            log_time_order=False
        )
    ]
    assert sorted(read) == sorted(sent)
