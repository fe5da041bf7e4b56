"""Design studies over many drives: sweeps and Monte Carlo (``sweep``) on Dask, each task one
``simulate`` of one fully resolved config.
"""

__all__ = ["results", "spec", "sweep"]
