"""Ctrl-C and SIGTERM: both interrupt a command the same way, whatever this process inherited.

A background job of a shell starts with SIGINT ignored, and Python then installs no handler of
its own; these handlers are installed explicitly. The exception a handler raises is lost when
the signal lands in code that swallows exceptions (a fork's at-fork hooks, a finaliser), so it
also sets ``SIGNALLED``, which long loops check.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["SIGNALLED", "interruptible", "noted_only"]

SIGNALLED = threading.Event()
SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _interrupt(_signal: int, _frame: Any) -> None:
    SIGNALLED.set()
    raise KeyboardInterrupt


@contextmanager
def interruptible() -> Iterator[None]:
    """SIGINT and SIGTERM raise ``KeyboardInterrupt`` (and set ``SIGNALLED``) inside the block;
    the handlers before it are restored after.
    """
    previous = {number: signal.signal(number, _interrupt) for number in SIGNALS}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def _note(_signal: int, _frame: Any) -> None:
    SIGNALLED.set()


@contextmanager
def noted_only() -> Iterator[None]:
    """SIGINT and SIGTERM only set ``SIGNALLED`` inside the block, for a loop that checks it
    between slices of an executor's spin: an exception raised inside a callback the executor's
    C++ side runs cannot travel through it and ends the process (``std::terminate``)."""
    previous = {number: signal.signal(number, _note) for number in SIGNALS}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
