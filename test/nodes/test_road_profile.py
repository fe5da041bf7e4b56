"""The road's node: the block's samples at every instant ``t_0 .. t_N`` with the clock, running
``lead_steps`` ahead of the bus and no further, waiting for ``~/start`` without ``autostart``;
and the late steps' latency quantiles in flat memory."""

import pytest
from node_harness import Composed

from suspension_regen.blocks import build_road, step_count
from suspension_regen.config import resolve
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.nodes.road_profile import LatencyHistogram, RoadProfileNode

BUS = ifc.StorageBus(45.0, 0.1, 45.0)


@pytest.fixture
def config():
    return resolve(None, ["road_profile.grade=C"], 0.03)


def test_the_road_runs_lead_steps_ahead_of_the_bus_and_gives_the_blocks_samples(config):
    road = Composed(RoadProfileNode, config, (ifc.ROAD_PROFILE, ifc.CLOCK), lead_steps=4)
    try:
        profile = road.heard[ifc.ROAD_PROFILE.name]
        assert sorted(profile) == [0, 1, 2, 3]
        steps = step_count(config)
        for step in range(steps):
            road.give(ifc.STORAGE_BUS, step, BUS)
            assert max(profile) == min(step + 4, steps)
        block = build_road(config)
        for step in range(steps + 1):
            sample = block.step()
            assert profile[step] == (sample.distance_m, sample.height_m), step
        assert sorted(road.heard[ifc.CLOCK.name]) == list(range(steps + 1))
    finally:
        road.close()


def test_without_autostart_nothing_steps_until_start(config):
    from std_srvs.srv import Trigger

    road = Composed(RoadProfileNode, config, (ifc.ROAD_PROFILE,), autostart=False, lead_steps=2)
    try:
        assert road.heard[ifc.ROAD_PROFILE.name] == {}
        response = road.node._on_start(Trigger.Request(), Trigger.Response())
        assert response.success
        assert sorted(road.heard[ifc.ROAD_PROFILE.name]) == [0, 1]
    finally:
        road.close()


def test_latency_quantiles_are_bin_edges_above_the_on_time_steps():
    histogram = LatencyHistogram()
    for _ in range(90):
        histogram.add(0.0)
    for latency in (1e-4, 2e-4, 5e-3, 0.02, 0.02, 0.05, 0.1, 0.2, 0.3, 1.0):
        histogram.add(latency)
    assert histogram.quantile_s(0.9) == 0.0
    assert 5e-3 <= histogram.quantile_s(0.93) <= 5e-3 * LatencyHistogram.RATIO
    assert 1.0 <= histogram.quantile_s(1.0) <= 1.0 * LatencyHistogram.RATIO
