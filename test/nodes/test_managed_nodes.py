"""Managed nodes: a stack that orchestrates its own nodes takes the graph's five block nodes, each
started in a process of its own with ``managed: true``, through the standard lifecycle services
(``~/change_state``, ``~/get_state``) from a plain rclpy client of its own; no launcher runs."""

import subprocess
import sys
import time

import pytest
from conftest import default_signal_dispositions
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from std_srvs.srv import Trigger

from suspension_regen.config import NODE_NAMES, resolve
from suspension_regen.graph.run_info import plain_yaml
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.registry import node_module

pytestmark = pytest.mark.graph

NAMESPACE = "/managed"
STEPS = 300


def call(node, executor, client, request, timeout_s=60.0):
    """A service's first answer, the request sent again each second without one (a response can
    be lost before the server matches the client). Every request sent stays awaited: a
    transition that takes longer than a second (``configure`` on a loaded machine) answers the
    first, and a resent one is refused as asked twice."""
    deadline = time.monotonic() + timeout_s
    futures = []
    while time.monotonic() < deadline:
        if not client.wait_for_service(timeout_sec=1.0):
            continue
        futures.append(client.call_async(request))
        resend_at = time.monotonic() + 1.0
        while time.monotonic() < min(resend_at, deadline):
            executor.spin_once(timeout_sec=0.05)
            answered = [f for f in futures if f.done() and f.result() is not None]
            if answered:
                return answered[0].result()
    raise AssertionError(f"no answer from {client.srv_name}")


def transition(node, executor, name, transition_id):
    client = node.create_client(ChangeState, f"{NAMESPACE}/{name}/change_state")
    request = ChangeState.Request(transition=Transition(id=transition_id))
    return call(node, executor, client, request).success


def state(node, executor, name):
    client = node.create_client(GetState, f"{NAMESPACE}/{name}/get_state")
    return call(node, executor, client, GetState.Request()).current_state.label


def spin_for(executor, seconds):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)


@pytest.fixture
def managed_nodes(tmp_path):
    """The five block nodes of a 0.3 s drive under ``/managed``, each in its own process, waiting
    for an orchestrator."""
    config = resolve(None, [], STEPS / 1000.0)
    params = tmp_path / "params.yaml"
    params.write_text(plain_yaml(config.to_params_file()))
    processes = [
        subprocess.Popen(
            [sys.executable, "-m", node_module(name), "--ros-args", "--params-file", str(params)]
            + ["-r", f"__ns:={NAMESPACE}", "-p", "managed:=true"]
            + (["-p", "autostart:=false"] if name == "road_profile" else []),
            preexec_fn=default_signal_dispositions,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        for name in NODE_NAMES
    ]
    yield processes
    for process in processes:
        process.terminate()
    for process in processes:
        try:
            _, err = process.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            _, err = process.communicate()
        assert "Traceback" not in err, err


def test_an_orchestrator_takes_the_nodes_through_their_lifecycle_and_steps_the_graph(
    managed_nodes, ros_node
):
    """Unconfigured at start; ``configure`` makes them inactive, and inactive nodes do not step
    even once the road is started; ``activate`` steps the graph to its end (every node reports
    ``finished``); a transition asked twice is refused, not fatal; ``deactivate``, ``cleanup``
    and ``shutdown`` end them."""
    node, executor = ros_node
    states: dict[tuple[int, int], object] = {}
    node.create_subscription(
        ifc.PLANT_STATE.type,
        f"{NAMESPACE}/{ifc.PLANT_STATE.name}",
        lambda message: states.setdefault(
            (message.header.stamp.sec, message.header.stamp.nanosec), message
        ),
        ifc.STEP_QOS,
    )
    finished: set[str] = set()

    def on_diagnostics(array):
        for status in array.status:
            values = {kv.key: kv.value for kv in status.values}
            if values.get("phase") == "finished" and status.name.startswith(NAMESPACE):
                finished.add(status.name.rsplit("/", 1)[-1])

    node.create_subscription(
        ifc.DIAGNOSTICS.type, ifc.DIAGNOSTICS.name, on_diagnostics, ifc.DIAGNOSTICS_QOS
    )
    assert {name: state(node, executor, name) for name in NODE_NAMES} == dict.fromkeys(
        NODE_NAMES, "unconfigured"
    )
    for name in NODE_NAMES:
        assert transition(node, executor, name, Transition.TRANSITION_CONFIGURE), name
    assert not transition(node, executor, "quarter_car", Transition.TRANSITION_CONFIGURE)
    assert {name: state(node, executor, name) for name in NODE_NAMES} == dict.fromkeys(
        NODE_NAMES, "inactive"
    )
    start = node.create_client(Trigger, f"{NAMESPACE}/road_profile/start")
    assert call(node, executor, start, Trigger.Request()).success
    spin_for(executor, 1.0)
    assert not states, "an inactive graph stepped"
    for name in NODE_NAMES:
        assert transition(node, executor, name, Transition.TRANSITION_ACTIVATE), name
    deadline = time.monotonic() + 60.0
    while finished != set(NODE_NAMES) and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.1)
    assert finished == set(NODE_NAMES)
    assert len(states) == STEPS
    for name in NODE_NAMES:
        assert transition(node, executor, name, Transition.TRANSITION_DEACTIVATE), name
        assert transition(node, executor, name, Transition.TRANSITION_CLEANUP), name
        assert state(node, executor, name) == "unconfigured"
        shutdown = Transition.TRANSITION_UNCONFIGURED_SHUTDOWN
        assert transition(node, executor, name, shutdown), name
        assert state(node, executor, name) == "finalized"
    for process in managed_nodes:
        assert process.poll() is None, "a node ended by itself"
