"""The ride comparison (the paper's Table 3) and the comfort-energy trade-off."""

import csv
import json
from pathlib import Path

import pytest
from conftest import cli

from suspension_regen.config import resolve
from suspension_regen.errors import ConfigError
from suspension_regen.ride import TABLE3_SPEEDS_KMH, compare_at, paper_table3, tradeoff

SHARED_TABLE = Path(__file__).resolve().parents[2] / "shared" / "data" / "ride_table3.csv"


def test_shipped_table3_is_the_papers():
    shipped = paper_table3()
    assert tuple(shipped) == TABLE3_SPEEDS_KMH
    if SHARED_TABLE.is_file():
        rows = csv.DictReader(
            line for line in SHARED_TABLE.read_text().splitlines() if not line.startswith("#")
        )
        assert {float(r["speed_kmh"]): float(r["inhibition_ratio_pct"]) for r in rows} == {
            k: v["inhibition_ratio_pct"] for k, v in shipped.items()
        }


@pytest.mark.parametrize("speed_kmh", TABLE3_SPEEDS_KMH)
def test_energy_fed_default_beats_passive_and_pays_for_itself(speed_kmh):
    row = compare_at(resolve(None, duration_s=20.0), speed_kmh)
    assert row.energy_fed_rms_body_accel_mps2 < 0.8 * row.passive_rms_body_accel_mps2
    assert row.inhibition_ratio_pct == pytest.approx(
        100.0 * (1.0 - row.energy_fed_rms_body_accel_mps2 / row.passive_rms_body_accel_mps2)
    )
    assert row.actuation_energy_j > 0.0
    assert row.net_energy_j >= 0.0 and row.self_powered
    assert row.energy_balance_error < 0.01


def test_passive_has_nothing_to_compare():
    with pytest.raises(ConfigError, match="'passive' has nothing to compare"):
        compare_at(resolve(None, ["active_controller.mode=passive"], 5.0), 40.0)


def test_tradeoff_sweeps_gain_per_clutch():
    points = tradeoff(
        resolve(None, duration_s=5.0),
        gains=(500.0, 5000.0),
        variants=(("locked", "active_skyhook"), ("one_way", "semi_skyhook")),
    )
    assert [(p.clutch, p.gain) for p in points] == [
        ("locked", 500.0),
        ("locked", 5000.0),
        ("one_way", 500.0),
        ("one_way", 5000.0),
    ]
    active = [p for p in points if p.mode == "active_skyhook"]
    assert active[1].actuation_energy_j > active[0].actuation_energy_j
    assert all(p.actuation_energy_j == 0.0 for p in points if p.mode == "semi_skyhook")


def test_ride_command_prints_rows_beside_the_paper():
    done = cli("ride", "--duration", "5", "--speeds", "40", "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    (row,) = report["rows"]
    assert row["speed_kmh"] == 40.0 and row["paper_inhibition_ratio_pct"] == 51.87
    for key in (
        "passive_rms_body_accel_mps2",
        "energy_fed_rms_body_accel_mps2",
        "inhibition_ratio_pct",
        "harvested_energy_j",
        "actuation_energy_j",
        "net_energy_j",
    ):
        assert isinstance(row[key], float)
    table = cli("ride", "--duration", "3", "--speeds", "10,60")
    assert table.returncode == 0, table.stderr
    assert "44.42" in table.stdout and "24.99" in table.stdout


def test_tradeoff_command_writes_a_png(tmp_path):
    out = tmp_path / "tradeoff.png"
    done = cli("tradeoff", "--out", str(out), "--duration", "3", "--gains", "1000,4000", "--json")
    assert done.returncode == 0, done.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(json.loads(done.stdout)["points"]) == 8
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["ride", "--speeds", "40,fast"], "'fast' is not a speed in km/h"),
        (["ride", "--speeds", "0"], "a speed must be a finite number in (0, 250] km/h"),
        (["ride", "--set", "active_controller.mode=passive"], "'passive' has nothing to compare"),
        (["tradeoff", "--out", "exists.png"], "'exists.png' already exists"),
        (["tradeoff", "--out", "plot.jpg"], "'plot.jpg' is not a .png file name"),
        (
            ["tradeoff", "--out", "new.png", "--gains", "1,-5"],
            "every gain must be a finite number in [0, 1e6] N s/m",
        ),
        (["tradeoff"], "the following arguments are required: --out"),
    ],
)
def test_ride_bad_input_is_one_line_exit_2(tmp_path, args, says):
    (tmp_path / "exists.png").write_bytes(b"keep")
    done = cli(*args, cwd=tmp_path)
    assert done.returncode == 2
    assert says in done.stderr and done.stderr.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["exists.png"]
    assert (tmp_path / "exists.png").read_bytes() == b"keep"
