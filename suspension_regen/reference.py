"""The manual's generated reference pages: every configuration key from the schema
(``config.SCHEMA``) and every topic from the graph's topic definitions (``nodes.interfaces``).

They are committed under ``docs/`` (so they read on any Git host), the manual's build writes them
again (``docs/conf.py``), and a test fails when the committed pages differ from what the code
generates: a key or a topic is in the reference exactly when the CLI accepts it or the graph
carries it. ``python -m suspension_regen.reference docs`` rewrites them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from suspension_regen.config import GLOBAL_SECTION, LIVE_KEYS, SCHEMA


def _default(value: object) -> str:
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


def configuration_reference() -> str:
    """The configuration reference (Markdown): per owning node, every key with its type, unit,
    allowed values or range, default, whether it can change while a run goes on, and meaning."""
    lines = [
        "# Configuration reference",
        "",
        "Generated from the schema (`suspension_regen/config/sections/`) as the manual is built:",
        "every key `--set` and a params file accept, and nothing else. A key `NODE.name` is",
        "parameter `name` of node `NODE` (in a params file under `/**/NODE: ros__parameters:`);",
        "`sim.*` keys every node shares (under `/**:`). *Live* keys can be set on the running",
        "node (`ros2 param set`, or Foxglove's parameter panel); the others are read once, at the",
        "start.",
        "",
    ]
    nodes: dict[str, list[str]] = {}
    for spec in SCHEMA:
        kind = {float: "float", int: "integer", str: "string", bool: "boolean"}[spec.kind]
        row = (
            f"| `{spec.key}` | {kind}{' list' if spec.is_list else ''} | {spec.unit or '-'} |"
            f" {spec.allowed()} | `{_default(spec.default)}` |"
            f" {'yes' if spec.key in LIVE_KEYS else 'no'} | {spec.description} |"
        )
        owner = "every node (`/**`)" if spec.node == GLOBAL_SECTION else f"`{spec.node}`"
        nodes.setdefault(owner, []).append(row)
    for owner, rows in nodes.items():
        lines += [
            f"## {owner}",
            "",
            "| key | type | unit | allowed | default | live | meaning |",
            "|---|---|---|---|---|---|---|",
            *rows,
            "",
        ]
    return "\n".join(lines)


def topic_reference() -> str:
    """The topic table (Markdown): every topic of a corner's graph and of a vehicle, with its
    message type, publisher, readers in the graph, QoS and messages per run."""
    from suspension_regen.nodes import interfaces as ifc

    def qos(profile: Any) -> str:
        history = profile.history.name.lower()
        depth = profile.depth
        reliability = profile.reliability.name.lower()
        durability = profile.durability.name.lower()
        return f"{reliability}, {durability}, {history} {depth}"

    lines = [
        "# Topics",
        "",
        "Generated from the topic definitions in `suspension_regen/nodes/interfaces.py` when the",
        "manual is built. Names without a leading `/` are relative to the graph's namespace",
        "(`/suspension` by default; `/front_left` ... `/rear_right` in a vehicle). A run of N",
        "steps carries N messages per step topic, N + 1 per instant topic (`t_0 .. t_N`).",
        "",
        "| topic | type | fields | publisher | read in the graph by | QoS | messages |",
        "|---|---|---|---|---|---|---|",
    ]
    for topic in (*ifc.STEP_TOPICS, ifc.BODY_ACCEL, *ifc.PIPELINE_TOPICS):
        kind = f"{topic.type.__module__.split('.')[0]}/{topic.type.__name__}"
        readers = ", ".join(f"`{reader}`" for reader in topic.readers) or "-"
        if topic.pipelined_readers is not None:
            pipelined = ", ".join(f"`{reader}`" for reader in topic.pipelined_readers) or "none"
            readers += f" (pipelined: {pipelined})"
        count = "N + 1" if topic.per_instant else "N"
        lines.append(
            f"| `{topic.name}` | `{kind}` | {topic.fields} | `{topic.publisher}` | {readers} |"
            f" {qos(ifc.STEP_QOS)} | {count} |"
        )
    from suspension_regen.nodes.block_node import HEARTBEAT_S

    diagnostics = ifc.DIAGNOSTICS
    lines.append(
        f"| `{diagnostics.name}` | `diagnostic_msgs/DiagnosticArray` | {diagnostics.fields}"
        f" | every node | the run monitor | {qos(ifc.DIAGNOSTICS_QOS)} | per node: every 0.2 s"
        f" until it runs, on every change and fault, every {HEARTBEAT_S:g} s meanwhile |"
    )
    lines.append(
        f"| `{ifc.TAKEN_TOPIC}` | `std_msgs/UInt64` | `data`: the steps of every topic the"
        " launcher's run monitor has taken | the run monitor | `road_profile`, which stays"
        f" within `monitor_window_steps` ({ifc.MONITOR_WINDOW_STEPS} when the launcher starts"
        f" it in a process of its own) of it | {qos(ifc.TAKEN_QOS)} | every"
        f" {ifc.TAKEN_EVERY_STEPS} steps taken, in a run of one process per node |"
    )
    return "\n".join(lines) + "\n"


def contract_reference() -> str:
    """The stepping contract (Markdown) an outside node follows in place of a block (``run
    --external``): per block, what it reads and which stamp each input of step k carries, what
    it publishes and with which stamp, the QoS, and what it must do at the start and the end."""
    from suspension_regen.nodes import interfaces as ifc
    from suspension_regen.nodes.registry import block_node_classes

    def kind(topic: Any) -> str:
        return f"`{topic.type.__module__.split('.')[0]}/{topic.type.__name__}`"

    profile = ifc.STEP_QOS
    lines = [
        "# Your own node in the loop",
        "",
        "Generated from the node and topic definitions in `suspension_regen/nodes/` when the",
        "manual is built. `suspension-regen run --external NODE` starts the graph without block",
        "`NODE`; a node of your own takes its place by following the contract below. The",
        "graph waits `--external-timeout` seconds (30 by default) for publishers of that block's",
        "topics, then gives up with one line naming them. `examples/skyhook_controller.py` is",
        "such a node for `active_controller`: plain rclpy and standard messages.",
        "",
        "**The rules, for every block.**",
        "- Topic names are relative to the graph's namespace (`/suspension` by default). In a",
        "  vehicle (`run --vehicle`) name the corner, `--external front_left/active_controller`,",
        "  or every corner, `--external '*/active_controller'`: each corner's topics are under",
        "  its own namespace (`/front_left` ... `/rear_right`). A full car's plant and a shared",
        "  bus are one node for the whole car, and cannot be outside nodes.",
        f"- QoS: {profile.reliability.name.lower()}, {profile.durability.name.lower()}, keep the"
        f" last {profile.depth}, for what you read and what you publish. A node that starts"
        " late still gets the run's first steps.",
        "- Step k's messages are stamped `t_k = k / sim.rate_hz` exactly (integer nanoseconds:",
        "  `round(k * 1e9 / rate_hz)`). Stamp each output with the step it answers.",
        "- Lockstep: answer step k once you hold every input it needs; publish nothing before",
        "  your first input, and exactly one message per output topic per step, in step order.",
        "- The graph's run ends when every topic holds its messages; your node may stay. Its",
        "  messages are recorded like any node's; it reports nothing on `/diagnostics`.",
        "- A node that stops answering is named as a stalled node is; a slow one is waited for.",
        "- The graph checks what an outside node publishes. A type other than the table's, a",
        "  stamp that is not a step time or not the next step's, or a value that is not finite",
        "  ends the run with one line naming the topic, the step and what was wrong (exit 1);",
        "  the bag keeps every message before it.",
        "- Outside nodes step in the sequential exchange (`sim.exchange: sequential`, the",
        "  default): a pipelined run is refused with `--external`.",
        "",
    ]
    for node_class in block_node_classes():
        block = node_class.block
        lines += [f"## `{block}`", "", "| reads | type | at step k it uses the message stamped |"]
        lines.append("|---|---|---|")
        for item in node_class.inputs:
            lag = "t_k" if item.lag == 0 else f"t_(k-{item.lag})"
            if block == "road_profile":
                lag = "t_k, or up to `lead_steps` (8) steps earlier: the road may run ahead"
            start = f", from step {item.first_step} on" if item.first_step else ""
            lines.append(f"| `{item.topic.name}` | {kind(item.topic)} | {lag}{start} |")
        lines += ["", "| publishes | type | stamped | fields |", "|---|---|---|---|"]
        for topic in ifc.STEP_TOPICS:
            if topic.publisher != block:
                continue
            stamped = "t_0 .. t_N, one per instant" if topic.per_instant else "t_k, step k"
            lines.append(f"| `{topic.name}` | {kind(topic)} | {stamped} | {topic.fields} |")
        if block == "road_profile":
            lines += [
                "",
                "The road starts the run: an outside road offers the service `road_profile/start`",
                "(`std_srvs/Trigger`), which the graph calls once every node is ready, and",
                "publishes nothing before it. The graph's clock is then the outside road's.",
                "`test/nodes/replaying_road.py` is such a road: it replays a recording's road.",
            ]
        lines.append("")
    return "\n".join(lines)


PAGES = {
    "configuration.md": configuration_reference,
    "topics.md": topic_reference,
    "outside_nodes.md": contract_reference,
}
"""The manual's generated pages (under ``docs/``) and what writes each."""


def write_pages(directory: Path) -> list[Path]:
    """Write the generated pages into ``directory`` (the manual's ``docs/``); returns them."""
    written = []
    for name, render in PAGES.items():
        target = directory / name
        target.write_text(render())
        written.append(target)
    return written


if __name__ == "__main__":  # python -m suspension_regen.reference docs
    import sys

    for page in write_pages(Path(sys.argv[1] if len(sys.argv) > 1 else "docs")):
        print(page)


__all__ = [
    "PAGES",
    "configuration_reference",
    "contract_reference",
    "topic_reference",
    "write_pages",
]
