"""A sweep's results file and its summary: rows appended whole and read back; a last line cut
short by a kill dropped from the file; a file that is not a sweep's refused in one line; each
grid point's mean and 95 % interval of the mean over its seeds, failed tasks counted apart."""

import math

import pytest
import scipy.stats

from suspension_regen.errors import ConfigError
from suspension_regen.studies.results import (
    FAILED,
    OK,
    ResultsFile,
    header,
    read_results,
    summarize,
    write_summary,
)
from suspension_regen.studies.spec import SEED_KEY

SWEPT = ["road_profile.grade", SEED_KEY]
METRICS = ["rms_body_accel_mps2", "mode"]


def written(path, rows):
    results = ResultsFile(path, header(SWEPT, METRICS))
    for row in rows:
        results.add(row)
    results.close()


def test_rows_are_read_back_and_a_line_cut_short_is_dropped_from_the_file(tmp_path):
    path = tmp_path / "results.csv"
    written(
        path,
        [
            {
                "task": "0",
                "status": OK,
                "road_profile.grade": "B",
                SEED_KEY: 1,
                "rms_body_accel_mps2": 0.5,
                "mode": None,
            }
        ],
    )
    with open(path, "a") as handle:
        handle.write("1,ok,,C,2,0.7")  # a kill in the middle of a row
    columns, rows = read_results(path)
    assert columns == ["task", "status", "error", "road_profile.grade", SEED_KEY, *METRICS]
    assert rows == [
        {
            "task": "0",
            "status": OK,
            "error": "",
            "road_profile.grade": "B",
            SEED_KEY: "1",
            "rms_body_accel_mps2": "0.5",
            "mode": "",
        }
    ]
    assert path.read_text().endswith("0.5,\n")
    written(
        path,
        [
            {
                "task": "1",
                "status": OK,
                "road_profile.grade": "C",
                SEED_KEY: 2,
                "rms_body_accel_mps2": 0.7,
            }
        ],
    )
    assert [row["task"] for row in read_results(path)[1]] == ["0", "1"]


@pytest.mark.parametrize("content", [b"a,b,c\n1,2,3\n", b"\xff\xfe\x00garbage\n", b""])
def test_a_file_that_is_not_a_sweeps_results_is_refused(tmp_path, content):
    path = tmp_path / "results.csv"
    path.write_bytes(content)
    with pytest.raises(ConfigError, match=r"not a sweep's results\.csv"):
        read_results(path)


def test_each_point_has_its_seeds_mean_and_interval_and_its_failures_apart(tmp_path):
    columns = header(SWEPT, METRICS)
    values = [0.5, 0.7, 0.8]
    rows = [
        {
            "task": str(i),
            "status": OK,
            "road_profile.grade": "B",
            SEED_KEY: str(i),
            "rms_body_accel_mps2": str(v),
            "mode": "regen",
        }
        for i, v in enumerate(values)
    ]
    rows.append(
        {
            "task": "3",
            "status": FAILED,
            "road_profile.grade": "C",
            SEED_KEY: "1",
            "rms_body_accel_mps2": "",
            "mode": "",
        }
    )
    rows.append(
        {
            "task": "4",
            "status": OK,
            "road_profile.grade": "C",
            SEED_KEY: "2",
            "rms_body_accel_mps2": "0.9",
            "mode": "",
        }
    )
    out_columns, table = summarize(columns, rows, SWEPT)
    assert out_columns == [
        "road_profile.grade",
        "tasks",
        "failed",
        "rms_body_accel_mps2.mean",
        "rms_body_accel_mps2.ci95_low",
        "rms_body_accel_mps2.ci95_high",
    ]
    b, c = table
    mean = sum(values) / 3
    spread = math.sqrt(sum((v - mean) ** 2 for v in values) / 2)
    half = scipy.stats.t.ppf(0.975, 2) * spread / math.sqrt(3)
    assert b[:3] == ["B", 3, 0]
    assert b[3:] == pytest.approx([mean, mean - half, mean + half])
    assert c == ["C", 2, 1, 0.9, 0.9, 0.9]
    write_summary(tmp_path, out_columns, table)
    assert (tmp_path / "summary.csv").read_text().splitlines()[0] == ",".join(out_columns)
    assert not list(tmp_path.glob(".*partial"))
