"""The node graph with real nodes: equal to the offline runner, seen by an outside subscriber, two
corners, faults.
"""

import itertools
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from conftest import default_signal_dispositions, faulty_run
from graph_runs import (
    MULTI_PROCESS,
    TIMEOUT_S,
    assert_metrics_equal,
    physics,
    run_command,
    signalled,
    spin_until,
    wait_for_running,
    wait_until_stepping,
)
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState

from suspension_regen.config import resolve
from suspension_regen.simulation import simulate

pytestmark = pytest.mark.graph


def start_slow_run(duration_s=60.0):
    """A real-time drive at 100 Hz with one process per node, by default a minute, long enough for
    a test to act on it (or on its nodes) while it runs; started as a terminal would start it (the
    test may signal it).
    """
    return subprocess.Popen(
        run_command(
            MULTI_PROCESS, "--duration", str(duration_s), "--realtime", "--set", "sim.rate_hz=100.0"
        ),
        preexec_fn=default_signal_dispositions,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def graph_metrics(*args):
    done = subprocess.run(
        run_command("--json", *args), check=False, capture_output=True, text=True, timeout=TIMEOUT_S
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_graph_metrics_equal_the_offline_runner():
    graph = graph_metrics("--duration", "2", MULTI_PROCESS)
    assert_metrics_equal(graph, simulate(resolve(None, duration_s=2.0)).metrics)
    assert 0.0 < graph["startup_s"] < graph["wall_s"]
    assert graph["real_time_factor"] > 2.0 / graph["wall_s"]
    assert not {"late_steps", "step_latency_p99_ms"} & graph.keys()


def test_single_process_graph_equals_offline_and_is_deterministic():
    overrides = [
        "active_controller.mode=semi_skyhook",
        "linkage_generator.clutch=one_way",
        "road_profile.seed=9",
    ]
    sets = [item for override in overrides for item in ("--set", override)]
    first = graph_metrics("--duration", "1.5", *sets)
    second = graph_metrics("--duration", "1.5", *sets)
    assert physics(first) == physics(second)
    assert_metrics_equal(first, simulate(resolve(None, overrides, 1.5)).metrics)


PIPELINED_DRIVE = [
    "sim.exchange=pipelined",
    "road_profile.grade=C",
    "road_profile.speed_kmh=60.0",
    "active_controller.mode=semi_skyhook",
]
"""A drive whose plant meets its stops: the prediction's correction is then a secant, which the
graph and the offline runner must take alike."""


@pytest.mark.parametrize(
    "mode",
    [[], [MULTI_PROCESS], ["--realtime"]],
    ids=["one process", "one process per node", "real time"],
)
def test_the_pipelined_graph_equals_the_offline_runner(mode):
    sets = [item for override in PIPELINED_DRIVE for item in ("--set", override)]
    graph = graph_metrics("--duration", "2", "--no-record", *mode, *sets)
    offline = simulate(resolve(None, PIPELINED_DRIVE, 2.0)).metrics
    assert offline["linkage_end_stop_fraction"] > 0.0
    assert_metrics_equal(graph, offline)


def test_an_outside_node_in_the_pipelined_exchange_is_refused():
    done = subprocess.run(
        run_command("--external", "active_controller", "--set", "sim.exchange=pipelined"),
        check=False,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    assert done.returncode == 2
    assert "an outside node steps in the sequential exchange" in done.stderr


def test_passive_graph_equals_offline():
    graph = graph_metrics(
        "--duration",
        "1",
        "--set",
        "active_controller.mode=passive",
        "--set",
        "sim.rate_hz=500.0",
    )
    assert_metrics_equal(
        graph,
        simulate(
            resolve(None, ["active_controller.mode=passive", "sim.rate_hz=500.0"], 1.0)
        ).metrics,
    )


def start_corners(corners, *args, domains=None):
    """One ``run`` per namespace in ``corners`` (namespace: seed), started together; ``domains``
    gives each its own ROS domain."""
    processes = {}
    for index, (namespace, seed) in enumerate(corners.items()):
        environment = dict(os.environ)
        if domains is not None:
            environment["ROS_DOMAIN_ID"] = str(domains[index])
        processes[namespace] = subprocess.Popen(
            run_command(*args, "--namespace", namespace, "--set", f"road_profile.seed={seed}"),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=environment,
        )
    return processes


def test_two_corners_in_two_domains_run_at_once():
    corners = {"/corner_fl": 1, "/corner_rr": 2}
    own = int(os.environ["ROS_DOMAIN_ID"])
    processes = start_corners(corners, "--json", "--duration", "1.5", domains=[own, own + 101])
    for namespace, process in processes.items():
        out, err = process.communicate(timeout=TIMEOUT_S)
        assert process.returncode == 0, err
        offline = simulate(resolve(None, [f"road_profile.seed={corners[namespace]}"], 1.5)).metrics
        assert_metrics_equal(json.loads(out), offline)


SLOW_DRIVE = (MULTI_PROCESS, "--duration", "8", "--realtime", "--set", "sim.rate_hz=100.0")
"""A drive that takes 8 s, at a rate two graphs can keep in real time together."""


def started_beside(ros_node, first_namespace, second_namespace):
    """A first graph, and once it runs a second one beside it in the same domain; returns the
    first (still running or done), the second's exit status and its last line on stderr, and
    how long the second took to stop."""
    node, executor = ros_node
    first = start_corners({first_namespace: 1}, *SLOW_DRIVE)[first_namespace]
    try:
        wait_for_running(executor, node, first_namespace)
        started = time.monotonic()
        second = start_corners({second_namespace: 2}, *SLOW_DRIVE)[second_namespace]
        _, err = second.communicate(timeout=TIMEOUT_S)
    except BaseException:
        first.kill()
        first.wait()
        raise
    return first, second.returncode, err.strip().splitlines()[-1], time.monotonic() - started


def finished(process):
    """Exit status and stderr of a process, killed if it outlives the test's patience."""
    try:
        _, err = process.communicate(timeout=TIMEOUT_S)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    return process.returncode, err


def test_a_graph_started_beside_a_running_one_with_its_own_clock_stops_and_says_why(ros_node):
    """Two clocks cannot share a ROS domain: a graph started beside a running one finds the
    running one's ``/clock`` before it starts, stops within seconds with one line naming the
    remedy, and publishes none, so the running one finishes undisturbed."""
    first, status, line, took_s = started_beside(ros_node, "/corner_fl", "/corner_rr")
    first_status, first_err = finished(first)
    assert status == 1 and took_s < 20.0, line
    assert "another graph publishes /clock in ROS domain" in line
    assert "/corner_fl/road_profile" in line and "ROS_DOMAIN_ID" in line
    assert first_status == 0, first_err


def test_a_graph_started_under_a_running_ones_namespace_stops_and_says_why(ros_node):
    """A second graph under the same namespace would mix its topics with the first one's: it
    finds the first before it steps and stops within seconds with one line naming the remedy.
    The first finishes, or, if the second's start-up already disturbed it, stops with the same
    line (never with a stall or a loss that hides the cause)."""
    said = "another graph runs under namespace /corner in ROS domain"
    first, status, line, took_s = started_beside(ros_node, "/corner", "/corner")
    first_status, first_err = finished(first)
    assert status == 1 and took_s < 20.0, line
    assert said in line and "--namespace" in line and "ROS_DOMAIN_ID" in line
    assert first_status == 0 or (
        first_status == 1 and said in first_err.strip().splitlines()[-1]
    ), first_err


def answered(executor, send, timeout_s=30, resend_s=2.0):
    """The result of a service call, sent again while unanswered: a response can be lost before the
    server matches the client.
    """
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        future = send()
        if spin_until(executor, future.done, min(resend_s, deadline - time.monotonic())):
            return future.result()
        future.cancel()
    raise AssertionError(f"no answer within {timeout_s} s")


def test_an_outside_subscriber_receives_storage_state_and_clock(ros_node):
    """A plain rclpy node, default QoS, none of this package's code."""
    node, executor = ros_node
    states: list[BatteryState] = []
    clocks: list[Any] = []
    node.create_subscription(BatteryState, "/suspension/storage/state", states.append, 10)
    node.create_subscription(Clock, "/clock", clocks.append, 10)
    process = start_slow_run(duration_s=4.0)
    try:
        assert spin_until(executor, lambda: len(states) > 20 and len(clocks) > 20, 120)
    finally:
        _, err = process.communicate(timeout=TIMEOUT_S)
    assert process.returncode == 0, err
    times = [c.clock.sec + 1e-9 * c.clock.nanosec for c in clocks]
    assert all(b > a for a, b in itertools.pairwise(times))
    assert all(40.0 < s.voltage < 48.5 and s.present and 0.0 < s.percentage <= 1.0 for s in states)


def set_parameter(executor, node, remote, name, value):
    client = AsyncParameterClient(node, remote)
    assert spin_until(executor, client.services_are_ready, 30)
    return answered(
        executor, lambda: client.set_parameters([Parameter(name, value=value)])
    ).results[0]


def test_parameters_are_validated_over_the_ros_services_and_take_effect_live(ros_node):
    node, executor = ros_node
    process = start_slow_run()
    try:
        profiles = wait_for_running(executor, node)
        road = "/suspension/road_profile"
        bad_grade = set_parameter(executor, node, road, "grade", "Z")
        assert (
            not bad_grade.successful
            and "road_profile.grade: 'Z' is not allowed; expected one of A, B" in bad_grade.reason
        )
        wrong_type = set_parameter(executor, node, road, "speed_kmh", 50)
        assert not wrong_type.successful
        read_only = set_parameter(executor, node, road, "sim.rate_hz", 200.0)
        assert not read_only.successful and "read-only" in read_only.reason
        to_passive = set_parameter(
            executor, node, "/suspension/active_controller", "mode", "passive"
        )
        assert (
            not to_passive.successful and "passive is a different suspension" in to_passive.reason
        )
        storage = "/suspension/rectifier_supercap"
        negative_load = set_parameter(executor, node, storage, "load_resistance_ohm", -5.0)
        assert (
            not negative_load.successful
            and "load_resistance_ohm out of range" in negative_load.reason
        )
        controller = "/suspension/active_controller"
        law = set_parameter(executor, node, controller, "energy_aware_law", "skyhook")
        assert law.successful, law.reason
        stiff = set_parameter(executor, node, controller, "skyhook_damping_n_s_per_m", 1.0e5)
        assert (
            not stiff.successful
            and "at 100 Hz the skyhook law of active_controller.mode energy_aware makes the sampled"
            " control loop unstable"
            in stiff.reason
            and "it needs sim.rate_hz >= " in stiff.reason
        ), stiff.reason

        def last_step_m():
            return profiles[-1].point.x - profiles[-2].point.x

        assert last_step_m() == pytest.approx(40.0 / 3.6 / 100.0)
        faster = set_parameter(executor, node, road, "speed_kmh", 80.0)
        assert faster.successful, faster.reason
        assert spin_until(executor, lambda: last_step_m() == pytest.approx(80.0 / 3.6 / 100.0), 30)
        assert set_parameter(
            executor, node, "/suspension/active_controller", "skyhook_damping_n_s_per_m", 4000.0
        ).successful
    finally:
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "interrupted" in err


def children_of(pid):
    found = subprocess.run(
        ["pgrep", "-P", str(pid)], check=False, capture_output=True, text=True
    ).stdout.split()
    return [int(p) for p in found]


def shm_files():
    return (
        {p.name for p in Path("/dev/shm").iterdir() if "fastrtps" in p.name}
        if Path("/dev/shm").is_dir()
        else set()
    )


def node_pid(launcher_pid, node):
    for pid in children_of(launcher_pid):
        if f"suspension_regen.nodes.{node}" in Path(f"/proc/{pid}/cmdline").read_bytes().decode(
            errors="replace"
        ):
            return pid
    raise AssertionError(f"no {node} child")


def test_a_finished_run_leaves_no_shared_memory_behind():
    """Every node process destroys its DDS participant before it leaves (it ends with
    ``os._exit`` once that is done), so Fast DDS's shared-memory files go with it."""
    before = shm_files()
    graph_metrics("--duration", "1", MULTI_PROCESS)
    assert shm_files() <= before


@pytest.mark.parametrize(
    ("node", "how"), [("quarter_car", signal.SIGKILL), ("linkage_generator", signal.SIGSTOP)]
)
def test_a_dead_or_stopped_node_stops_the_graph_and_is_named(node, how):
    shm_before = shm_files()
    process = start_slow_run()
    try:
        wait_until_stepping()
        children = children_of(process.pid)
        assert len(children) == 5
        err, took = signalled(process, node_pid(process.pid, node), how)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 1
    assert f"node {node}" in err and err.count("\n") == 1
    if how == signal.SIGSTOP:
        assert "stopped publishing" in err and f"{node} has stopped publishing" in err
    else:
        assert "was killed by signal 9" in err
    assert took < 12.0
    assert all(not Path(f"/proc/{pid}").exists() for pid in children)
    assert shm_files() <= shm_before


HALF_STEP_TOPICS = (
    "road/profile",
    "quarter_car/state",
    "controller/force_command",
    "controller/drive_mode",
    "linkage/force",
    "linkage/dc_output",
    "linkage/state",
    "energy/power",
    "storage/bus",
    "storage/state",
)
"""The step topics the run monitor counts, in the order a step publishes them."""


@pytest.mark.parametrize(
    ("stopped", "published"),
    [
        ("linkage_generator", (29, 29, 29, 29, 29, 28, 28, 28, 29, 28)),
        ("rectifier_supercap", (30, 30, 30, 30, 30, 30, 30, 30, 30, 29)),
        ("active_controller", (30, 30, 30, 29, 29, 29, 29, 29, 30, 29)),
        ("quarter_car", (30, 29, 29, 29, 29, 29, 29, 29, 30, 29)),
    ],
)
def test_a_node_stopped_halfway_through_its_publications_is_the_one_named(stopped, published):
    """Real time (the road waits for this step's bus): a node stopped between two of its
    publications lets the others tie.
    """
    from suspension_regen.graph.monitor import RunMonitor

    monitor = RunMonitor(None, resolve(None, duration_s=2.0), "/suspension")
    monitor.counts.update(zip(HALF_STEP_TOPICS, published, strict=True))
    assert monitor.stalled_node() == stopped


def test_a_node_takes_the_shipped_params_file_and_describes_its_parameters(ros_node):
    observer, executor = ros_node
    shipped = Path(__file__).resolve().parents[2] / "config" / "default.yaml"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "suspension_regen.nodes.rectifier_supercap",
            "--ros-args",
            "--params-file",
            str(shipped),
            "-r",
            "__ns:=/described",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        client = AsyncParameterClient(observer, "/described/rectifier_supercap")
        assert spin_until(executor, client.services_are_ready, 60)
        values = answered(
            executor, lambda: client.get_parameters(["initial_voltage_v", "sim.rate_hz"])
        )
        assert [v.double_value for v in values.values] == [46.0, 1000.0]
        described = answered(
            executor, lambda: client.describe_parameters(["load_resistance_ohm", "capacitance_f"])
        )
        load, capacitance = described.descriptors
        assert not load.read_only and capacitance.read_only
        assert "Resistive load" in load.description and "[ohm]" in load.description
        assert load.floating_point_range[0].to_value == 1.0e9
    finally:
        process.send_signal(signal.SIGINT)
        process.communicate(timeout=30)
    assert process.returncode == 0


def test_real_time_counts_late_steps_and_loses_nothing(ros_node):
    """A node made slow on purpose (stopped for 0.3 s) in a 100 Hz real-time run: the steps it
    held up are counted late, on /diagnostics and in the printed run facts, and none is lost.
    """
    observer, executor = ros_node
    late = []

    def on_diagnostics(message):
        for status in message.status:
            if status.name == "/suspension/road_profile":
                values = {kv.key: kv.value for kv in status.values}
                late.append(int(values.get("late_steps", "0")))

    from diagnostic_msgs.msg import DiagnosticArray

    observer.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 10)
    overrides = ["sim.rate_hz=100.0"]
    process = subprocess.Popen(
        run_command(
            MULTI_PROCESS, "--json", "--duration", "4", "--realtime", "--set", overrides[0]
        ),
        preexec_fn=default_signal_dispositions,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    wait_for_running(executor, observer)
    slow = node_pid(process.pid, "linkage_generator")
    os.kill(slow, signal.SIGSTOP)
    stopped_at = time.monotonic()
    time.sleep(0.3)
    os.kill(slow, signal.SIGCONT)
    stopped_ms = 1000.0 * (time.monotonic() - stopped_at)  # more than 300 on a loaded machine
    spin_until(executor, lambda: process.poll() is not None, TIMEOUT_S)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 0, err
    printed = json.loads(out)
    assert_metrics_equal(printed, simulate(resolve(None, overrides, duration_s=4.0)).metrics)
    assert 20 <= printed["late_steps"] <= 200, printed["late_steps"]
    assert max(late) == printed["late_steps"]
    assert printed["late_step_fraction"] == printed["late_steps"] / 400
    assert 0.67 * stopped_ms <= printed["worst_lateness_ms"] < stopped_ms + 300.0, stopped_ms
    assert printed["step_latency_p99_ms"] <= 1.02 * printed["worst_lateness_ms"]
    assert printed["scheduling"] == "normal"


def test_a_one_process_real_time_run_says_which_scheduling_policy_it_stepped_on():
    """``SCHED_FIFO`` where this machine permits it (``graph.scheduling``), else the normal
    policy; either way the run's results are the lockstep ones."""
    import resource

    from suspension_regen.graph.scheduling import REALTIME_PRIORITY

    permitted = (
        os.geteuid() == 0 or resource.getrlimit(resource.RLIMIT_RTPRIO)[0] >= REALTIME_PRIORITY
    )
    printed = graph_metrics("--duration", "2", "--realtime", "--set", "sim.rate_hz=100.0")
    assert printed["scheduling"] == (f"fifo {REALTIME_PRIORITY}" if permitted else "normal")
    assert_metrics_equal(printed, simulate(resolve(None, ["sim.rate_hz=100.0"], 2.0)).metrics)


def test_sigterm_stops_every_node(ros_node):
    observer, executor = ros_node
    process = start_slow_run()
    wait_for_running(executor, observer)
    children = children_of(process.pid)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130 and "every node stopped" in err
    assert len(children) == 5 and all(not Path(f"/proc/{pid}").exists() for pid in children)


@pytest.mark.parametrize("single", [True, False], ids=["single-process", "multi-process"])
def test_a_graph_whose_state_stops_being_finite_names_the_step_and_the_block(single, tmp_path):
    """The bus voltage turns NaN at step 40 (injected by ``test/faults``): the run ends with one
    line naming the step and the block, exit 1, no bag."""
    mode = [] if single else [MULTI_PROCESS]
    done = faulty_run(
        "rectifier_supercap",
        *run_command("--duration", "0.5", *mode)[3:],
        cwd=tmp_path,
    )
    assert done.returncode == 1
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert re.search(r"step 40: the rectifier_supercap block", lines[0]), lines[0]
    assert list(tmp_path.iterdir()) == []
