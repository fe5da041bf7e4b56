"""Design studies over many drives: sweeps and Monte Carlo (``sweep``) and optimisation
(``optimize``) on Dask, each task one ``simulate`` of one fully resolved config, or one
``simulate --vehicle`` of a whole car (``vehicles``); and the reading of an optimize study that
answers the hybrid question (``hybrid``).
"""

__all__ = ["hybrid", "optimize", "results", "spec", "sweep", "vehicles"]
