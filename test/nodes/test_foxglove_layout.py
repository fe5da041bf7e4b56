"""The shipped Foxglove layout: every message path in it names a graph topic and fields its
message type has (the Foxglove app itself is not available here to render it)."""

import json
import re
from pathlib import Path

from suspension_regen.nodes.interfaces import DIAGNOSTICS, STEP_TOPICS

LAYOUT = Path(__file__).resolve().parents[2] / "foxglove" / "suspension_layout.json"
NAMESPACE = "/suspension"


def topic_types():
    types = {}
    for topic in (*STEP_TOPICS, DIAGNOSTICS):
        name = topic.name if topic.name.startswith("/") else f"{NAMESPACE}/{topic.name}"
        types[name] = topic.type
    return types


def paths_of(layout):
    for panel, config in layout["configById"].items():
        kind = panel.split("!")[0]
        if kind == "Plot":
            yield from (path["value"] for path in config["paths"])
        elif kind == "Gauge":
            yield config["path"]
        elif kind == "DiagnosticSummary":
            yield config["topicToRender"]


def check(path, types):
    topic = max((t for t in types if path == t or path.startswith(f"{t}.")), key=len, default=None)
    assert topic is not None, f"{path}: no graph topic"
    value = types[topic]()
    for part in path[len(topic) :].split(".")[1:]:
        if part.startswith("@"):
            continue
        match = re.fullmatch(r"([a-z_]+)(?:\[(\d+)\])?", part)
        assert match is not None, f"{path}: {part!r} is not a field"
        field, index = match.groups()
        assert field in value.get_fields_and_field_types(), f"{path}: no field {field}"
        value = getattr(value, field)
        if index is not None:
            assert isinstance(value, (list, tuple)) or hasattr(value, "__len__"), path
            value = 0.0
    return topic


def test_every_path_of_the_layout_exists_in_the_graph():
    layout = json.loads(LAYOUT.read_text())
    types = topic_types()
    used = {check(path, types) for path in paths_of(layout)}
    assert used >= {
        f"{NAMESPACE}/quarter_car/body_imu",
        f"{NAMESPACE}/quarter_car/state",
        f"{NAMESPACE}/linkage/force",
        f"{NAMESPACE}/controller/force_command",
        f"{NAMESPACE}/storage/state",
        f"{NAMESPACE}/energy/power",
        "/diagnostics",
    }
    assert set(layout) >= {"configById", "layout"}
    panels = set(layout["configById"])

    def leaves(node):
        return {node} if isinstance(node, str) else leaves(node["first"]) | leaves(node["second"])

    assert leaves(layout["layout"]) == panels


def test_the_check_refuses_a_path_the_graph_does_not_have():
    import pytest

    types = topic_types()
    for wrong in (
        "/suspension/storage/state.voltag",
        "/suspension/storage/stat.voltage",
        "/other/linkage/force.wrench.force.z",
    ):
        with pytest.raises(AssertionError):
            check(wrong, types)
