"""The manual's generated pages match the code they are generated from, and the README stays a
short page."""

import re
from pathlib import Path

import pytest

from suspension_regen.config import SPECS, resolve
from suspension_regen.errors import ConfigError
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.reference import PAGES

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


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
    graph = {topic.name for topic in (*ifc.STEP_TOPICS, ifc.BODY_ACCEL, ifc.DIAGNOSTICS)}
    assert listed == graph | {ifc.TAKEN_TOPIC}


def test_the_readme_is_short_and_links_into_the_manual():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 250
    for page in re.findall(r"\]\((docs/[a-z_]+\.md)\)", readme):
        assert (ROOT / page).is_file(), page
