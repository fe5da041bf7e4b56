"""``suspension-regen recover``: turn what a killed recorder left on disk into a valid bag.

The recorder writes its MCAP file in small chunks; a SIGKILL leaves every closed
chunk on disk but no index, summary or ``metadata.yaml``. Recovery reads the file
record by record up to where it breaks off and writes the schemas, channels, run
metadata and messages it found into a new bag directory.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from suspension_regen.errors import BagError
from suspension_regen.recording.bag import BagWriter, bag_file

EXIT_COMPLETE, EXIT_NOTHING, EXIT_TAIL_LOST = 0, 1, 3


@dataclass(frozen=True)
class Recovery:
    """What a recovery found."""

    messages: int
    complete: bool
    """The source ended with its footer: nothing was lost."""
    out: Path

    @property
    def exit_status(self) -> int:
        """0 nothing lost, 3 a tail lost, 1 nothing recovered."""
        if self.messages == 0:
            return EXIT_NOTHING
        return EXIT_COMPLETE if self.complete else EXIT_TAIL_LOST


def recover_bag(source: Path, out: Path | None = None) -> Recovery:
    """Copy every whole record of ``source`` into the new bag ``out`` (default:
    ``SOURCE-recovered``).

    Raises:
        BagError: the source does not exist, or ``out`` does.
    """
    from mcap.records import Channel, Footer, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader

    file = bag_file(source)
    target = (
        out
        if out is not None
        else source.with_name(f"{source.name.removesuffix('.mcap')}-recovered")
    )
    if target.exists():
        raise BagError(f"{target}: already exists; choose a new output path with -o")
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    run_info: dict[str, str] = {}
    kept: list[Message] = []
    complete = False
    with open(file, "rb") as handle:
        try:
            for record in StreamReader(handle, skip_magic=False, emit_chunks=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Metadata) and record.name == "suspension_regen":
                    run_info = dict(record.metadata)
                elif isinstance(record, Message):
                    kept.append(record)
                elif isinstance(record, Footer):
                    complete = True
        except Exception:  # noqa: BLE001 - the stream breaks off where the recorder was killed
            complete = False
    usable = [
        message
        for message in kept
        if message.channel_id in channels and channels[message.channel_id].schema_id in schemas
    ]
    if not usable:
        return Recovery(0, complete, target)
    writer = BagWriter(target, run_info)
    topics: dict[int, str] = {}
    for channel_id, channel in channels.items():
        schema = schemas.get(channel.schema_id)
        if schema is None:
            continue
        writer.add_raw_topic(
            channel.topic,
            schema.name,
            schema.data,
            channel.metadata.get("offered_qos_profiles", ""),
            channel.metadata.get("topic_type_hash", ""),
        )
        topics[channel_id] = channel.topic
    for message in usable:
        writer.write(topics[message.channel_id], message.data, message.log_time)
    writer.close()
    return Recovery(len(usable), complete, target)
