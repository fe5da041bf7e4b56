"""Physics of the energy-fed suspension: plain numpy/scipy/numba, no ROS.

One module per block, each with a small step interface; the offline runner and the
nodes share them. Modules are imported on use (``from suspension_regen.model import
road``), so a node process loads only the blocks it runs.
"""

__all__ = [
    "arrays",
    "chain",
    "comfort",
    "compiled",
    "controller",
    "energy",
    "full_car",
    "full_car_chain",
    "generator",
    "inverter",
    "iso8608",
    "kinds",
    "linkage",
    "linkage_generator",
    "matrix_exponential",
    "quarter_car",
    "rectifier",
    "rectifier_supercap",
    "road",
    "theory",
    "two_track",
]
