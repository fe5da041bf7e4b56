"""A whole vehicle as one graph (``run --vehicle``): four corners under their own namespaces, one
``/clock``, one bag, equal to ``simulate --vehicle``."""

import glob

import pytest
from conftest import cli
from graph_runs import assert_metrics_equal, vehicle_run
from mcap.reader import make_reader

from suspension_regen.config import default_config_path
from suspension_regen.model.kinds import CORNERS
from suspension_regen.tools.evaluate import compare, evaluate_bag
from suspension_regen.vehicle import load_vehicle, simulate_vehicle

pytestmark = pytest.mark.graph

DURATION_S = 1.0


@pytest.fixture(scope="module")
def offline():
    return simulate_vehicle(load_vehicle(None, [], DURATION_S)).metrics


FULL_CAR = default_config_path("full_car.yaml")


@pytest.fixture(scope="module")
def offline_full_car():
    return simulate_vehicle(load_vehicle(FULL_CAR, [], DURATION_S)).metrics


def message_counts(bag):
    (file,) = glob.glob(f"{bag}/*.mcap")
    with open(file, "rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None and summary.statistics is not None
    return {
        summary.channels[channel].topic: count
        for channel, count in summary.statistics.channel_message_counts.items()
    }


def test_a_full_car_graph_equals_the_offline_full_car_with_one_clock_in_one_bag(
    tmp_path, offline_full_car
):
    """One process per node (sixteen corner nodes and the full car's), one monitor and recorder:
    the body's ride and every corner's energy chain equal ``simulate --vehicle`` of the same file,
    the front left road's clock is the only one, and the bag evaluates to the run."""
    bag = tmp_path / "vehicle"
    graph = vehicle_run(
        "--multi-process", "--duration", str(DURATION_S), "--record", str(bag), vehicle=FULL_CAR
    )
    assert_metrics_equal(graph, offline_full_car)
    assert graph["vehicle.rms_pitch_accel_radps2"] > 0.0
    counts = message_counts(bag)
    steps = round(DURATION_S * 1000)
    assert counts["/clock"] == steps + 1
    assert counts["/vehicle/body/accel"] == steps
    for corner in CORNERS:
        assert counts[f"/{corner}/road/profile"] == steps + 1
        assert counts[f"/{corner}/quarter_car/state"] == steps
        assert counts[f"/{corner}/storage/state"] == steps
    evaluated, _ = evaluate_bag(bag)
    assert_metrics_equal(evaluated, offline_full_car, rel=1e-12)
    ratios = compare(evaluated, evaluated)["inhibition_ratio_pct"]
    assert {f"{corner}.rms_body_accel_mps2" for corner in CORNERS} <= set(ratios)
    assert all(ratio == 0.0 for ratio in ratios.values())


def test_a_vehicle_in_one_process_equals_the_offline_vehicle(offline, offline_full_car):
    """Independent corners (the shipped vehicle), then the full car, each in one process."""
    assert_metrics_equal(
        vehicle_run("--single-process", "--duration", str(DURATION_S), "--no-record"), offline
    )
    assert_metrics_equal(
        vehicle_run(
            "--single-process", "--duration", str(DURATION_S), "--no-record", vehicle=FULL_CAR
        ),
        offline_full_car,
    )


@pytest.mark.parametrize(
    ("mode", "vehicle"),
    [
        ("--single-process", None),
        ("--single-process", FULL_CAR),
        ("--multi-process", FULL_CAR),
    ],
    ids=["corners-single", "full_car-single", "full_car-multi"],
)
def test_a_pipelined_vehicle_graph_equals_the_offline_pipelined_vehicle(mode, vehicle):
    """The pipelined exchange on a vehicle: independent corners, each corner's nodes stepping
    from the others' outputs of the step before; and the full car, whose node predicts every
    corner and whose corners' linkages and controllers correct it with all four corners' forces
    (from the other corners' namespaces, on their local buses in one process). Each equals
    ``simulate --vehicle`` of the same file."""
    overrides = ["sim.exchange=pipelined", "road_profile.grade=C"]
    offline = simulate_vehicle(load_vehicle(vehicle, overrides, DURATION_S)).metrics
    sequential = simulate_vehicle(load_vehicle(vehicle, overrides[1:], DURATION_S)).metrics
    assert offline["front_left.harvested_energy_j"] != sequential["front_left.harvested_energy_j"]
    setting = [item for override in overrides for item in ("--set", override)]
    graph = vehicle_run(
        mode, "--duration", str(DURATION_S), "--no-record", *setting, vehicle=vehicle
    )
    assert_metrics_equal(graph, offline)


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


def test_a_full_car_on_one_shared_bus_equals_the_offline_one_and_its_bag(tmp_path):
    """One ``rectifier_supercap`` under ``/vehicle`` for the four corners (in one process): the
    run, its whole-vehicle audit and its bag equal ``simulate --vehicle``."""
    from test_vehicle import shared_bus_file

    vehicle = shared_bus_file(tmp_path)
    offline = simulate_vehicle(load_vehicle(vehicle, [], DURATION_S)).metrics
    bag = tmp_path / "shared"
    graph = vehicle_run(
        "--single-process", "--duration", str(DURATION_S), "--record", str(bag), vehicle=vehicle
    )
    assert_metrics_equal(graph, offline)
    assert graph["vehicle.energy_balance_error"] < 0.01
    assert_metrics_equal(evaluate_bag(bag)[0], offline, rel=1e-12)


@pytest.mark.parametrize(
    ("arguments", "says"),
    [
        (["--vehicle", "--external", "active_controller"], "names no corner; give CORNER/"),
        (
            ["--vehicle", str(FULL_CAR), "--external", "*/quarter_car"],
            "this vehicle's quarter_car is one node for the whole car (/vehicle/full_car)",
        ),
        (["--external", "front_left/active_controller"], "a corner's block is for a vehicle"),
        (["--vehicle", "--external", "rear/active_controller"], "is not a block: give one of"),
    ],
)
def test_outside_nodes_for_a_vehicle_are_named_by_corner_and_refused_where_none_can_be(
    arguments, says
):
    done = cli("run", "--no-record", *arguments)
    assert done.returncode == 2, done.stderr
    assert says in done.stderr.strip().splitlines()[-1], done.stderr
