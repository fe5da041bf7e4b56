"""Recording onto a disk that fills up mid-run: one line naming the bag and the cause, exit 1
within 2 s of the disk filling, every node stopped, and a partial bag that ``recover`` turns
into a readable one. A record path that cannot be written at all is refused before any node
starts, with exit 2.

The small disk is a 3 MiB tmpfs the test mounts for itself (the bag fills it in a few seconds
of stepping); without the right to mount, those tests are skipped and say so.
"""

import os
import shutil
import subprocess
import sys
import time

import pytest
from mcap.reader import make_reader

pytestmark = [pytest.mark.graph, pytest.mark.slow]

COMMAND = [sys.executable, "-m", "suspension_regen.console"]


def mounted_tmpfs(where, *options):
    where.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", ",".join(options), "tmpfs", str(where)],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {done.stderr.strip() or done.returncode}")
    return where


@pytest.fixture
def small_disk(tmp_path):
    where = mounted_tmpfs(tmp_path / "small", "size=3m")
    yield where
    subprocess.run(["umount", "-l", str(where)], check=False)


@pytest.fixture
def read_only_disk(tmp_path):
    where = mounted_tmpfs(tmp_path / "read_only", "size=1m", "ro")
    yield where
    subprocess.run(["umount", "-l", str(where)], check=False)


@pytest.mark.parametrize("mode", [["--multi-process"], []], ids=["multi-process", "single"])
def test_a_disk_that_fills_mid_run_stops_it_with_a_bag_to_recover(small_disk, tmp_path, mode):
    bag = small_disk / "bag"
    namespace = f"/full_disk_{os.getpid()}_{len(mode)}"
    process = subprocess.Popen(
        [
            *COMMAND,
            "run",
            "--duration",
            "60",
            "--namespace",
            namespace,
            "--record",
            str(bag),
            *mode,
        ],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    full_at = None
    deadline = time.monotonic() + 180
    while process.poll() is None and time.monotonic() < deadline:
        if full_at is None and shutil.disk_usage(small_disk).free < 64 * 1024:
            full_at = time.monotonic()
        time.sleep(0.01)
    if process.poll() is None:
        process.kill()
    ended_at = time.monotonic()
    err = process.communicate()[1]
    assert process.returncode == 1, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert str(bag) in lines[0] and "No space left on device" in lines[0], lines[0]
    assert full_at is not None and ended_at - full_at <= 2.0, ended_at - (full_at or 0)
    found = subprocess.run(["pgrep", "-f", f"__ns:={namespace}"], capture_output=True, check=False)
    assert found.stdout.split() == []
    recovered = tmp_path / "recovered"
    done = subprocess.run(
        [*COMMAND, "recover", str(bag), "--out", str(recovered)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode in (0, 3), done.stderr
    with open(recovered / "recovered_0.mcap", "rb") as handle:
        reader = make_reader(handle)
        summary = reader.get_summary()
        steps = sum(1 for _ in reader.iter_messages(topics=[f"{namespace}/quarter_car/state"]))
    assert summary is not None and steps > 500


@pytest.mark.parametrize("how", ["a file in the way", "a read-only disk"])
def test_a_record_path_that_cannot_be_written_is_refused_before_any_node_starts(
    tmp_path, request, how
):
    if how == "a file in the way":
        (tmp_path / "taken").write_text("keep me")
        bag = tmp_path / "taken" / "bag"
    else:
        bag = request.getfixturevalue("read_only_disk") / "bag"
    started = time.monotonic()
    done = subprocess.run(
        [*COMMAND, "run", "--duration", "5", "--record", str(bag)],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
        timeout=120,
    )
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and str(bag) in lines[0] and "cannot record there" in lines[0], lines
    assert time.monotonic() - started < 10.0
    assert not bag.exists()
    if how == "a file in the way":
        assert (tmp_path / "taken").read_text() == "keep me"
