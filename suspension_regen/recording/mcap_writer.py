"""A lean, crash-tolerant MCAP writer: uncompressed chunks, message indexes and a full summary.

It writes what the MCAP specification (https://mcap.dev/spec) calls an indexed,
chunked file: schemas and channels go into the chunk that first needs them, every
closed chunk is followed by one Message Index record per channel in it, and
:meth:`McapWriter.finish` writes the Data End record, the summary (schemas,
channels, statistics, metadata and chunk indexes, each group located by a Summary
Offset record), the footer and the closing magic. Until then the file is a valid
MCAP prefix: whatever chunks were closed can be read back record by record.

The per-message path packs one record header and appends to the open chunk; that
is what makes it faster than the general-purpose writers on a recorder's small
messages.
"""

from __future__ import annotations

import struct
import sys
import zlib
from array import array
from typing import IO

MAGIC = b"\x89MCAP0\r\n"
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = (
    0x01,
    0x02,
    0x03,
    0x04,
    0x05,
    0x06,
)
OP_MESSAGE_INDEX, OP_CHUNK_INDEX, OP_STATISTICS, OP_METADATA, OP_METADATA_INDEX = (
    0x07,
    0x08,
    0x0B,
    0x0C,
    0x0D,
)
OP_SUMMARY_OFFSET, OP_DATA_END = 0x0E, 0x0F

_MESSAGE_HEAD = struct.Struct("<BQHIQQ")
_RECORD_HEAD = struct.Struct("<BQ")
_CHUNK_HEAD = struct.Struct("<BQQQQIIQ")
_INDEX_HEAD = struct.Struct("<BQHI")
_U16, _U32, _U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")
_MESSAGE_FIXED_BYTES = 2 + 4 + 8 + 8


def _text(value: str) -> bytes:
    encoded = value.encode()
    return _U32.pack(len(encoded)) + encoded


def _string_map(values: dict[str, str]) -> bytes:
    body = b"".join(_text(key) + _text(value) for key, value in values.items())
    return _U32.pack(len(body)) + body


def _record(opcode: int, body: bytes) -> bytes:
    return _RECORD_HEAD.pack(opcode, len(body)) + body


def _little_endian(values: array) -> bytes:
    if sys.byteorder == "big":
        values = array(values.typecode, values)
        values.byteswap()
    return values.tobytes()


class McapWriter:
    """Writes one MCAP file to a binary stream, closing a chunk when it reaches ``chunk_bytes`` or
    on :meth:`flush`.
    """

    def __init__(self, stream: IO[bytes], chunk_bytes: int) -> None:
        self._stream = stream
        self._chunk_bytes = chunk_bytes
        self._position = 0
        self._chunk = bytearray()
        self._chunk_indexes: dict[int, array] = {}
        self._chunk_start_ns = 0
        self._chunk_end_ns = 0
        self._schemas: list[bytes] = []
        self._channels: list[bytes] = []
        self._channel_counts: dict[int, int] = {}
        self._summary_chunk_indexes: list[bytes] = []
        self._summary_metadata_indexes: list[bytes] = []
        self._chunk_spans: list[tuple[int, int]] = []
        self._chunk_messages = 0

    def _write(self, data: bytes | bytearray) -> None:
        self._stream.write(data)
        self._position += len(data)

    def start(self, profile: str, library: str) -> None:
        """The leading magic and the Header record."""
        self._write(MAGIC + _record(OP_HEADER, _text(profile) + _text(library)))

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Register a schema; its id (from 1)."""
        schema_id = len(self._schemas) + 1
        record = _record(
            OP_SCHEMA,
            _U16.pack(schema_id) + _text(name) + _text(encoding) + _U32.pack(len(data)) + data,
        )
        self._schemas.append(record)
        self._chunk += record
        return schema_id

    def add_channel(
        self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str]
    ) -> int:
        """Register a channel of a schema; its id (from 1)."""
        channel_id = len(self._channels) + 1
        record = _record(
            OP_CHANNEL,
            _U16.pack(channel_id)
            + _U16.pack(schema_id)
            + _text(topic)
            + _text(message_encoding)
            + _string_map(metadata),
        )
        self._channels.append(record)
        self._channel_counts[channel_id] = 0
        self._chunk += record
        return channel_id

    def add_metadata(self, name: str, values: dict[str, str]) -> None:
        """A Metadata record in the data section, indexed in the summary."""
        self.flush()
        record = _record(OP_METADATA, _text(name) + _string_map(values))
        self._summary_metadata_indexes.append(
            _record(
                OP_METADATA_INDEX, _U64.pack(self._position) + _U64.pack(len(record)) + _text(name)
            )
        )
        self._write(record)

    def add_message(self, channel_id: int, sequence: int, time_ns: int, data: bytes) -> None:
        """Append one message (log and publish time ``time_ns``) to the open chunk."""
        chunk = self._chunk
        index = self._chunk_indexes.get(channel_id)
        if index is None:
            index = self._chunk_indexes[channel_id] = array("Q")
        index.append(time_ns)
        index.append(len(chunk))
        chunk += _MESSAGE_HEAD.pack(
            OP_MESSAGE,
            _MESSAGE_FIXED_BYTES + len(data),
            channel_id,
            sequence & 0xFFFFFFFF,
            time_ns,
            time_ns,
        )
        chunk += data
        if self._chunk_messages == 0:
            self._chunk_start_ns = self._chunk_end_ns = time_ns
        elif time_ns > self._chunk_end_ns:
            self._chunk_end_ns = time_ns
        elif time_ns < self._chunk_start_ns:
            self._chunk_start_ns = time_ns
        self._chunk_messages += 1
        if len(chunk) >= self._chunk_bytes:
            self.flush()

    @property
    def message_count(self) -> int:
        """Messages added so far."""
        return sum(self._channel_counts.values()) + self._chunk_messages

    @property
    def time_range_ns(self) -> tuple[int, int]:
        """The earliest and latest message time so far (0, 0 before the first message)."""
        spans = list(self._chunk_spans)
        if self._chunk_messages:
            spans.append((self._chunk_start_ns, self._chunk_end_ns))
        if not spans:
            return 0, 0
        return min(start for start, _ in spans), max(end for _, end in spans)

    def flush(self) -> None:
        """Close the open chunk (with its message indexes) and hand the bytes to the operating
        system.
        """
        if self._chunk:
            self._close_chunk()
        self._stream.flush()

    def _close_chunk(self) -> None:
        records = self._chunk
        if not self._chunk_messages:
            self._chunk_start_ns = self._chunk_end_ns = 0
        else:
            self._chunk_spans.append((self._chunk_start_ns, self._chunk_end_ns))
        chunk_start = self._position
        head = _CHUNK_HEAD.pack(
            OP_CHUNK,
            8 + 8 + 8 + 4 + 4 + 8 + len(records),
            self._chunk_start_ns,
            self._chunk_end_ns,
            len(records),
            zlib.crc32(records),
            0,
            len(records),
        )
        self._write(head)
        self._write(records)
        chunk_length = self._position - chunk_start
        index_start = self._position
        offsets = bytearray()
        for channel_id, index in self._chunk_indexes.items():
            self._channel_counts[channel_id] += len(index) // 2
            offsets += _U16.pack(channel_id) + _U64.pack(self._position)
            entries = _little_endian(index)
            self._write(
                _INDEX_HEAD.pack(OP_MESSAGE_INDEX, 2 + 4 + len(entries), channel_id, len(entries))
                + entries
            )
        body = (
            _U64.pack(self._chunk_start_ns)
            + _U64.pack(self._chunk_end_ns)
            + _U64.pack(chunk_start)
            + _U64.pack(chunk_length)
            + _U32.pack(len(offsets))
            + bytes(offsets)
            + _U64.pack(self._position - index_start)
            + _text("")
            + _U64.pack(len(records))
            + _U64.pack(len(records))
        )
        self._summary_chunk_indexes.append(_record(OP_CHUNK_INDEX, body))
        self._chunk = bytearray()
        self._chunk_indexes = {}
        self._chunk_messages = 0

    def finish(self) -> None:
        """Close the last chunk and write the data end, summary, footer and closing magic."""
        if self._chunk:
            self._close_chunk()
        self._write(_record(OP_DATA_END, _U32.pack(0)))
        summary_start = self._position
        start_ns, end_ns = self.time_range_ns
        statistics = (
            _U64.pack(self.message_count)
            + _U16.pack(len(self._schemas))
            + _U32.pack(len(self._channels))
            + _U32.pack(0)
            + _U32.pack(len(self._summary_metadata_indexes))
            + _U32.pack(len(self._summary_chunk_indexes))
            + _U64.pack(start_ns)
            + _U64.pack(end_ns)
            + _U32.pack(10 * len(self._channel_counts))
            + b"".join(_U16.pack(c) + _U64.pack(n) for c, n in self._channel_counts.items())
        )
        groups = [
            (OP_SCHEMA, self._schemas),
            (OP_CHANNEL, self._channels),
            (OP_STATISTICS, [_record(OP_STATISTICS, statistics)]),
            (OP_METADATA_INDEX, self._summary_metadata_indexes),
            (OP_CHUNK_INDEX, self._summary_chunk_indexes),
        ]
        summary = bytearray()
        offsets = bytearray()
        for opcode, records in groups:
            if records:
                group = b"".join(records)
                offsets += _record(
                    OP_SUMMARY_OFFSET,
                    bytes([opcode])
                    + _U64.pack(summary_start + len(summary))
                    + _U64.pack(len(group)),
                )
                summary += group
        summary_offset_start = summary_start + len(summary)
        summary += offsets
        footer_fields = (
            _RECORD_HEAD.pack(OP_FOOTER, 8 + 8 + 4)
            + _U64.pack(summary_start)
            + _U64.pack(summary_offset_start)
        )
        summary_crc = zlib.crc32(footer_fields, zlib.crc32(summary))
        self._write(summary + footer_fields + _U32.pack(summary_crc) + MAGIC)
        self._stream.flush()
