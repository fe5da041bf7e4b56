"""Each node's command line: its module from the node table, its params file and namespace, and
the road's start, pace and clock."""

import os
import subprocess
import sys
import time
from pathlib import Path

from suspension_regen.graph.processes import (
    node_arguments,
    node_command,
    process_age_s,
    vehicle_node_arguments,
)
from suspension_regen.nodes.interfaces import (
    HISTORY_DEPTH,
    MONITOR_WINDOW_STEPS,
    TAKEN_EVERY_STEPS,
)
from suspension_regen.nodes.registry import NODE_CLASSES, VEHICLE_NODE_MODULES, node_module


def test_a_block_node_runs_its_own_module_with_the_graphs_params_and_namespace_managed():
    command = node_command("quarter_car", Path("p.yaml"), "/car", realtime=False)
    assert command[:3] == [sys.executable, "-m", "suspension_regen.nodes.quarter_car"]
    assert command[3:] == [
        "--ros-args",
        "--params-file",
        "p.yaml",
        "-r",
        "__ns:=/car",
        "-p",
        "managed:=true",
    ]


def test_the_road_waits_for_its_start_and_is_told_its_pace_and_clock():
    arguments = node_arguments("road_profile", Path("p.yaml"), "/car", True, clock=False)
    assert arguments[5:] == [
        "-p",
        "autostart:=false",
        "-p",
        "realtime:=true",
        "-p",
        "publish_clock:=false",
    ]


def test_a_road_in_a_process_of_its_own_keeps_within_the_monitors_window():
    command = node_command("road_profile", Path("p.yaml"), "/car", realtime=False)
    assert command[-2:] == ["-p", f"monitor_window_steps:={MONITOR_WINDOW_STEPS}"]
    assert MONITOR_WINDOW_STEPS + TAKEN_EVERY_STEPS + 8 < HISTORY_DEPTH
    composed = node_arguments("road_profile", Path("p.yaml"), "/car", False)
    assert not any("monitor_window_steps" in argument for argument in composed)


def test_a_vehicle_node_runs_under_vehicle_with_its_description():
    base = ["--ros-args", "--params-file", "p.yaml", "-r", "__ns:=/vehicle"]
    assert vehicle_node_arguments(Path("p.yaml")) == base
    described = vehicle_node_arguments(Path("p.yaml"), Path("car.yaml"), managed=True)
    assert described == [*base, "-p", "managed:=true", "-p", "vehicle_file:=car.yaml"]


def test_every_module_in_the_node_table_exists():
    for name in [*NODE_CLASSES, *VEHICLE_NODE_MODULES]:
        module = node_module(name)
        path = Path(__file__).resolve().parents[2] / (module.replace(".", os.sep) + ".py")
        assert path.is_file(), module


def test_a_process_knows_its_age_from_the_kernel():
    child = subprocess.run(
        [
            sys.executable,
            "-c",
            "import time; time.sleep(0.3);"
            "from suspension_regen.graph.processes import process_age_s; print(process_age_s())",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert 0.3 <= float(child.stdout) < 30.0
    started = time.monotonic()
    assert 0.0 < process_age_s() < 1.0e6 and time.monotonic() >= started
