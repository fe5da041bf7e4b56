"""A node's keys of other blocks: taken from the shared params file where it holds them, else
asked of the owning node's parameter service and checked against the schema."""

import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

from suspension_regen.config import SPECS
from suspension_regen.errors import ConfigError
from suspension_regen.nodes.remote_keys import RemoteKeys

WANTED = {"quarter_car": ("quarter_car.body_mass_kg", "quarter_car.wheel_mass_kg")}


@pytest.fixture
def context():
    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    context.try_shutdown()


def owner_and_asker(context, body_mass_kg):
    owner = rclpy.create_node("quarter_car", namespace="/remote_keys_test", context=context)
    owner.declare_parameter(SPECS["quarter_car.body_mass_kg"].name, body_mass_kg)
    owner.declare_parameter(SPECS["quarter_car.wheel_mass_kg"].name, 40.0)
    asker = rclpy.create_node("active_controller", namespace="/remote_keys_test", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(owner)
    executor.add_node(asker)
    return asker, executor


def fetched(remote, executor, seconds=10.0):
    deadline = time.monotonic() + seconds
    while not remote.complete() and time.monotonic() < deadline:
        remote.fetch()
        executor.spin_once(timeout_sec=0.05)
    return remote.complete()


def test_keys_the_shared_params_file_holds_need_no_service(context):
    node = rclpy.create_node("active_controller", namespace="/remote_keys_test", context=context)
    shared = {"quarter_car.body_mass_kg": 300.0, "quarter_car.wheel_mass_kg": 41.0}
    remote = RemoteKeys(node, WANTED, shared)
    assert not remote.complete()
    remote.fetch()
    assert remote.complete()
    assert remote.values() == shared
    node.destroy_node()


def test_keys_the_shared_file_lacks_are_asked_of_their_owner(context):
    asker, executor = owner_and_asker(context, 310.0)
    remote = RemoteKeys(asker, WANTED, {"quarter_car.body_mass_kg": 300.0})
    assert fetched(remote, executor)
    assert remote.values() == {"quarter_car.body_mass_kg": 310.0, "quarter_car.wheel_mass_kg": 40.0}
    executor.shutdown()


def test_an_owner_s_value_outside_the_schema_is_refused(context):
    asker, executor = owner_and_asker(context, -5.0)
    remote = RemoteKeys(asker, WANTED, {})
    with pytest.raises(ConfigError, match="body_mass_kg"):
        fetched(remote, executor)
    executor.shutdown()
