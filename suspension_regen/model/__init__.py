"""Physics of the energy-fed suspension: plain numpy/scipy/numba, no ROS.

One module per block, each with a small step interface; the offline runner and the
nodes share them. Modules are imported on use (``from suspension_regen.model import
road``), so a node process loads only the blocks it runs.
"""

__all__ = [
    "controller",
    "energy",
    "generator",
    "harvester",
    "inverter",
    "iso8608",
    "linkage",
    "quarter_car",
    "rectifier",
    "road",
    "storage",
    "theory",
]
