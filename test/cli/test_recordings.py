"""``evaluate``, ``replay`` and ``recover`` as commands: their options refused in one line, a
bag evaluated against itself as baseline (every inhibition ratio zero, every energy delta zero),
its plots written to a new directory, and a bag with nothing to recover leaving nothing behind."""

import json

import pytest
from conftest import refused_in_one_line

from suspension_regen.cli import main

pytestmark = pytest.mark.graph


def test_their_options_are_refused_in_one_line(capsys, tmp_path):
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "keep.png").write_bytes(b"keep")
    assert "playback rate must be" in refused_in_one_line(capsys, "replay", "bag", "--rate", "0")
    assert "not a number of seconds" in refused_in_one_line(
        capsys, "replay", "bag", "--delay", "soon"
    )
    assert "not an empty directory" in refused_in_one_line(
        capsys, "evaluate", "bag", "--plots", str(tmp_path / "full")
    )
    assert "already exists" in refused_in_one_line(
        capsys, "recover", "bag", "-o", str(tmp_path / "full")
    )
    assert (tmp_path / "full" / "keep.png").read_bytes() == b"keep"


def test_a_bag_against_itself_as_baseline_inhibits_nothing_and_its_plots_are_written(
    recorded, tmp_path, capsys
):
    bag, printed = recorded
    plots = tmp_path / "plots"
    arguments = ["evaluate", str(bag), "--baseline", str(bag), "--plots", str(plots), "--json"]
    assert main(arguments) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["metrics"] == printed and report["baseline"] == printed
    assert "rms_body_accel_mps2" in report["inhibition_ratio_pct"]
    assert set(report["inhibition_ratio_pct"].values()) == {0.0}
    assert "net_energy_j" in report["energy_delta_j"]
    assert set(report["energy_delta_j"].values()) == {0.0}
    written = sorted(path.suffix for path in plots.iterdir())
    assert written and set(written) == {".png"}


def test_a_bag_with_nothing_to_recover_exits_1_and_writes_nothing(tmp_path, capsys):
    junk = tmp_path / "junk.mcap"
    junk.write_text("not a recording\n")
    assert main(["recover", str(junk), "-o", str(tmp_path / "saved")]) == 1
    assert "nothing could be recovered" in capsys.readouterr().err
    assert not (tmp_path / "saved").exists()
