"""The launcher's lifecycle driver: composed nodes by their transitions, node processes through
``~/change_state``, asked again when an answer is lost, and never taken back by a late status."""

from types import SimpleNamespace

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from lifecycle_msgs.msg import Transition

from suspension_regen.graph import lifecycle
from suspension_regen.graph.lifecycle import RESEND_S, LifecycleDriver


class Future:
    def __init__(self):
        self.response = None

    def done(self):
        return self.response is not None

    def result(self):
        return self.response

    def answer(self, success):
        self.response = SimpleNamespace(success=success)


class Client:
    """A ``change_state`` client whose requests are kept, answered by the test or never."""

    def __init__(self):
        self.ready = False
        self.requests = []
        self.removed = []

    def service_is_ready(self):
        return self.ready

    def call_async(self, request):
        future = Future()
        self.requests.append((request.transition.id, future))
        return future

    def remove_pending_request(self, future):
        self.removed.append(future)


class LauncherNode:
    def __init__(self):
        self.clients = {}

    def create_client(self, _type, name):
        self.clients[name] = Client()
        return self.clients[name]


CONFIGURE, ACTIVATE = Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE


def asked(client):
    """The transitions asked of ``client``'s node, in order."""
    return [transition for transition, _ in client.requests]


def status(name, state):
    return DiagnosticArray(
        status=[DiagnosticStatus(name=name, values=[KeyValue(key="lifecycle", value=state)])]
    )


@pytest.fixture
def clock(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(lifecycle.time, "monotonic", lambda: now[0])
    return now


@pytest.fixture
def driven():
    driver = LifecycleDriver()
    node = LauncherNode()
    driver.add_process(node, "/car/quarter_car")
    return driver, node.clients["/car/quarter_car/change_state"]


@pytest.fixture
def configuring(driven, clock):
    """A node process whose service is offered, asked to configure once."""
    driver, client = driven
    client.ready = True
    driver.tick()
    return driver, client


def test_a_node_process_is_asked_to_configure_once_its_service_is_offered(driven, clock):
    driver, client = driven
    driver.tick()
    assert client.requests == []
    client.ready = True
    driver.tick()
    assert asked(client) == [CONFIGURE]


def test_a_request_without_an_answer_is_sent_again_after_the_resend_time(configuring, clock):
    driver, client = configuring
    clock[0] += RESEND_S / 2
    driver.tick()
    assert len(client.requests) == 1
    clock[0] += RESEND_S
    driver.tick()
    assert len(client.requests) == 2
    assert client.removed == [client.requests[0][1]]


def test_a_configured_node_is_asked_to_activate_and_an_active_one_is_left_alone(configuring, clock):
    driver, client = configuring
    client.requests[0][1].answer(True)
    driver.tick()
    assert asked(client) == [CONFIGURE, ACTIVATE]
    client.requests[1][1].answer(True)
    clock[0] += 10 * RESEND_S
    driver.tick()
    assert len(client.requests) == 2


def test_the_state_is_read_from_diagnostics_when_the_answer_is_lost(configuring, clock):
    driver, client = configuring
    driver.feed_diagnostics(status("/car/quarter_car", "inactive"))
    driver.tick()
    assert asked(client)[-1] == ACTIVATE


def test_a_status_sent_before_a_transition_does_not_take_the_node_back(configuring, clock):
    driver, client = configuring
    client.requests[0][1].answer(True)
    driver.tick()
    driver.feed_diagnostics(status("/car/quarter_car", "unconfigured"))
    clock[0] += RESEND_S / 2
    driver.tick()
    assert asked(client) == [CONFIGURE, ACTIVATE]


def test_a_refused_configure_is_asked_again_after_the_resend_time(configuring, clock):
    driver, client = configuring
    client.requests[0][1].answer(False)  # still waiting for another node's keys
    driver.tick()
    assert len(client.requests) == 1
    clock[0] += RESEND_S
    driver.tick()
    assert asked(client) == [CONFIGURE, CONFIGURE]


def test_composed_nodes_are_taken_through_configure_and_activate_directly():
    class Composed:
        def __init__(self, configurable):
            self.state = "unconfigured"
            self.configurable = configurable

        def lifecycle_state(self):
            return self.state

        def trigger_configure(self):
            if self.configurable:
                self.state = "inactive"

        def trigger_activate(self):
            self.state = "active"

    driver = LifecycleDriver()
    ready, waiting = Composed(True), Composed(False)
    driver.add_composed(ready)
    driver.add_composed(waiting)
    driver.tick()
    assert (ready.state, waiting.state) == ("active", "unconfigured")
    waiting.configurable = True
    driver.tick()
    assert waiting.state == "active"
