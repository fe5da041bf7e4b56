"""Hostile input to the commands that read bags or params files: every one ends with its
documented status (0, 2, or recover's 3 and 1) and at most one line on stderr, never a
traceback; ``recover`` never changes its source and writes nothing outside ``-o``.

The bags are a small real recording cut at arbitrary offsets or with bytes flipped; what
``replay`` reads of them (before it starts publishing) is checked the same way.
"""

import contextlib
import hashlib
import io
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_cli import cli

from suspension_regen import cli as command_line
from suspension_regen.errors import BagError
from suspension_regen.recording.replay import load_messages

pytestmark = pytest.mark.graph

STATUSES = {"evaluate": {0, 2}, "recover": {0, 1, 2, 3}}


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
    return (bag / "bag_0.mcap").read_bytes(), (bag / "metadata.yaml").read_text()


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


def check(workdir, data, metadata):
    if workdir.exists():
        shutil.rmtree(workdir)
    bag = workdir / "bag"
    bag.mkdir(parents=True)
    (bag / "bag_0.mcap").write_bytes(data)
    if metadata is not None:
        (bag / "metadata.yaml").write_text(metadata)
    before = digest(workdir)
    for name, arguments in (
        ("evaluate", ["evaluate", str(bag), "--json"]),
        ("recover", ["recover", str(bag), "-o", str(workdir / "out")]),
    ):
        status, err = run_in_process(arguments)
        assert status in STATUSES[name], (name, status, err)
        assert "Traceback" not in err and len(err.strip().splitlines()) <= 1, (name, err)
    try:
        load_messages(bag, None)
    except BagError as error:
        assert "\n" not in str(error)
    after = digest(workdir)
    assert {path: sha for path, sha in after.items() if path.parts[0] == "bag"} == before
    assert {path.parts[0] for path in after} <= {"bag", "out"}


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.floats(0.0, 1.0))
def test_a_bag_cut_anywhere(recording, tmp_path, fraction):
    data, metadata = recording
    check(tmp_path / "work", data[: int(fraction * len(data))], metadata)


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.lists(st.tuples(st.floats(0.0, 1.0), st.integers(0, 7)), min_size=1, max_size=30))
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
