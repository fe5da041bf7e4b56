"""What the studies' tests share: a sweep's rows, and a sweep killed and resumed."""

import csv
import os
import signal
import subprocess
import sys
import time

import yaml
from conftest import cli

ON_TWO_WORKERS = ("sweep", "spec.yaml", "--out", "out", "--workers", "2")
"""The sweep of ``spec.yaml`` into ``out`` on a local cluster of two workers."""


def rows_of(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def killed_and_resumed(spec, tmp_path, rows_before_kill, tasks):
    """``sweep`` of ``spec`` on two workers, killed (SIGKILL, its workers too) once its results
    hold ``rows_before_kill`` rows, then resumed: that each task then has one row, the rows
    written before the kill kept as they were."""
    (tmp_path / "spec.yaml").write_text(yaml.safe_dump(spec))
    process = subprocess.Popen(
        [sys.executable, "-m", "suspension_regen.cli", *ON_TWO_WORKERS],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    results = tmp_path / "out" / "results.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (
        not results.exists() or len(rows_of(results)) < rows_before_kill
    ):
        time.sleep(0.01)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=30)
    finished = rows_of(results)
    assert rows_before_kill <= len(finished) < tasks
    done = cli(*ON_TWO_WORKERS, "--resume", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    rows = rows_of(results)
    assert len(rows) == tasks and len({row["task"] for row in rows}) == tasks
    assert rows[: len(finished)] == finished
    assert f"{tasks - len(finished)} tasks run" in done.stdout
