"""The whole parameter schema: each block's section (``config.sections``) in the order the
manual and params files show them, and the keys a running node takes live.
"""

from __future__ import annotations

from suspension_regen.config.parameter import ParameterSpec
from suspension_regen.config.sections import (
    active_controller,
    linkage_generator,
    quarter_car,
    rectifier_supercap,
    road_profile,
    sim,
)

SECTIONS: dict[str, tuple[ParameterSpec, ...]] = {
    "sim": sim.SECTION,
    "road_profile": road_profile.SECTION,
    "quarter_car": quarter_car.SECTION,
    "linkage_generator": linkage_generator.SECTION,
    "rectifier_supercap": rectifier_supercap.SECTION,
    "active_controller": active_controller.SECTION,
}
"""Each block's section (and the shared ``sim`` keys), by the prefix of its keys."""
SCHEMA: tuple[ParameterSpec, ...] = tuple(spec for section in SECTIONS.values() for spec in section)
SPECS: dict[str, ParameterSpec] = {spec.key: spec for spec in SCHEMA}
LIVE_KEYS = frozenset(
    {
        "road_profile.grade",
        "road_profile.speed_kmh",
        "rectifier_supercap.load_resistance_ohm",
        *(spec.key for spec in SCHEMA if spec.key.startswith("active_controller.")),
    }
)
"""Keys a running node takes on a live parameter change (the rest are read once, at the start):
the road's grade and speed, the bus's load, and every key of the controller."""
