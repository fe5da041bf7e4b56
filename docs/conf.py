"""Sphinx configuration of the suspension_regen manual (Markdown pages through myst-parser, as
rosdoc2 builds a package's documentation). The reference pages are generated here, from the
code, at every build: ``configuration.md`` from the config schema, ``topics.md`` from the
graph's topic definitions."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from suspension_regen import __version__  # noqa: E402
from suspension_regen.reference import write_pages  # noqa: E402

project = "suspension_regen"
author = "the suspension_regen developers"
copyright = "2026, the suspension_regen developers"
version = release = __version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
]
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3
source_suffix = {".md": "markdown"}
exclude_patterns = ["_build", "figures/*.json", "README.md"]
html_theme = "alabaster"
html_static_path: list[str] = []
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_google_docstring = True
napoleon_numpy_docstring = False
suppress_warnings = ["myst.header"]


def _write_generated(_app: object) -> None:
    write_pages(HERE)


def setup(app: object) -> None:
    app.connect("builder-inited", _write_generated)  # type: ignore[attr-defined]
