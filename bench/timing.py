"""Shared timing helper of the benchmarks."""

from __future__ import annotations

import time
from typing import Callable, TypeVar

Result = TypeVar("Result")


def best_of(repeat: int, job: Callable[[], Result]) -> tuple[float, Result]:
    """Smallest wall time of ``repeat`` runs of ``job``, and the last run's result."""
    best, result = float("inf"), None
    for _ in range(max(1, repeat)):
        start = time.perf_counter()
        result = job()
        best = min(best, time.perf_counter() - start)
    return best, result
