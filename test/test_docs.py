"""The README stays a short page whose links into the manual hold (the manual's generated
reference pages: ``test_reference``)."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_is_short_and_links_into_the_manual():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 250
    for page in re.findall(r"\]\((docs/[a-z_]+\.md)\)", readme):
        assert (ROOT / page).is_file(), page
