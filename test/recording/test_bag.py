"""Recordings: rosbag2-compatible bags that rosbags and mcap-ros2 read, and evaluate to the run's
own metrics.
"""

import json
import signal
import subprocess
import sys
import time
from typing import Any, cast

import pytest
import yaml
from conftest import cli, default_signal_dispositions
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Connection, ConnectionExtRosbag2
from rosbags.typesys import get_types_from_msg

from suspension_regen.config import resolve
from suspension_regen.graph.monitor import RUN_FACTS
from suspension_regen.nodes.interfaces import STEP_TOPICS
from suspension_regen.recording.bag import METADATA_RECORD, BagWriter, full_definition, type_hash

pytestmark = pytest.mark.graph

RATE_HZ = 500.0
DURATION_S = 1.0
STEPS = round(RATE_HZ * DURATION_S)


def rosbag2_qos(connection: Connection) -> Any:
    """The first QoS profile a rosbag2 connection was offered."""
    assert isinstance(connection.ext, ConnectionExtRosbag2)
    return connection.ext.offered_qos_profiles[0]


def slow_recorded_run(bag: str) -> list[str]:
    """A minute's single-process real-time drive at 100 Hz, recorded in ``bag``: long enough to
    be cut off by the test.
    """
    return [
        *[sys.executable, "-m", "suspension_regen.cli", "run", "--single-process", "--realtime"],
        *["--duration", "60", "--set", "sim.rate_hz=100.0", "--record", bag],
    ]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """One recorded single-process run and the metrics it printed."""
    where = tmp_path_factory.mktemp("recorded")
    done = cli(
        "run",
        "--single-process",
        "--duration",
        str(DURATION_S),
        "--set",
        f"sim.rate_hz={RATE_HZ}",
        "--record",
        "bag",
        "--json",
        cwd=where,
    )
    assert done.returncode == 0, done.stderr
    printed = json.loads(done.stdout)
    assert set(RUN_FACTS[:3]) <= printed.keys()
    return where / "bag", {key: value for key, value in printed.items() if key not in RUN_FACTS}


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
        assert counts[name] == (STEPS + 1 if topic.per_instant else STEPS), name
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
    rerun = resolve(None, [f"sim.rate_hz={RATE_HZ}"], DURATION_S)
    assert yaml.safe_load(info["config"]) == rerun.to_params_file()


def test_evaluate_gives_the_metrics_the_run_printed(recorded):
    bag, printed = recorded
    done = cli("evaluate", str(bag), "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == printed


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


def _bag_with_one_topic(path):
    writer = BagWriter(path)
    writer.add_topic("/suspension/road/profile", STEP_TOPICS[0].type)
    writer.close()


@pytest.mark.parametrize(
    ("make", "says"),
    [
        (lambda p: None, "no such bag"),
        (lambda p: p.write_bytes(b""), "the file is empty"),
        (lambda p: p.write_text("not a bag at all\n"), "not an MCAP file"),
        (lambda p: p.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 64), "the MCAP file is truncated"),
        (_bag_with_one_topic, "the bag lacks topics the metrics need"),
    ],
)
def test_evaluate_bad_input_is_one_line_exit_2(tmp_path, make, says):
    target = tmp_path / "input.mcap" if make is not _bag_with_one_topic else tmp_path / "thin"
    make(target)
    done = (
        cli("evaluate", str(target), "--config", str(resolve().source))
        if make is _bag_with_one_topic
        else cli("evaluate", str(target))
    )
    assert done.returncode == 2
    assert says in done.stderr and done.stderr.count("\n") == 1


def test_replay_publishes_the_recording_as_recorded(recorded, ros_node):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import BatteryState

    bag, _ = recorded
    with AnyReader([bag]) as reader:
        connection = next(c for c in reader.connections if c.topic == "/suspension/storage/state")
        recorded_voltages = [
            cast(Any, reader.deserialize(raw, c.msgtype)).voltage
            for c, _, raw in reader.messages(connections=[connection])
        ]
    node, executor = ros_node
    states: list[BatteryState] = []
    clocks: list[Any] = []
    qos = QoSProfile(
        depth=2000,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )
    node.create_subscription(BatteryState, "/suspension/storage/state", states.append, qos)
    node.create_subscription(Clock, "/clock", clocks.append, qos)
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "suspension_regen.cli",
            "replay",
            str(bag),
            "--rate",
            "2",
            "--delay",
            "5",
            "--topics",
            "/suspension/storage/state",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 120
        while process.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for _ in range(40):
            executor.spin_once(timeout_sec=0.05)
    finally:
        out, err = process.communicate(timeout=60)
    assert process.returncode == 0, err
    assert f"replayed {STEPS} messages" in out
    assert [s.voltage for s in states] == recorded_voltages
    stamps = [c.clock.sec + 1e-9 * c.clock.nanosec for c in clocks]
    assert len(stamps) == STEPS and stamps == sorted(stamps)


def test_replay_refuses_an_unknown_topic(recorded):
    bag, _ = recorded
    done = cli("replay", str(bag), "--topics", "/nowhere")
    assert done.returncode == 2 and "no topic /nowhere in the bag" in done.stderr


def test_recover_after_sigkill_loses_under_a_second(tmp_path, ros_node):
    from rosgraph_msgs.msg import Clock

    node, executor = ros_node
    clocks: list[float] = []

    def on_clock(message: Any) -> None:
        clocks.append(message.clock.sec + 1e-9 * message.clock.nanosec)

    node.create_subscription(Clock, "/clock", on_clock, 10)
    process = subprocess.Popen(
        slow_recorded_run("killed"),
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and (not clocks or clocks[-1] < 4.0):
            executor.spin_once(timeout_sec=0.02)
    finally:
        process.kill()
        process.wait(timeout=30)
    live_s = clocks[-1]
    done = cli("recover", str(tmp_path / "killed"), "-o", str(tmp_path / "saved"))
    assert done.returncode == 3, done.stderr
    with AnyReader([tmp_path / "saved"]) as reader:
        clock = next(c for c in reader.connections if c.topic == "/clock")
        last_s = max(timestamp for _, timestamp, _ in reader.messages(connections=[clock])) / 1e9
    assert live_s - 1.0 <= last_s <= live_s + 0.5
    complete = cli("recover", str(tmp_path / "saved"), "-o", str(tmp_path / "again"))
    assert complete.returncode == 0
    nothing = tmp_path / "junk.mcap"
    nothing.write_text("junk\n")
    assert cli("recover", str(nothing), "-o", str(tmp_path / "none")).returncode == 1
    assert not (tmp_path / "none").exists()


def test_road_from_a_bag_drives_exactly_the_recorded_road(recorded, tmp_path):
    bag, _ = recorded
    sets = ["--set", f"sim.rate_hz={RATE_HZ}", "--set", "active_controller.mode=semi_skyhook"]
    done = cli(
        "run",
        "--single-process",
        "--no-record",
        "--duration",
        str(DURATION_S),
        "--road-from",
        str(bag),
        *sets,
        "--json",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    replayed = json.loads(done.stdout)
    from suspension_regen.simulation import simulate

    original = simulate(
        resolve(None, [f"sim.rate_hz={RATE_HZ}", "active_controller.mode=semi_skyhook"], DURATION_S)
    ).metrics
    assert replayed["profile"] == "recorded" and original["profile"] == "iso8608"
    for key in (
        "rms_body_accel_mps2",
        "rms_tire_deflection_m",
        "harvested_energy_j",
        "distance_m",
        "energy_balance_error",
    ):
        assert replayed[key] == pytest.approx(original[key], rel=1e-9), key


@pytest.mark.parametrize(
    ("extra", "says"),
    [
        (["--set", "sim.rate_hz=1000.0"], "the road was recorded at 500 Hz; set sim.rate_hz to it"),
        (["--set", f"sim.rate_hz={RATE_HZ}", "--duration", "5"], "is longer"),
    ],
)
def test_road_from_a_bag_that_does_not_fit_is_refused(recorded, extra, says):
    bag, _ = recorded
    done = cli("run", "--no-record", "--road-from", str(bag), *extra)
    assert done.returncode == 2 and says in done.stderr and done.stderr.count("\n") == 1


def rewrite_as_another_recorder(source, target, keep_diagnostics):
    """A bag as ``ros2 bag record -a`` of the live graph writes it: zstd chunks (as its zstd_fast
    and zstd_small presets write them; its default is uncompressed, as ours), receive-time stamps,
    extra topics, none of our metadata.
    """
    from mcap.writer import CompressionType, Writer
    from rcl_interfaces.msg import Log
    from rclpy.serialization import serialize_message

    target.mkdir()
    with open(source / "bag_0.mcap", "rb") as handle, open(target / "live_0.mcap", "wb") as out:
        reader = make_reader(handle)
        summary = reader.get_summary()
        assert summary is not None
        writer = Writer(out, chunk_size=64 * 1024, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library="libmcap 1.4.1")
        schemas, channels = {}, {}
        rosout_schema = writer.register_schema(
            "rcl_interfaces/msg/Log", "ros2msg", full_definition("rcl_interfaces/msg/Log").encode()
        )
        rosout = writer.register_channel(
            "/rosout",
            "cdr",
            rosout_schema,
            {"offered_qos_profiles": "", "topic_type_hash": type_hash("rcl_interfaces/msg/Log")},
        )
        for channel in summary.channels.values():
            if channel.topic == "/diagnostics" and not keep_diagnostics:
                continue
            schema = summary.schemas[channel.schema_id]
            if schema.name not in schemas:
                schemas[schema.name] = writer.register_schema(schema.name, "ros2msg", schema.data)
            channels[channel.id] = writer.register_channel(
                channel.topic,
                "cdr",
                schemas[schema.name],
                {"offered_qos_profiles": "", "topic_type_hash": ""},
            )
        received_ns = 1_765_000_000_000_000_000
        for index, (_, channel, message) in enumerate(reader.iter_messages(log_time_order=True)):
            received_ns += 1_000 + (index * 7919) % 50_000
            if channel.id in channels:
                writer.add_message(
                    channels[channel.id], received_ns, message.data, received_ns, index
                )
            if index % 500 == 0:
                writer.add_message(
                    rosout,
                    received_ns,
                    serialize_message(Log(name="other_stack", msg=f"tick {index}")),
                    received_ns,
                    index,
                )
        writer.finish()


@pytest.mark.parametrize("keep_diagnostics", [True, False])
def test_a_bag_from_another_recorder_evaluates_with_its_config(
    recorded, tmp_path, keep_diagnostics
):
    bag, printed = recorded
    with open(bag / "bag_0.mcap", "rb") as handle:
        info = next(
            record
            for record in make_reader(handle).iter_metadata()
            if record.name == METADATA_RECORD
        ).metadata
    rewrite_as_another_recorder(bag, tmp_path / "live", keep_diagnostics)
    (tmp_path / "run.yaml").write_text(info["config"])
    done = cli("evaluate", str(tmp_path / "live"), "--config", str(tmp_path / "run.yaml"), "--json")
    assert done.returncode == 0, done.stderr
    metrics = json.loads(done.stdout)
    if keep_diagnostics:
        assert metrics == printed
    else:
        assert "unavailable" in metrics.pop("energy_audit")
        ledger_only = {
            "mechanical_energy_j",
            "peak_current_a",
            "storage_final_voltage_v",
            "linkage_end_stop_fraction",
            "clutch_engaged_fraction",
            "energy_balance_error",
            "energy_audit_j",
        }
        # the ledgers refine these: without them they are the published steps' figures
        refined = {
            "harvested_energy_j",
            "actuation_energy_j",
            "net_energy_j",
            "mean_harvested_power_w",
            "rms_linkage_force_n",
        }
        kept = ledger_only | refined
        assert metrics.keys() == printed.keys() - ledger_only
        assert {k: v for k, v in metrics.items() if k not in kept} == {
            k: v for k, v in printed.items() if k not in kept
        }
        assert metrics["net_energy_j"] == pytest.approx(printed["net_energy_j"], rel=1e-9)
        assert 0.0 < metrics["harvested_energy_j"] <= printed["harvested_energy_j"]
        assert metrics["actuation_energy_j"] <= printed["actuation_energy_j"]
        assert metrics["rms_linkage_force_n"] == pytest.approx(
            printed["rms_linkage_force_n"], rel=0.05
        )
    without_config = cli("evaluate", str(tmp_path / "live"))
    assert without_config.returncode == 2 and "pass --config FILE" in without_config.stderr


def test_replay_offers_each_topic_its_recorded_qos():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    from suspension_regen.recording.bag import qos_yaml
    from suspension_regen.tools.replay import recorded_qos

    step = recorded_qos(qos_yaml(reliable=True, transient_local=True, depth=1000))
    assert (step.reliability, step.durability, step.depth) == (
        ReliabilityPolicy.RELIABLE,
        DurabilityPolicy.TRANSIENT_LOCAL,
        1000,
    )
    sensor = recorded_qos("- history: 1\n  depth: 5\n  reliability: 2\n  durability: 2\n")
    assert (sensor.reliability, sensor.durability, sensor.depth) == (
        ReliabilityPolicy.BEST_EFFORT,
        DurabilityPolicy.VOLATILE,
        5,
    )
    for unknown in ("", "not: [a, list", "- reliability: sometimes\n"):
        fallback = recorded_qos(unknown)
        assert (fallback.reliability, fallback.durability, fallback.depth) == (
            ReliabilityPolicy.RELIABLE,
            DurabilityPolicy.VOLATILE,
            10,
        )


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
