"""A whole vehicle as one graph (``run --vehicle``): four corners under their own namespaces, one
``/clock``, one bag, equal to ``simulate --vehicle``."""

import glob
import json
import subprocess
import sys

import pytest
from mcap.reader import make_reader
from test_cli import cli
from test_graph import TIMEOUT_S, assert_metrics_equal

from suspension_regen.model.kinds import CORNERS
from suspension_regen.vehicle import load_vehicle, simulate_vehicle

pytestmark = pytest.mark.graph

DURATION_S = 1.0


def vehicle_run(*args):
    done = subprocess.run(
        [sys.executable, "-m", "suspension_regen.cli", "run", "--vehicle", "--json", *args],
        check=False,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.fixture(scope="module")
def offline():
    return simulate_vehicle(load_vehicle(None, [], DURATION_S)).metrics


def message_counts(bag):
    (file,) = glob.glob(f"{bag}/*.mcap")
    with open(file, "rb") as handle:
        summary = make_reader(handle).get_summary()
    return {
        summary.channels[channel].topic: count
        for channel, count in summary.statistics.channel_message_counts.items()
    }


def test_a_vehicle_graph_equals_the_offline_vehicle_with_one_clock_in_one_bag(tmp_path, offline):
    """One process per node (twenty), one monitor and recorder: the corners' own overrides (a
    lighter rear body), the front left road's clock only, and a bag that evaluates to the run."""
    bag = tmp_path / "vehicle"
    graph = vehicle_run("--duration", str(DURATION_S), "--record", str(bag))
    assert_metrics_equal(graph, offline)
    assert graph["rear_left.rms_body_accel_mps2"] != graph["front_left.rms_body_accel_mps2"]
    counts = message_counts(bag)
    steps = round(DURATION_S * 1000)
    assert counts["/clock"] == steps + 1
    for corner in CORNERS:
        assert counts[f"/{corner}/road/profile"] == steps + 1
        assert counts[f"/{corner}/storage/state"] == steps
    evaluated = cli("evaluate", str(bag), "--json")
    assert evaluated.returncode == 0, evaluated.stderr
    assert_metrics_equal(json.loads(evaluated.stdout), offline, rel=1e-12)
    compared = cli("evaluate", str(bag), "--baseline", str(bag), "--json")
    assert compared.returncode == 0, compared.stderr
    ratios = json.loads(compared.stdout)["inhibition_ratio_pct"]
    assert {f"{corner}.rms_body_accel_mps2" for corner in CORNERS} <= set(ratios)
    assert all(ratio == 0.0 for ratio in ratios.values())


def test_a_vehicle_in_one_process_equals_the_offline_vehicle(offline):
    assert_metrics_equal(
        vehicle_run("--single-process", "--duration", str(DURATION_S), "--no-record"), offline
    )


@pytest.mark.parametrize(
    ("option", "says"),
    [
        (["--namespace", "/car"], "--vehicle: --namespace is for one corner"),
        (["--foxglove"], "--vehicle: --foxglove is for one corner"),
        (["--config", "config/default.yaml"], "--vehicle: --config is for one corner"),
    ],
)
def test_a_vehicle_run_refuses_one_corners_options_before_it_starts(option, says):
    done = cli("run", "--vehicle", "--no-record", *option)
    assert done.returncode == 2
    assert (
        done.stderr.strip()
        .splitlines()[-1]
        .endswith(
            "a vehicle's corners take their config from the vehicle file and run under /front_left"
            " ... /rear_right"
        )
    )
    assert says in done.stderr
