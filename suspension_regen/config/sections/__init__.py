"""The schema's sections, one module per owning block, each holding its keys and defaults."""

__all__ = [
    "active_controller",
    "linkage_generator",
    "quarter_car",
    "rectifier_supercap",
    "road_profile",
    "sim",
]
