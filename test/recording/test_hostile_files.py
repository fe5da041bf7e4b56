"""Hostile input to the commands that read bags or params files: every one ends with its
documented status (0, 2, or recover's 3 and 1) and at most one line on stderr, never a
traceback; ``recover`` never changes its source and writes nothing outside ``-o``.

The bags are a small real recording cut at arbitrary offsets, with bytes flipped, with its
channels' schemas (and the metadata's topic types) swapped, and with its time stamps out of
order or huge. ``evaluate``, ``recover`` and ``run --road-from`` (up to where the graph would
start) run in this process; ``replay`` runs as the command, fast.
"""

import contextlib
import hashlib
import io
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import cli
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from suspension_regen import cli as command_line
from suspension_regen.errors import BagError
from suspension_regen.tools.replay import load_messages

pytestmark = pytest.mark.graph

STATUSES = {"evaluate": {0, 2}, "recover": {0, 1, 2, 3}, "run": {0, 2}, "replay": {0, 2}}
STARTED = 0


def repeatable(examples):
    """The same ``examples`` drawn on every run (CI repeats itself), beside a module fixture."""
    return settings(
        max_examples=examples,
        deadline=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.function_scoped_fixture],
    )


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    where = tmp_path_factory.mktemp("hostile")
    done = cli(
        *["run", "--single-process", "--duration", "1", "--set", "sim.rate_hz=200.0"],
        *["--record", "bag"],
        cwd=where,
    )
    assert done.returncode == 0, done.stderr
    bag = where / "bag"
    return Recording((bag / "bag_0.mcap").read_bytes(), (bag / "metadata.yaml").read_text())


class Recording(tuple):
    """A bag's bytes and metadata text, shown short in a failing example."""

    def __new__(cls, data, metadata):
        return super().__new__(cls, (data, metadata))

    def __repr__(self):
        return f"Recording({len(self[0])} bytes)"


def run_in_process(arguments):
    """Status and stderr of the command run in this process (no ROS is started for these)."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        status = command_line.main(arguments)
    return status, err.getvalue()


def digest(folder):
    return {
        path.relative_to(folder): hashlib.sha256(path.read_bytes()).hexdigest()
        for path in sorted(folder.rglob("*"))
        if path.is_file()
    }


def graph_not_started(*_args, **_kwargs):
    """Stands in for the launcher: ``run --road-from`` got as far as starting the graph."""
    return STARTED


def one_line(name, status, err):
    assert status in STATUSES[name], (name, status, err)
    assert "Traceback" not in err and len(err.strip().splitlines()) <= 1, (name, err)


def check(workdir, data, metadata, replay_too=False):
    if workdir.exists():
        shutil.rmtree(workdir)
    bag = workdir / "bag"
    bag.mkdir(parents=True)
    (bag / "bag_0.mcap").write_bytes(data)
    if metadata is not None:
        (bag / "metadata.yaml").write_text(metadata)
    before = digest(workdir)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("suspension_regen.graph.run.run_graph", graph_not_started)
        for name, arguments in (
            ("evaluate", ["evaluate", str(bag), "--json"]),
            ("recover", ["recover", str(bag), "-o", str(workdir / "out")]),
            ("run", ["run", "--road-from", str(bag), "--duration", "0.5"]),
        ):
            one_line(name, *run_in_process(arguments))
    try:
        load_messages(bag, None)
    except BagError as error:
        assert "\n" not in str(error)
    if replay_too:
        done = subprocess.run(
            [sys.executable, "-m", "suspension_regen.cli", "replay", str(bag), "--delay", "0"],
            check=False,
            capture_output=True,
            text=True,
            timeout=120,
            env={**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"},
            stdin=subprocess.DEVNULL,
        )
        one_line("replay", done.returncode, done.stderr)
    after = digest(workdir)
    assert {path: sha for path, sha in after.items() if path.parts[0] == "bag"} == before
    assert {path.parts[0] for path in after} <= {"bag", "out"}


def rewritten(data, schema_order, stamp):
    """The bag's messages written again with channel ``i`` given the schema of channel
    ``schema_order[i]`` and each message's time stamp ``stamp(index, log_time)``."""
    from mcap.reader import make_reader
    from mcap.writer import Writer

    reader = make_reader(io.BytesIO(data))
    summary = reader.get_summary()
    assert summary is not None
    channels = sorted(summary.channels.values(), key=lambda channel: channel.id)
    schemas = [summary.schemas[channel.schema_id] for channel in channels]
    out = io.BytesIO()
    writer = Writer(out)
    writer.start(profile="ros2", library="hostile")
    ids = {}
    for index, channel in enumerate(channels):
        schema = schemas[schema_order[index % len(schema_order)] % len(schemas)]
        schema_id = writer.register_schema(schema.name, schema.encoding, schema.data)
        ids[channel.id] = writer.register_channel(
            channel.topic, channel.message_encoding, schema_id, channel.metadata
        )
    for index, (_, channel, message) in enumerate(reader.iter_messages()):
        time_ns = stamp(index, message.log_time)
        writer.add_message(ids[channel.id], time_ns, message.data, time_ns)
    writer.finish()
    return out.getvalue()


def swapped_types(metadata, shift):
    """metadata.yaml with its topics' types rotated by ``shift``."""
    import yaml

    document = yaml.safe_load(metadata)
    topics = document["rosbag2_bagfile_information"]["topics_with_message_count"]
    types = [entry["topic_metadata"]["type"] for entry in topics]
    for index, entry in enumerate(topics):
        entry["topic_metadata"]["type"] = types[(index + shift) % len(types)]
    return yaml.safe_dump(document)


@repeatable(40)
@given(st.floats(0.0, 1.0))
def test_a_bag_cut_anywhere(recording, tmp_path, fraction):
    data, metadata = recording
    check(tmp_path / "work", data[: int(fraction * len(data))], metadata)


@repeatable(40)
@given(st.lists(st.tuples(st.floats(0.0, 1.0), st.integers(0, 7)), min_size=1, max_size=30))
@example(flips=[(0.9921875, 5)])  # a channel's QoS text no longer YAML: recover used to crash
def test_a_bag_with_bytes_flipped(recording, tmp_path, flips):
    data, metadata = recording
    flipped = bytearray(data)
    for where, bit in flips:
        flipped[min(int(where * len(data)), len(data) - 1)] ^= 1 << bit
    check(tmp_path / "work", bytes(flipped), metadata)


def test_an_empty_file_and_a_bag_without_its_metadata(recording, tmp_path):
    data, _ = recording
    check(tmp_path / "empty", b"", None)
    check(tmp_path / "bare", data, None)


@pytest.mark.parametrize(
    "text",
    ["", "[1, 2, 3]\n", "just words\n", "road_profile: 3\n", "/**:\n  ros__parameters: [1]\n", "{"],
)
def test_params_files_of_the_wrong_shape(tmp_path, text):
    config = Path(tmp_path / "params.yaml")
    config.write_text(text)
    status, err = run_in_process(["simulate", "--config", str(config), "--duration", "1"])
    assert status in (0, 2) and "Traceback" not in err and len(err.strip().splitlines()) <= 1


STAMPS = {
    "reversed": lambda index, time_ns: 10**10 - time_ns,
    "shuffled": lambda index, time_ns: time_ns + (index * 7919 % 101) * 10**6,
    "huge": lambda index, time_ns: time_ns + (2**63 if index % 97 == 5 else 0),
    "one_far": lambda index, time_ns: time_ns + (10**15 if index == 40 else 0),
    "all_equal": lambda index, time_ns: 10**9,
}


@repeatable(12)
@given(
    st.lists(st.integers(0, 20), min_size=1, max_size=12),
    st.sampled_from(sorted(STAMPS)),
    st.integers(0, 5),
)
def test_a_bag_with_schemas_types_and_stamps_scrambled(
    recording, tmp_path, schema_order, stamps, shift
):
    data, metadata = recording
    scrambled = rewritten(data, schema_order, STAMPS[stamps])
    check(tmp_path / "work", scrambled, swapped_types(metadata, shift), replay_too=True)


@repeatable(6)
@given(st.floats(0.0, 1.0))
def test_replay_of_a_bag_cut_anywhere(recording, tmp_path, fraction):
    data, metadata = recording
    check(tmp_path / "work", data[: int(fraction * len(data))], metadata, replay_too=True)
