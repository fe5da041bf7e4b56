"""Sweeps on Dask: threaded workers for the logic, worker processes for deaths and kills."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml
from conftest import cli, faulty_run
from study_runs import ON_TWO_WORKERS, killed_and_resumed, rows_of

from suspension_regen.config import Config
from suspension_regen.metrics import flat_metrics
from suspension_regen.simulation import simulate
from suspension_regen.studies.spec import parse_spec
from suspension_regen.studies.sweep import run_sweep

SPEC = {
    "set": {"sim.duration_s": 0.5, "linkage_generator.clutch": "one_way"},
    "grid": {"active_controller.mode": ["regen", "active_skyhook"]},
    "zip": {"road_profile.speed_kmh": [40.0, 60.0], "road_profile.grade": ["B", "C"]},
    "seeds": 2,
}


def test_every_task_is_a_row_and_a_refused_config_is_a_failed_row(threaded_cluster, tmp_path):
    spec = parse_spec(SPEC, "spec.yaml", tmp_path)
    done, failed, skipped = run_sweep(spec, tmp_path / "out", scheduler=threaded_cluster)
    rows = rows_of(tmp_path / "out" / "results.csv")
    assert (done, failed, skipped) == (8, 4, 0) and len(rows) == 8
    assert {row["task"] for row in rows} == {task.task_id for task in spec.tasks()}
    refused = [row for row in rows if row["status"] == "failed"]
    assert {row["active_controller.mode"] for row in refused} == {"active_skyhook"}
    assert all("locked" in row["error"] and row["rms_body_accel_mps2"] == "" for row in refused)
    summary = rows_of(tmp_path / "out" / "summary.csv")
    assert len(summary) == 4
    for point in summary:
        if point["active_controller.mode"] == "regen":
            assert (point["tasks"], point["failed"]) == ("2", "0")
            low, mean, high = (
                float(point[f"rms_body_accel_mps2.{part}"])
                for part in ("ci95_low", "mean", "ci95_high")
            )
            assert low < mean < high
        else:
            assert (point["tasks"], point["failed"]) == ("2", "2")


def test_a_row_is_exactly_a_direct_simulate_of_its_config(threaded_cluster, tmp_path):
    spec = parse_spec({**SPEC, "set": {"sim.duration_s": 0.5}}, "spec.yaml", tmp_path)
    run_sweep(spec, tmp_path / "out", scheduler=threaded_cluster)
    rows = {row["task"]: row for row in rows_of(tmp_path / "out" / "results.csv")}
    task = spec.tasks()[-1]
    direct = flat_metrics(simulate(Config(values=dict(task.values)), keep_trace=False).metrics)
    row = rows[task.task_id]
    for name, value in direct.items():
        assert row[name] == ("" if value is None else str(value)), name


def test_a_sweep_resumes_where_it_was_killed_and_runs_each_task_once(tmp_path):
    killed_and_resumed({**SPEC, "set": {"sim.duration_s": 60.0}, "seeds": 6}, tmp_path, 3, 24)


def test_a_worker_that_dies_mid_task_has_its_task_run_again(tmp_path):
    (tmp_path / "spec.yaml").write_text(yaml.safe_dump({**SPEC, "set": {"sim.duration_s": 0.5}}))
    done = faulty_run(
        "sweep_worker",
        *ON_TWO_WORKERS,
        cwd=tmp_path,
        env={"SUSPENSION_REGEN_TEST_FAULT_MARKER": str(tmp_path / "died")},
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "died").exists()
    rows = rows_of(tmp_path / "out" / "results.csv")
    assert len(rows) == 8 and len({row["task"] for row in rows}) == 8
    assert all(row["status"] == "ok" for row in rows)


@pytest.mark.parametrize(
    "spec",
    [
        "grid: {road_profile.speeed_kmh: [40.0]}\n",
        "grid: {road_profile.speed_kmh: [900.0]}\n",
        "grid: {road_profile.speed_kmh: []}\n",
        "grid: [unclosed\n",
    ],
)
def test_a_bad_spec_exits_2_in_one_line_and_writes_nothing(spec, tmp_path):
    (tmp_path / "spec.yaml").write_text(spec)
    done = cli("sweep", "spec.yaml", "--out", "out", cwd=tmp_path)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()


def test_an_out_directory_holding_something_else_is_refused(tmp_path):
    (tmp_path / "spec.yaml").write_text(json.dumps({"grid": {"road_profile.speed_kmh": [40.0]}}))
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "mine.txt").write_text("keep")
    done = cli("sweep", "spec.yaml", "--out", "out", cwd=tmp_path)
    assert done.returncode == 2 and "--resume" in done.stderr
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["mine.txt"]


@pytest.fixture
def real_cluster(tmp_path):
    """``dask scheduler`` and one ``dask worker`` on loopback, as separate processes."""
    scheduler_file = tmp_path / "scheduler.json"
    dask = os.path.join(os.path.dirname(sys.executable), "dask")
    started = [
        subprocess.Popen(
            [
                dask,
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(scheduler_file),
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
    ]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        address = json.loads(scheduler_file.read_text())["address"]
        started.append(
            subprocess.Popen(
                [
                    dask,
                    "worker",
                    address,
                    "--nworkers",
                    "1",
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--host",
                    "127.0.0.1",
                ],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
            )
        )
        yield address
    finally:
        for process in reversed(started):
            os.killpg(process.pid, signal.SIGTERM)
            process.wait(timeout=30)


def test_a_running_cluster_is_used_by_address_or_by_dasks_setting(real_cluster, tmp_path):
    (tmp_path / "spec.yaml").write_text(yaml.safe_dump({**SPEC, "set": {"sim.duration_s": 0.5}}))
    by_flag = cli("sweep", "spec.yaml", "--out", "a", "--scheduler", real_cluster, cwd=tmp_path)
    assert by_flag.returncode == 0, by_flag.stderr
    by_setting = cli(
        "sweep",
        "spec.yaml",
        "--out",
        "b",
        cwd=tmp_path,
        env={"DASK_SCHEDULER_ADDRESS": real_cluster},
    )
    assert by_setting.returncode == 0, by_setting.stderr
    first, second = (rows_of(tmp_path / name / "results.csv") for name in ("a", "b"))
    assert len(first) == 8
    assert sorted(first, key=lambda row: row["task"]) == sorted(second, key=lambda row: row["task"])
