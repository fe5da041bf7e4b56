"""Your own node in the loop (``run --external``): the example controller, which imports nothing
of this package, stands in for ``active_controller`` and the run gives the built-in controller's
metrics; a graph whose outside node never comes gives up in one line naming what it waited for,
and one whose outside node stops or leaves mid-run names it as soon as it has the evidence."""

import ast
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import default_signal_dispositions
from graph_runs import (
    TIMEOUT_S,
    assert_metrics_equal,
    physics,
    run_command,
    signalled,
    wait_until_stepping,
)

from suspension_regen.config import resolve
from suspension_regen.graph.run_info import plain_yaml
from suspension_regen.model.kinds import CORNERS
from suspension_regen.nodes.registry import node_module
from suspension_regen.simulation import simulate
from suspension_regen.vehicle import load_vehicle, simulate_vehicle

pytestmark = pytest.mark.graph

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "skyhook_controller.py"
SEMI = ["--set", "active_controller.mode=semi_skyhook"]
CLI = [sys.executable, "-m", "suspension_regen.cli"]
EXTERNAL_LINKAGE = ["--external", "linkage_generator"]


def start_outside(*command):
    """An outside node as a user starts it, in its own process (``python COMMAND``)."""
    return subprocess.Popen(
        [sys.executable, *command],
        preexec_fn=default_signal_dispositions,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def start_example(*parameters):
    """The example controller as a user starts it, in its own process."""
    arguments = [a for name, value in parameters for a in ("-p", f"{name}:={value}")]
    return start_outside(str(EXAMPLE), "--ros-args", *arguments)


def graph_run(*arguments):
    """``suspension-regen run ARGUMENTS``, to its end."""
    return subprocess.run(
        [*CLI, "run", *arguments], check=False, capture_output=True, text=True, timeout=TIMEOUT_S
    )


def stop(process):
    """Stop the example as a user would (SIGTERM); it must leave cleanly."""
    process.terminate()
    try:
        _, err = process.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()
        process.communicate()
        raise
    assert process.returncode == 0 and "Traceback" not in err, err


def test_the_example_imports_nothing_of_this_package():
    imported = set()
    for node in ast.walk(ast.parse(EXAMPLE.read_text())):
        if isinstance(node, ast.Import):
            imported |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module.split(".")[0])
    standard = {"__future__", "collections", "signal"}
    assert imported <= standard | {"rclpy", "geometry_msgs", "sensor_msgs", "std_msgs"}


def test_the_example_leaves_no_shared_memory_behind():
    before = {p.name for p in Path("/dev/shm").glob("fastrtps_*")}
    example = start_example()
    time.sleep(3.0)
    stop(example)
    assert {p.name for p in Path("/dev/shm").glob("fastrtps_*")} <= before


@pytest.mark.parametrize("mode", [["--multi-process"], []], ids=["multi", "single"])
def test_the_example_controller_in_the_loop_gives_the_built_in_controllers_metrics(mode):
    example = start_example(("mode", "semi"))
    try:
        done = graph_run(
            "--no-record",
            "--json",
            "--duration",
            "2",
            "--external",
            "active_controller",
            *SEMI,
            *mode,
        )
    finally:
        stop(example)
    assert done.returncode == 0, done.stderr
    graph = json.loads(done.stdout)
    assert graph["external_nodes"] == "active_controller"
    config = resolve(None, ["active_controller.mode=semi_skyhook"], 2.0)
    assert_metrics_equal(graph, simulate(config).metrics)


def test_a_bag_recorded_with_an_outside_controller_evaluates_to_the_runs_metrics(tmp_path):
    """``evaluate`` of a bag whose controller was an outside node gives the run's metrics."""
    from suspension_regen.tools.evaluate import evaluate_bag

    bag = tmp_path / "bag"
    example = start_example(("mode", "semi"))
    try:
        done = graph_run(
            "--json",
            "--duration",
            "2",
            "--external",
            "active_controller",
            *SEMI,
            "--record",
            str(bag),
        )
    finally:
        stop(example)
    assert done.returncode == 0, done.stderr
    evaluated, _ = evaluate_bag(bag)
    assert_metrics_equal(json.loads(done.stdout), evaluated)


def test_an_outside_node_that_never_comes_ends_the_run_in_one_line_naming_its_topics():
    started = time.monotonic()
    done = graph_run(
        "--no-record",
        "--duration",
        "2",
        "--external",
        "active_controller",
        "--external-timeout",
        "3",
    )
    took_s = time.monotonic() - started
    assert done.returncode == 1, done.stderr
    line = done.stderr.strip().splitlines()[-1]
    assert "no outside node for active_controller after 3 s" in line, done.stderr
    assert "/suspension/controller/force_command" in line and "outside_nodes.md" in line
    assert took_s < 60.0


@pytest.mark.parametrize(
    ("how", "says"),
    [
        (signal.SIGSTOP, "(process {pid}) is stopped"),
        (signal.SIGTERM, "is gone (nothing publishes"),
    ],
    ids=["stopped", "gone"],
)
def test_an_outside_node_that_stops_or_leaves_mid_run_is_named_within_2_s(how, says):
    """The example controller, in the loop of a long drive, is stopped (SIGSTOP: its process,
    found by its DDS participant, is in state T) or leaves (SIGTERM: nothing publishes its
    topics any more): the run ends with one line naming it, exit 1. Without such evidence a
    quiet outside node is only slow, and the run would wait ``STUCK_S``."""
    example = start_example(("mode", "semi"))
    process = subprocess.Popen(
        run_command("--duration", "120", "--external", "active_controller", *SEMI),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        wait_until_stepping()
        err, took_s = signalled(process, example.pid, how)
    finally:
        if process.poll() is None:
            process.kill()
        os.kill(example.pid, signal.SIGCONT)
        stop(example)
    line = err.strip().splitlines()[-1]
    assert process.returncode == 1, err
    assert "the outside node for active_controller" in line, line
    assert says.format(pid=example.pid) in line, line
    assert took_s < 2.0 + (1.0 if how == signal.SIGTERM else 0.0), (took_s, line)


BREAKER = Path(__file__).resolve().parent / "breaking_controller.py"


@pytest.mark.parametrize(
    ("breach", "says"),
    [
        ("late_stamp", "at step 100: its stamp 0.100500000 s is not a step time"),
        ("not_finite", "at step 100: it carries a value that is not finite"),
        ("repeated_step", "at step 99: it answers step 99 where step 100 is due"),
        (
            "wrong_type",
            "publishes /suspension/controller/force_command as std_msgs/msg/Float64; the stepping"
            " contract wants geometry_msgs/msg/WrenchStamped",
        ),
    ],
)
def test_an_outside_node_that_breaks_the_contract_is_named_with_the_topic_and_step(
    breach, says, tmp_path
):
    """An outside controller that stamps a step half a period late, sends a force that is not a
    number, answers a step twice, or publishes its force command as another type: one line
    naming the topic, the step and what was wrong, exit 1, and the bag keeps what came before."""
    breaker = start_outside(
        str(BREAKER), "--ros-args", "-p", "mode:=semi", "-p", f"breach:={breach}"
    )
    bag = tmp_path / "bag"
    recording = ["--record", str(bag)]
    try:
        done = graph_run("--duration", "5", "--external", "active_controller", *SEMI, *recording)
    finally:
        stop(breaker)
    assert done.returncode == 1, done.stderr
    line = done.stderr.strip().splitlines()[-1]
    assert "the outside node for active_controller" in line, done.stderr
    assert says in line, line
    if breach != "wrong_type":
        assert "/suspension/controller/force_command" in line, line
        states = recorded_steps(bag, "/suspension/quarter_car/state")
        assert states[:100] == list(range(100)), states[:5]


def recorded_steps(bag, topic):
    """The steps of ``topic``'s messages in a bag, in log-time order (read with mcap alone)."""
    from mcap.reader import make_reader

    (file,) = bag.glob("*.mcap")
    with open(file, "rb") as handle:
        return [
            round(message.log_time / 1.0e6)
            for _, channel, message in make_reader(handle).iter_messages(log_time_order=True)
            if channel.topic == topic
        ]


ROAD = Path(__file__).resolve().parent / "replaying_road.py"


@pytest.mark.parametrize("mode", [["--multi-process"], []], ids=["multi", "single"])
def test_an_outside_road_replaying_a_recording_gives_the_recorded_runs_metrics(mode, tmp_path):
    """A road of the user's own (``replaying_road.py``: plain rclpy and mcap) replays the road of
    a recorded run in place of ``road_profile``: the metrics are the recorded run's."""
    bag = tmp_path / "bag"
    command = ["--json", "--duration", "2"]
    recorded = graph_run(*command, "--record", str(bag))
    assert recorded.returncode == 0, recorded.stderr
    road = start_outside(str(ROAD), "--ros-args", "-p", f"bag:={bag}")
    try:
        done = graph_run(*command, "--no-record", "--external", "road_profile", *mode)
    finally:
        stop(road)
    assert done.returncode == 0, done.stderr
    graph = json.loads(done.stdout)
    assert graph["external_nodes"] == "road_profile"
    assert_metrics_equal(graph, physics(json.loads(recorded.stdout)))


@pytest.mark.parametrize(
    ("external", "corners", "mode"),
    [
        ("front_left/active_controller", ["front_left"], []),
        ("front_left/active_controller", ["front_left"], ["--multi-process"]),
        ("*/active_controller", list(CORNERS), []),
    ],
    ids=["one-corner-single", "one-corner-multi", "every-corner-single"],
)
def test_a_vehicles_corner_controlled_from_outside_gives_the_built_in_vehicles_metrics(
    external, corners, mode
):
    """``run --vehicle --external CORNER/active_controller`` (or ``'*/active_controller'``): the
    example controller, one per corner under the corner's namespace, in the loop of the shipped
    vehicle; the car's metrics are ``simulate --vehicle``'s with the built-in controller."""
    command = ["--vehicle", "--json", "--no-record", "--duration", "1"]
    examples = [
        start_example(("mode", "semi"), ("graph_namespace", f"/{corner}")) for corner in corners
    ]
    try:
        done = graph_run(*command, "--external", external, *SEMI, *mode)
    finally:
        for example in examples:
            stop(example)
    assert done.returncode == 0, done.stderr
    graph = json.loads(done.stdout)
    assert graph["external_nodes"] == ",".join(f"{c}/active_controller" for c in corners)
    offline = simulate_vehicle(load_vehicle(None, ["active_controller.mode=semi_skyhook"], 1.0))
    assert_metrics_equal(graph, offline.metrics)


@pytest.mark.parametrize("mode", [["--multi-process"], []], ids=["multi", "single"])
def test_a_block_node_started_by_hand_stands_in_as_on_another_host(mode, tmp_path):
    """The package's own ``linkage_generator`` node, started by hand with the run's params file
    (as on a second host), stands in for the block: the graph run with ``--external
    linkage_generator`` gives the offline runner's metrics, its energy audit included (the node
    reports its ledger)."""
    config = resolve(None, [], 2.0)
    params = tmp_path / "params.yaml"
    params.write_text(plain_yaml(config.to_params_file()))
    ros_args = ["--ros-args", "--params-file", str(params), "-r", "__ns:=/suspension"]
    node = start_outside("-m", node_module("linkage_generator"), *ros_args)
    try:
        done = graph_run("--json", "--no-record", "--duration", "2", *mode, *EXTERNAL_LINKAGE)
    finally:
        node.terminate()
        node.communicate(timeout=10)
    assert done.returncode == 0, done.stderr
    graph = json.loads(done.stdout)
    assert graph["external_nodes"] == "linkage_generator"
    assert "energy_balance_error" in graph
    assert_metrics_equal(graph, simulate(config).metrics)
