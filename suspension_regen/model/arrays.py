"""Plain numeric state, as the compiled block kernels work on it.

Each block keeps its state and its ledger in one float64 array that its compiled step updates in
place; its Python wrapper reads named slots of that array through :class:`Slot`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
"""A plain float64 array: the state a compiled kernel works on."""


class Slot:
    """One named slot of an owner's array (the attribute ``array_name``), read and written as a
    float."""

    def __init__(self, index: int, array_name: str = "state") -> None:
        self.index = index
        self.array_name = array_name

    def __get__(self, owner: Any, owner_type: type | None = None) -> float:
        return float(getattr(owner, self.array_name)[self.index])

    def __set__(self, owner: Any, value: float) -> None:
        getattr(owner, self.array_name)[self.index] = value
