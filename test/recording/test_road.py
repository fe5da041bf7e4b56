"""The road read back from a recording (``run --road-from``): exactly the recorded road; a
bag that does not fit the run refused."""

import json

import pytest
from conftest import (
    RECORDED_DURATION_S,
    RECORDED_RATE_HZ,
    cli,
)

from suspension_regen.config import resolve

pytestmark = pytest.mark.graph


def test_road_from_a_bag_drives_exactly_the_recorded_road(recorded, tmp_path):
    bag, _ = recorded
    sets = [
        "--set",
        f"sim.rate_hz={RECORDED_RATE_HZ}",
        "--set",
        "active_controller.mode=semi_skyhook",
    ]
    done = cli(
        "run",
        "--single-process",
        "--no-record",
        "--duration",
        str(RECORDED_DURATION_S),
        "--road-from",
        str(bag),
        *sets,
        "--json",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    replayed = json.loads(done.stdout)
    from suspension_regen.simulation import simulate

    original = simulate(
        resolve(
            None,
            [f"sim.rate_hz={RECORDED_RATE_HZ}", "active_controller.mode=semi_skyhook"],
            RECORDED_DURATION_S,
        )
    ).metrics
    assert replayed["profile"] == "recorded" and original["profile"] == "iso8608"
    for key in (
        "rms_body_accel_mps2",
        "rms_tire_deflection_m",
        "harvested_energy_j",
        "distance_m",
        "energy_balance_error",
    ):
        assert replayed[key] == pytest.approx(original[key], rel=1e-9), key


@pytest.mark.parametrize(
    ("extra", "says"),
    [
        (["--set", "sim.rate_hz=1000.0"], "the road was recorded at 500 Hz; set sim.rate_hz to it"),
        (["--set", f"sim.rate_hz={RECORDED_RATE_HZ}", "--duration", "5"], "is longer"),
    ],
)
def test_road_from_a_bag_that_does_not_fit_is_refused(recorded, extra, says):
    bag, _ = recorded
    done = cli("run", "--no-record", "--road-from", str(bag), *extra)
    assert done.returncode == 2 and says in done.stderr and done.stderr.count("\n") == 1
