"""Recordings: rosbag2-compatible bags that rosbags and mcap-ros2 read, recorded whole when cut
off, and flushed while quiet (``evaluate``, ``replay`` and ``recover`` of them: ``test/tools``).
"""

import signal
import subprocess
import time
from typing import Any

import pytest
import yaml
from conftest import (
    RECORDED_DURATION_S,
    RECORDED_RATE_HZ,
    RECORDED_STEPS,
    cli,
    default_signal_dispositions,
    slow_recorded_run,
)
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Connection, ConnectionExtRosbag2
from rosbags.typesys import get_types_from_msg

from suspension_regen.config import resolve
from suspension_regen.nodes.interfaces import STEP_TOPICS
from suspension_regen.recording.bag import METADATA_RECORD, BagWriter, full_definition, type_hash

pytestmark = pytest.mark.graph


def rosbag2_qos(connection: Connection) -> Any:
    """The first QoS profile a rosbag2 connection was offered."""
    assert isinstance(connection.ext, ConnectionExtRosbag2)
    return connection.ext.offered_qos_profiles[0]


def test_schemas_carry_every_dependency_definition():
    text = full_definition("sensor_msgs/msg/BatteryState")
    assert "MSG: std_msgs/Header" in text and "MSG: builtin_interfaces/Time" in text
    types = get_types_from_msg(text, "sensor_msgs/msg/BatteryState")
    assert {
        "sensor_msgs/msg/BatteryState",
        "std_msgs/msg/Header",
        "builtin_interfaces/msg/Time",
    } <= set(types)
    assert type_hash("sensor_msgs/msg/BatteryState").startswith("RIHS01_")


QOS_NAMES = {
    "history": {"keep_last", "keep_all"},
    "reliability": {"reliable", "best_effort"},
    "durability": {"transient_local", "volatile"},
    "liveliness": {"automatic", "manual_by_topic"},
}


def assert_rosbag2_v9_qos(profiles, durability):
    """What rosbag2 (version 9) decodes: a sequence of profiles, policies by name, durations as
    sec/nsec.
    """
    assert isinstance(profiles, list) and len(profiles) == 1
    (profile,) = profiles
    assert set(profile) == set(QOS_NAMES) | {
        "depth",
        "deadline",
        "lifespan",
        "liveliness_lease_duration",
        "avoid_ros_namespace_conventions",
    }
    assert all(profile[key] in names for key, names in QOS_NAMES.items()), profile
    assert profile["reliability"] == "reliable" and profile["durability"] == durability
    assert all(
        set(profile[key]) == {"sec", "nsec"}
        for key in ("deadline", "lifespan", "liveliness_lease_duration")
    )


def test_bag_is_a_rosbag2_directory_rosbags_reads_whole(recorded):
    bag, _ = recorded
    metadata = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert metadata["version"] == 9 and metadata["storage_identifier"] == "mcap"
    assert metadata["relative_file_paths"] == ["bag_0.mcap"]
    for entry in metadata["topics_with_message_count"]:
        topic = entry["topic_metadata"]
        assert_rosbag2_v9_qos(
            topic["offered_qos_profiles"],
            "volatile" if topic["name"] == "/diagnostics" else "transient_local",
        )
        assert topic["type_description_hash"].startswith("RIHS01_")
    counts: dict[str, int] = {}
    with AnyReader([bag]) as reader:
        durability = {c.topic: rosbag2_qos(c).durability.name for c in reader.connections}
        assert (
            durability["/diagnostics"] == "VOLATILE"
            and durability["/suspension/storage/state"] == "TRANSIENT_LOCAL"
        )
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    for topic in STEP_TOPICS:
        name = topic.name if topic.name.startswith("/") else f"/suspension/{topic.name}"
        assert counts[name] == (RECORDED_STEPS + 1 if topic.per_instant else RECORDED_STEPS), name
    assert counts["/diagnostics"] > 0
    assert sum(counts.values()) == metadata["message_count"]


def test_mcap_ros2_decodes_every_message_and_channels_carry_qos_and_hash(recorded):
    bag, _ = recorded
    file = bag / "bag_0.mcap"
    decoded = sum(1 for _ in read_ros2_messages(str(file)))
    with open(file, "rb") as handle:
        reader = make_reader(handle)
        summary = reader.get_summary()
        assert summary is not None
        assert reader.get_header().profile == "ros2"
        assert summary.statistics is not None
        assert decoded == summary.statistics.message_count
        for channel in summary.channels.values():
            assert channel.message_encoding == "cdr"
            assert_rosbag2_v9_qos(
                yaml.safe_load(channel.metadata["offered_qos_profiles"]),
                "volatile" if channel.topic == "/diagnostics" else "transient_local",
            )
            assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
        assert {summary.schemas[c.schema_id].encoding for c in summary.channels.values()} == {
            "ros2msg"
        }
        info = next(
            record for record in reader.iter_metadata() if record.name == METADATA_RECORD
        ).metadata
        embedded = next(
            record for record in reader.iter_metadata() if record.name == "rosbag2"
        ).metadata
    assert (
        yaml.safe_load(embedded["serialized_metadata"])
        == yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    )
    assert info["seed"] == "1" and info["namespace"] == "/suspension" and info["package_version"]
    rerun = resolve(None, [f"sim.rate_hz={RECORDED_RATE_HZ}"], RECORDED_DURATION_S)
    assert yaml.safe_load(info["config"]) == rerun.to_params_file()


def test_record_never_overwrites(tmp_path):
    (tmp_path / "taken").mkdir()
    done = cli("run", "--record", "taken", cwd=tmp_path)
    assert done.returncode == 2 and "'taken' already exists" in done.stderr
    assert list((tmp_path / "taken").iterdir()) == []


def test_interrupted_recording_is_a_complete_bag(tmp_path):
    process = subprocess.Popen(
        slow_recorded_run("cut"),
        cwd=tmp_path,
        preexec_fn=default_signal_dispositions,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    file = tmp_path / "cut" / "cut_0.mcap"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (file.is_file() and file.stat().st_size > 50_000):
        time.sleep(0.2)
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    with AnyReader([tmp_path / "cut"]) as reader:
        assert sum(1 for _ in reader.messages()) > 100


def test_messages_reach_the_disk_within_the_flush_interval_even_when_no_more_come(tmp_path):
    from mcap.stream_reader import StreamReader

    from suspension_regen.recording.bag import FLUSH_S

    writer = BagWriter(tmp_path / "quiet")
    writer.add_topic("/suspension/road/profile", STEP_TOPICS[0].type)
    for step in range(3):
        writer.write("/suspension/road/profile", b"\x00\x01\x00\x00" + bytes(36), step)

    def on_disk():
        found = 0
        with open(tmp_path / "quiet" / "quiet_0.mcap", "rb") as handle:
            try:
                for record in StreamReader(handle, skip_magic=False).records:
                    found += hasattr(record, "log_time")
            except Exception:  # noqa: BLE001 - the chunk in progress is cut, however it fails
                pass
        return found

    time.sleep(FLUSH_S + 0.05)
    writer.flush_if_due()
    assert on_disk() == 3
    writer.close()
