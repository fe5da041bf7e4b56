"""The reference pages the code generates (configuration, topics, the stepping contract): the
committed ones are what the code generates now, and they list every key the command line takes
and every topic of the graph, nothing else."""

import re
from pathlib import Path

import pytest

from suspension_regen.config import SPECS, resolve
from suspension_regen.errors import ConfigError
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.reference import PAGES

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.mark.parametrize("name", list(PAGES))
def test_the_committed_reference_pages_are_what_the_code_generates(name):
    """`python -m suspension_regen.reference docs` rewrites them after a change of the schema or
    the topics."""
    assert (DOCS / name).read_text() == PAGES[name](), name


def test_the_configuration_reference_lists_every_key_the_cli_takes_and_nothing_else():
    listed = re.findall(
        r"^\| `([a-z_]+\.[a-z_0-9.]+)` \|", (DOCS / "configuration.md").read_text(), re.M
    )
    assert len(listed) == len(set(listed))
    assert set(listed) == set(SPECS)  # what --set and a params file accept (config.SPECS)
    with pytest.raises(ConfigError, match="unknown key"):
        resolve(None, ["quarter_car.not_a_key=1.0"])


def test_the_topic_table_lists_every_topic_of_the_graph():
    listed = set(re.findall(r"^\| `([a-z_/]+)` \|", (DOCS / "topics.md").read_text(), re.M))
    graph = {
        topic.name
        for topic in (*ifc.STEP_TOPICS, ifc.BODY_ACCEL, *ifc.PIPELINE_TOPICS, ifc.DIAGNOSTICS)
    }
    assert listed == graph | {ifc.TAKEN_TOPIC}
