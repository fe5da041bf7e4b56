"""Design studies over many drives: sweeps and Monte Carlo (``sweep``) and optimisation
(``optimize``) on Dask, each task one ``simulate`` of one fully resolved config.
"""

__all__ = ["optimize", "results", "spec", "sweep"]
