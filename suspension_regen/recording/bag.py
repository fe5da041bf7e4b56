"""rosbag2-compatible bags: an MCAP file (profile ``ros2``, ``cdr`` messages, ``ros2msg`` schemas)
beside a ``metadata.yaml``.

The writer is made to survive a crash: the chunk in progress is closed and written
to the file at least every ``FLUSH_S`` (and whenever it reaches ``CHUNK_BYTES``), so a
killed recorder loses at most that last fraction of a second. When the bag is
closed, rosbag2's metadata (version 9) goes into the MCAP file (a ``rosbag2`` metadata
record, as rosbag2 writes it, so the file alone is a bag) and into ``metadata.yaml``.
Each schema carries the full text of its message definition and of every message it
depends on (``MSG:`` sections, as rosbag2 writes them). The run's resolved config,
seed and package version go into an MCAP metadata record named ``suspension_regen``
and into ``custom_data``, so every recording can be re-run.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import yaml

from suspension_regen import __version__
from suspension_regen.errors import BagError, RecordingFailed
from suspension_regen.recording.mcap_writer import McapWriter

ROSBAG2_VERSION = 9
CHUNK_BYTES = 1024 * 1024
FLUSH_S = 0.25
"""The chunk in progress is closed and written at least this often, so a crash loses well under a
second.
"""
FLUSH_CHECK_EVERY = 64
METADATA_RECORD = "suspension_regen"
ROSBAG2_METADATA_RECORD = "rosbag2"
"""The MCAP metadata record in which rosbag2 keeps the bag's ``metadata.yaml`` content
(``serialized_metadata``).
"""
PRIMITIVES = {
    "bool",
    "byte",
    "char",
    "float32",
    "float64",
    "int8",
    "uint8",
    "int16",
    "uint16",
    "int32",
    "uint32",
    "int64",
    "uint64",
    "string",
    "wstring",
}
SEPARATOR = "=" * 80


def bag_file(path: Path) -> Path:
    """The MCAP file of a bag directory, or the file itself."""
    if not path.exists():
        raise BagError(f"{path}: no such bag (a rosbag2 directory or an .mcap file)")
    if path.is_dir():
        files = sorted(path.glob("*.mcap"))
        if not files:
            raise BagError(
                f"{path}: no .mcap file in this directory; expected a rosbag2 bag recorded in MCAP"
            )
        return files[0]
    return path


def type_name(message_type: type) -> str:
    """``pkg/msg/Type`` of a generated message class."""
    module = message_type.__module__.split(".")
    return f"{module[0]}/msg/{message_type.__name__}"


def _share_directories() -> list[Path]:
    prefixes = [Path(sys.prefix)] + [
        Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p
    ]
    return [prefix / "share" for prefix in prefixes]


def _definition_text(name: str) -> str:
    package, _, message = name.split("/")
    for share in _share_directories():
        path = share / package / "msg" / f"{message}.msg"
        if path.is_file():
            return path.read_text()
    raise BagError(
        f"cannot find the definition of {name} (looked for {package}/msg/{message}.msg under"
        f" {', '.join(map(str, _share_directories()))})"
    )


def _dependencies(name: str, text: str) -> list[str]:
    package = name.split("/")[0]
    found: list[str] = []
    for raw_line in text.splitlines():
        line = raw_line.split("#", 1)[0].strip()
        if not line:
            continue
        field_type = line.split()[0].split("[", 1)[0].split("<=", 1)[0]
        if field_type in PRIMITIVES:
            continue
        parts = field_type.split("/")
        full = f"{parts[0]}/msg/{parts[-1]}" if len(parts) > 1 else f"{package}/msg/{field_type}"
        if full not in found:
            found.append(full)
    return found


def full_definition(name: str) -> str:
    """The ``ros2msg`` schema text of ``name``: its definition, then every dependency's, each
    once.
    """
    main = _definition_text(name)
    order: list[str] = []
    pending = _dependencies(name, main)
    while pending:
        dependency = pending.pop(0)
        if dependency in order:
            continue
        order.append(dependency)
        pending.extend(_dependencies(dependency, _definition_text(dependency)))
    sections = [main.rstrip("\n")]
    for dependency in order:
        package, _, message = dependency.split("/")
        sections.append(
            f"{SEPARATOR}\nMSG: {package}/{message}\n{_definition_text(dependency).rstrip(chr(10))}"
        )
    return "\n".join(sections) + "\n"


def type_hash(name: str) -> str:
    """The RIHS01 type hash the installed interface declares (empty if it declares none, or the
    name is not ``package/msg/Type``, as in a damaged bag that ``recover`` copies).
    """
    import json

    parts = name.split("/")
    if len(parts) != 3 or not all(parts):
        return ""
    package, _, message = parts
    for share in _share_directories():
        path = share / package / "msg" / f"{message}.json"
        if path.is_file():
            for entry in json.loads(path.read_text()).get("type_hashes", []):
                if entry.get("type_name") == name:
                    return str(entry["hash_string"])
    return ""


INFINITE_DURATION = {"sec": 9223372036, "nsec": 854775807}
"""``RMW_DURATION_INFINITE``, as rmw reports an unset deadline, lifespan or lease."""


def offered_qos(reliable: bool, transient_local: bool, depth: int) -> list[dict[str, Any]]:
    """One publisher's offered QoS as rosbag2 version 9 stores it (policies by name)."""
    return [
        {
            "history": "keep_last",
            "depth": depth,
            "reliability": "reliable" if reliable else "best_effort",
            "durability": "transient_local" if transient_local else "volatile",
            "deadline": dict(INFINITE_DURATION),
            "lifespan": dict(INFINITE_DURATION),
            "liveliness": "automatic",
            "liveliness_lease_duration": dict(INFINITE_DURATION),
            "avoid_ros_namespace_conventions": False,
        }
    ]


def qos_yaml(reliable: bool, transient_local: bool, depth: int) -> str:
    """The ``offered_qos_profiles`` text of an MCAP channel (the YAML of :func:`offered_qos`)."""
    return yaml.dump(
        offered_qos(reliable, transient_local, depth), Dumper=_PlainDumper, sort_keys=False
    )


class _PlainDumper(yaml.SafeDumper):
    """Writes repeated values out in full (rosbag2 readers expect no YAML anchors)."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


@dataclass
class _Channel:
    topic: str
    type_name: str
    qos: str
    channel_id: int
    count: int = 0


def check_bag_path(directory: Path) -> None:
    """Refuse a new bag path that cannot be recorded to, before a run starts.

    Raises:
        BagError: the path exists, or the nearest existing folder above it is not a folder this
            process may write in (a file in the way, a read-only disk, no permission).
    """
    if directory.exists():
        raise BagError(f"{directory}: already exists; choose a new bag path")
    above = directory.absolute().parent
    while not above.exists():
        above = above.parent
    if not above.is_dir() or not os.access(above, os.W_OK | os.X_OK):
        why = "is not a folder" if not above.is_dir() else "cannot be written"
        raise BagError(
            f"{directory}: cannot record there ({above} {why});"
            " choose a bag path in a writable directory"
        )


@dataclass
class BagWriter:
    """Writes one bag directory; :meth:`close` finishes the MCAP file and writes
    ``metadata.yaml``.
    """

    directory: Path
    run_info: dict[str, str] = field(default_factory=dict)
    _stream: IO[bytes] | None = None
    _writer: McapWriter | None = None
    _channels: dict[str, _Channel] = field(default_factory=dict)
    _schemas: dict[str, int] = field(default_factory=dict)

    failure: RecordingFailed | None = None
    """Why the bag could not be written any more (after which nothing more is written)."""

    def __post_init__(self) -> None:
        check_bag_path(self.directory)
        self.file_name = f"{self.directory.name}_0.mcap"
        try:
            self.directory.mkdir(parents=True)
            self._stream = open(self.directory / self.file_name, "wb")  # noqa: SIM115 - close()
        except OSError as error:
            with contextlib.suppress(OSError):
                self.directory.rmdir()
            raise BagError(
                f"{self.directory}: cannot record there ({error.strerror or error});"
                " choose a bag path in a writable directory"
            ) from None
        self._flushed_at = time.monotonic()
        self._written = 0
        self._writer = McapWriter(self._stream, chunk_bytes=CHUNK_BYTES)
        self._writer.start(profile="ros2", library=f"suspension_regen {__version__}")
        self._writer.add_metadata(METADATA_RECORD, dict(self.run_info))

    def add_topic(
        self,
        topic: str,
        message_type: type,
        reliable: bool = True,
        transient_local: bool = True,
        depth: int = 1000,
    ) -> None:
        """Declare a topic of a message class (its schema once per type)."""
        name = type_name(message_type)
        self.add_raw_topic(
            topic,
            name,
            full_definition(name).encode(),
            qos_yaml(reliable, transient_local, depth),
            type_hash(name),
        )

    def add_raw_topic(
        self, topic: str, schema_name: str, definition: bytes, qos: str, topic_type_hash: str
    ) -> None:
        """Declare a topic from its schema text and channel metadata as they are (recovering a
        bag).
        """
        writer = self._open_writer()
        if schema_name not in self._schemas:
            self._schemas[schema_name] = writer.add_schema(schema_name, "ros2msg", definition)
        channel_id = writer.add_channel(
            topic,
            "cdr",
            self._schemas[schema_name],
            {"offered_qos_profiles": qos, "topic_type_hash": topic_type_hash},
        )
        self._channels[topic] = _Channel(topic, schema_name, qos, channel_id)

    def write(self, topic: str, data: bytes, time_ns: int) -> None:
        """Append one serialized message, logged at ``time_ns``; once the bag has failed
        (:attr:`failure`), nothing."""
        if self.failure is not None:
            return
        channel = self._channels[topic]
        try:
            self._open_writer().add_message(channel.channel_id, channel.count, time_ns, data)
        except OSError as error:
            self._failed(error)
            return
        channel.count += 1
        self._written += 1
        if self._written % FLUSH_CHECK_EVERY == 0:
            self.flush_if_due()

    def _failed(self, error: OSError) -> None:
        """Stop writing: the file keeps every chunk written before, which ``recover`` reads."""
        self.failure = RecordingFailed(
            f"recording to {self.directory} failed: {error.strerror or error};"
            f" 'suspension-regen recover {self.directory}' makes a bag of what was written"
        )
        if self._stream is not None:
            with contextlib.suppress(OSError):
                self._stream.close()
        self._writer = None

    def _open_writer(self) -> McapWriter:
        if self._writer is None:
            raise BagError(f"{self.directory}: the bag is closed")
        return self._writer

    def flush_if_due(self) -> None:
        """Write the chunk in progress to the file if it was last written over ``FLUSH_S`` ago (also
        between messages, so a stalled run's last messages reach the disk).
        """
        now = time.monotonic()
        if self._writer is not None and now - self._flushed_at > FLUSH_S:
            try:
                self._writer.flush()
            except OSError as error:
                self._failed(error)
            self._flushed_at = now

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return self._written

    def close(self) -> None:
        """Finish the MCAP file (rosbag2's own metadata record, index and summary) and write
        ``metadata.yaml`` beside it.
        """
        if self._writer is None or self._stream is None:
            return
        try:
            self._finish()
        except OSError as error:
            self._failed(error)

    def _finish(self) -> None:
        assert self._writer is not None and self._stream is not None
        first_ns, last_ns = self._writer.time_range_ns
        information = bag_information(
            self.file_name, self._channels.values(), first_ns, last_ns, self.run_info
        )
        self._writer.add_metadata(
            ROSBAG2_METADATA_RECORD,
            {"serialized_metadata": yaml.safe_dump(information, sort_keys=False)},
        )
        self._writer.finish()
        self._stream.close()
        self._writer = None
        write_metadata(self.directory, information)


def offered_profiles(qos_text: str) -> Any:
    """A channel's offered QoS profiles as metadata.yaml lists them; none if its text is not
    YAML (a damaged bag that ``recover`` copies)."""
    try:
        return yaml.safe_load(qos_text) or []
    except yaml.YAMLError:
        return []


def bag_information(
    file_name: str, channels: Any, first_ns: int, last_ns: int, run_info: dict[str, str]
) -> dict[str, Any]:
    """rosbag2's ``BagMetadata`` (version 9) of a one-file bag.

    Version 9 stores each topic's ``offered_qos_profiles`` as a YAML sequence (the
    MCAP channel keeps it as text), which is what ``ros2 bag info`` and ``play`` parse.
    """
    channels = list(channels)
    count = sum(channel.count for channel in channels)
    duration = max(0, last_ns - first_ns)
    return {
        "version": ROSBAG2_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": first_ns},
        "message_count": count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": channel.topic,
                    "type": channel.type_name,
                    "serialization_format": "cdr",
                    "offered_qos_profiles": offered_profiles(channel.qos),
                    "type_description_hash": type_hash(channel.type_name),
                },
                "message_count": channel.count,
            }
            for channel in channels
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [file_name],
        "files": [
            {
                "path": file_name,
                "starting_time": {"nanoseconds_since_epoch": first_ns},
                "duration": {"nanoseconds": duration},
                "message_count": count,
            }
        ],
        "custom_data": dict(run_info),
        "ros_distro": "jazzy",
    }


def write_metadata(directory: Path, information: dict[str, Any]) -> None:
    """``metadata.yaml``, through a temporary file so it is there whole or not at all."""
    staging = directory / ".metadata.yaml.tmp"
    staging.write_text(
        yaml.safe_dump({"rosbag2_bagfile_information": information}, sort_keys=False)
    )
    os.replace(staging, directory / "metadata.yaml")
