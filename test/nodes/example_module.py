"""The example controller (``examples/skyhook_controller.py``) as a module, for the outside nodes
the tests start (``breaking_controller.py``, ``replaying_road.py``): its node, QoS and ``main``."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "skyhook_controller.py"
_spec = importlib.util.spec_from_file_location("skyhook_controller", EXAMPLE)
assert _spec is not None and _spec.loader is not None
example: Any = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(example)
