"""``simulate`` as a user runs it: its metrics as JSON or a table, a re-runnable run written
with ``--out``, and bad input refused in one line with nothing written."""

import json

import pytest
import yaml
from conftest import cli
from test_energy_chain import REGEN_METRIC_KEYS

REQUIRED_METRICS = {
    "rms_body_accel_mps2",
    "rms_suspension_travel_m",
    "rms_tire_deflection_m",
    "mean_damper_power_w",
    "duration_s",
    "rate_hz",
    "speed_kmh",
    "grade",
}


def test_simulate_json_prints_one_object_of_metrics():
    done = cli("simulate", "--duration", "5", "--set", "road_profile.grade=C", "--json")
    assert done.returncode == 0, done.stderr
    metrics = json.loads(done.stdout)
    assert set(metrics) >= REQUIRED_METRICS
    assert metrics["grade"] == "C"
    assert metrics["duration_s"] == 5.0
    assert metrics["rate_hz"] == 1000.0
    assert metrics["speed_kmh"] == pytest.approx(40.0)
    assert metrics["rms_body_accel_mps2"] > 0.0


def test_simulate_prints_a_readable_table():
    done = cli("simulate", "--duration", "2")
    assert done.returncode == 0, done.stderr
    assert "rms_body_accel_mps2" in done.stdout and "{" not in done.stdout


def test_out_writes_a_rerunnable_run(tmp_path):
    out = tmp_path / "run"
    done = cli(
        "simulate", "--duration", "3", "--set", "road_profile.seed=9", "--out", str(out), "--json"
    )
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in out.iterdir()) == ["config.yaml", "metrics.json", "trace.csv"]
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics == json.loads(done.stdout)
    header, *rows = (out / "trace.csv").read_text().splitlines()
    assert "body_accel_mps2" in header.split(",") and len(rows) == 3000
    rerun = cli("simulate", "--config", str(out / "config.yaml"), "--json")
    assert json.loads(rerun.stdout) == metrics
    assert (
        yaml.safe_load((out / "config.yaml").read_text())["/**/road_profile"]["ros__parameters"][
            "seed"
        ]
        == 9
    )


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (
            ["--set", "road_profile.grade=J"],
            "road_profile.grade: 'J' is not allowed; expected one of A, B",
        ),
        (
            ["--set", "road_profile.speed_kmh=inf"],
            "road_profile.speed_kmh: inf is not a finite number",
        ),
        (["--set", "quarter_car.wheel_mas_kg=40"], "unknown key 'quarter_car.wheel_mas_kg'"),
        (["--set", "sim.rate_hz"], "expected KEY=VALUE"),
        (["--config", "absent.yaml"], "absent.yaml: config file not found"),
        (["--config", "broken.yaml"], "broken.yaml: malformed YAML"),
        (["--config", "typed.yaml"], "quarter_car.body_mass_kg: int 300 has the wrong type"),
        (["--duration", "-4"], "'-4' must be a positive, finite number of seconds"),
        (["--duration", "soon"], "'soon' is not a number of seconds"),
        (["--frobnicate"], "unrecognized arguments: --frobnicate"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, says):
    (tmp_path / "broken.yaml").write_text("road_profile:\n  ros__parameters: {grade: [\n")
    (tmp_path / "typed.yaml").write_text(
        "quarter_car:\n  ros__parameters:\n    body_mass_kg: 300\n"
    )
    done = cli("simulate", *args, "--out", "results", cwd=tmp_path)
    assert done.returncode == 2
    assert says in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert "Traceback" not in done.stderr
    assert done.stdout == ""
    assert not (tmp_path / "results").exists()


def test_existing_output_is_never_overwritten(tmp_path):
    out = tmp_path / "results"
    out.mkdir()
    (out / "keep.txt").write_text("precious")
    done = cli("simulate", "--duration", "1", "--out", str(out))
    assert done.returncode == 2
    assert "already exists and is not an empty directory" in done.stderr
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
    assert (out / "keep.txt").read_text() == "precious"


def test_simulate_regen_json_has_the_energy_figures():
    done = cli("simulate", "--duration", "3", "--set", "active_controller.mode=regen", "--json")
    assert done.returncode == 0, done.stderr
    metrics = json.loads(done.stdout)
    for key in REGEN_METRIC_KEYS:
        assert isinstance(metrics[key], float), key


@pytest.mark.parametrize(
    "args, says",
    [
        (["--set", "linkage_generator.max_angle_deg=175.0"], "beyond the rod-interference angle"),
        (
            ["--set", "linkage_generator.operating_angle_deg=160.0"],
            "must be above linkage_generator.operating_angle_deg",
        ),
        (
            ["--set", "linkage_generator.min_angle_deg=100.0"],
            "must be below linkage_generator.operating_angle_deg",
        ),
        (
            ["--set", "rectifier_supercap.initial_voltage_v=50.0"],
            "is above rectifier_supercap.rated_voltage_v",
        ),
        (
            ["--set", "linkage_generator.pole_pairs=4.5"],
            "linkage_generator.pole_pairs: float 4.5 has the wrong type",
        ),
        (
            ["--set", "linkage_generator.gear_efficiency=0"],
            "linkage_generator.gear_efficiency: 0.0 is out of range",
        ),
        (
            ["--set", "rectifier_supercap.esr_ohm=nan"],
            "rectifier_supercap.esr_ohm: nan is not a finite number",
        ),
        (
            [
                "--set",
                "linkage_generator.torsion_model=thin_walled_cylinder",
                "--set",
                "linkage_generator.clutch=locked",
            ],
            "is not supported with linkage_generator.clutch",
        ),
        (
            ["--set", "linkage_generator.torsion_inner_diameter_m=0.02"],
            "must be below linkage_generator.torsion_outer_diameter_m",
        ),
    ],
)
def test_a_config_the_cross_key_rules_refuse_is_one_line_exit_2(args, says):
    done = cli("simulate", *args)
    assert done.returncode == 2
    assert says in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
