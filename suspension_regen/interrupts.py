"""Ctrl-C and SIGTERM: both interrupt a command the same way, whatever this process inherited.

A background job of a shell starts with SIGINT ignored, and Python then installs no handler of
its own; these handlers are installed explicitly. The exception a handler raises is lost when
the signal lands in code that swallows exceptions (a fork's at-fork hooks, a finaliser), so it
also sets ``SIGNALLED``, which long loops check; Python's report of that lost exception ("Exception
ignored in ...", with a traceback) is not printed, and the interrupt is delivered again, where it
can end the command.
"""

from __future__ import annotations

import _thread
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager
from typing import Any

__all__ = [
    "EXIT_INTERRUPTED",
    "SIGNALLED",
    "interrupt_signals",
    "interruptible",
    "note_signals",
    "noted_only",
]

EXIT_INTERRUPTED = 130
"""The exit status of a command that a signal interrupted (the shell's 128 + SIGINT)."""

SIGNALLED = threading.Event()
SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _interrupt(_signal: int, _frame: Any) -> None:
    SIGNALLED.set()
    raise KeyboardInterrupt


_REPORT_UNRAISABLE = sys.unraisablehook


def _unraisable(report: Any) -> None:
    """Drop the report of a ``KeyboardInterrupt`` lost where exceptions cannot travel, and
    deliver the interrupt again a moment later, in the main thread's own code, so the command
    still ends at once (not only where a loop checks ``SIGNALLED``); report everything else."""
    if isinstance(report.exc_value, KeyboardInterrupt) and SIGNALLED.is_set():
        if signal.getsignal(signal.SIGINT) is _interrupt:
            again = threading.Timer(0.01, _thread.interrupt_main, args=(signal.SIGINT,))
            again.daemon = True
            again.start()
        return
    _REPORT_UNRAISABLE(report)


def _install_unraisable_hook() -> None:
    if sys.unraisablehook is not _unraisable:
        sys.unraisablehook = _unraisable


@contextmanager
def _handled_by(handler: Any) -> Iterator[None]:
    """``handler`` for SIGINT and SIGTERM inside the block; the handlers before it after."""
    previous = {number: signal.signal(number, handler) for number in SIGNALS}
    try:
        yield
    finally:
        for number, before in previous.items():
            signal.signal(number, before)


def interruptible() -> AbstractContextManager[None]:
    """SIGINT and SIGTERM raise ``KeyboardInterrupt`` (and set ``SIGNALLED``) inside the block;
    the handlers before it are restored after.
    """
    _install_unraisable_hook()
    return _handled_by(_interrupt)


def _note(_signal: int, _frame: Any) -> None:
    SIGNALLED.set()


def noted_only(wake: Callable[[], None] | None = None) -> AbstractContextManager[None]:
    """SIGINT and SIGTERM only set ``SIGNALLED`` inside the block, for a loop that checks it
    between slices of an executor's spin: an exception raised inside a callback the executor's
    C++ side runs cannot travel through it and ends the process (``std::terminate``). ``wake``,
    if given, is called as well, to end the slice under way at once."""
    if wake is None:
        return _handled_by(_note)

    def note_and_wake(_signal: int, _frame: Any) -> None:
        SIGNALLED.set()
        wake()

    return _handled_by(note_and_wake)


def note_signals() -> None:
    """From here on SIGINT and SIGTERM only set ``SIGNALLED``: for shutting down, which nothing
    may cut short, while a signal that lands meanwhile still ends the command as interrupted
    (an enclosing :func:`interruptible` block restores its handlers when it ends)."""
    for number in SIGNALS:
        signal.signal(number, _note)


def interrupt_signals() -> None:
    """From here on SIGINT and SIGTERM raise ``KeyboardInterrupt`` (and set ``SIGNALLED``), as
    inside :func:`interruptible`: for a console script, before its slow imports."""
    _install_unraisable_hook()
    for number in SIGNALS:
        signal.signal(number, _interrupt)
