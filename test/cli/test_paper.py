"""The paper's commands as a user runs them: ``bench`` beside Table 2, ``identify`` writing a new
params file, and their bad input refused in one line."""

import json

import pytest
import yaml
from conftest import cli


def test_bench_prints_table_2_beside_the_model():
    done = cli("bench", "--json")
    assert done.returncode == 0, done.stderr
    points = json.loads(done.stdout)["points"]
    assert [p["excitation_hz"] for p in points] == [0.83, 1.16, 1.49, 1.82]
    for point in points:
        for key in ("max_current_a", "max_voltage_v", "max_power_w"):
            assert abs(point[f"error_{key}"]) < 0.10
    table = cli("bench", "--frequencies", "1.0,1.82")
    assert table.returncode == 0 and "29.01" in table.stdout and "1.00" in table.stdout


def test_identify_writes_a_new_params_file(tmp_path):
    out = tmp_path / "fitted.yaml"
    done = cli(
        "identify",
        "--fit",
        "linkage_generator.emf_constant_v_s_per_rad",
        "--out",
        str(out),
        "--json",
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    fitted = yaml.safe_load(out.read_text())["/**/linkage_generator"]["ros__parameters"][
        "emf_constant_v_s_per_rad"
    ]
    assert fitted == pytest.approx(report["values"]["linkage_generator.emf_constant_v_s_per_rad"])
    assert report["rms_relative_error"] < 0.05
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["bench", "--frequencies", "1,x"], "is not a comma-separated list of frequencies"),
        (
            ["bench", "--frequencies", "-1"],
            "every frequency must be a finite number in (0, 100] Hz",
        ),
        (
            ["bench", "--set", "linkage_generator.clutch=magnetic"],
            "linkage_generator.clutch: 'magnetic' is not allowed",
        ),
        (
            ["identify", "--fit", "quarter_car.body_mass_kg"],
            "'quarter_car.body_mass_kg' cannot be fitted",
        ),
        (["identify", "--out", "exists.yaml"], "'exists.yaml' already exists; choose a new file"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_keeps_what_exists(tmp_path, args, says):
    (tmp_path / "exists.yaml").write_text("keep\n")
    done = cli(*args, cwd=tmp_path)
    assert done.returncode == 2
    assert says in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert (tmp_path / "exists.yaml").read_text() == "keep\n"
