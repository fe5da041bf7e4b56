"""``sweep`` and ``optimize`` as commands: their options refused in one line, and each command's
summary printed from what its study wrote."""

import csv

import pytest
import yaml
from conftest import refused_in_one_line

from suspension_regen.cli import main


@pytest.mark.parametrize("command", ["sweep", "optimize"])
def test_their_options_are_refused_in_one_line(capsys, command):
    assert "--out" in refused_in_one_line(capsys, command, "spec.yaml")
    assert "from 1 to" in refused_in_one_line(
        capsys, command, "spec.yaml", "--out", "o", "--workers", "0"
    )
    both = refused_in_one_line(
        capsys, command, "spec.yaml", "--out", "o", "--workers", "2", "--scheduler", "tcp://x:1"
    )
    assert "not allowed with argument" in both


def test_sweep_prints_how_many_tasks_ran_and_where_the_results_are(
    threaded_cluster, tmp_path, capsys
):
    spec = {"set": {"sim.duration_s": 0.2}, "grid": {"road_profile.seed": [1, 2]}}
    (tmp_path / "spec.yaml").write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    arguments = ["sweep", str(tmp_path / "spec.yaml"), "--out", str(out)]
    assert main([*arguments, "--scheduler", threaded_cluster]) == 0
    printed = capsys.readouterr().out
    assert f"2 tasks run (0 failed), 0 already done; results in {out / 'results.csv'}" in printed
    with open(out / "results.csv", newline="") as handle:
        assert len(list(csv.DictReader(handle))) == 2
    assert main([*arguments, "--scheduler", threaded_cluster, "--resume"]) == 0
    assert "0 tasks run (0 failed), 2 already done" in capsys.readouterr().out


def test_optimize_prints_its_front_a_line_a_design(threaded_cluster, tmp_path, capsys):
    spec = {
        "design": {"active_controller.skyhook_damping_n_s_per_m": [500.0, 5000.0]},
        "set": {"sim.duration_s": 0.2},
        "seeds": 1,
        "population": 2,
    }
    (tmp_path / "spec.yaml").write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    arguments = ["optimize", str(tmp_path / "spec.yaml"), "--out", str(out), "--trials", "4"]
    assert main([*arguments, "--scheduler", threaded_cluster]) == 0
    printed = capsys.readouterr().out.splitlines()
    with open(out / "pareto.csv", newline="") as handle:
        front = list(csv.DictReader(handle))
    assert printed[0].startswith(f"Pareto front ({len(front)} designs;")
    assert len(front) >= 1 and len(printed) == 1 + len(front)
    for rank, (line, row) in enumerate(zip(printed[1:], front, strict=True), start=1):
        assert line.startswith(f"  design_{rank:02d}: ")
        damping = float(row["active_controller.skyhook_damping_n_s_per_m"])
        assert f"skyhook_damping_n_s_per_m={damping:.4g}" in line
