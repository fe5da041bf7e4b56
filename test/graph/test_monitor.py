"""The run monitor's memory does not grow with the run: it keeps sums, not messages."""

import tracemalloc

from suspension_regen.config import resolve
from suspension_regen.graph.monitor import RunMonitor
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.nodes import interfaces as ifc


def fed_monitor(steps):
    """A monitor (as evaluate uses it, no ROS) fed the step messages of ``steps`` steps."""
    config = resolve(None, duration_s=steps / 1000.0)
    monitor = RunMonitor(None, config, "/suspension")
    masses = monitor.values.masses
    for step in range(steps + 1):
        time_ns = ifc.time_ns_of(step, 1000.0)
        monitor.feed_bytes(ifc.ROAD_PROFILE.name, ifc.road_profile(time_ns, 0.011 * step, 1e-3))
        if step == steps:
            break
        state = QuarterCarState(0.1, 0.2, 0.0, 0.0, 0.5, -0.5, 0.01, -0.002, 30.0)
        monitor.feed_bytes(
            ifc.PLANT_STATE.name,
            ifc.plant_message(time_ns, ifc.plant_joints(state, 0.0, *masses, 5.0)),
        )
        monitor.feed_bytes(ifc.FORCE_COMMAND.name, ifc.force_command(time_ns, 10.0))
        monitor.feed_bytes(
            ifc.ENERGY_POWER.name, ifc.energy_power(time_ns, ifc.EnergyPower(1, 0, 1))
        )
    return monitor


def peak_bytes(steps):
    tracemalloc.start()
    try:
        monitor = fed_monitor(steps)
        monitor.values.flush_all()
        return tracemalloc.get_traced_memory()[1], monitor
    finally:
        tracemalloc.stop()


def test_memory_stays_flat_when_the_run_is_ten_times_longer():
    short, _ = peak_bytes(3_000)
    long, monitor = peak_bytes(30_000)
    assert monitor.counts[ifc.PLANT_STATE.name] == 30_000
    assert monitor.values.accumulator.steps == 30_000
    assert monitor.values.columns == {}
    assert long - short < 300_000, (short, long)
