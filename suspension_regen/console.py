"""The ``suspension-regen`` console script: signal handlers first, then the command line.

Importing the command line loads numpy, numba's caches and rclpy, which takes a few tenths of a
second. A Ctrl-C or SIGTERM in that time would otherwise print a traceback and kill the
process by the signal; with the handlers installed before any of that, it ends the command
like one at any later moment: one line on stderr and status 130.
"""

from __future__ import annotations

import os
import sys

from suspension_regen.interrupts import EXIT_INTERRUPTED, SIGNALLED, interrupt_signals


def console_main() -> None:
    """Entry point of ``suspension-regen``: the status of :func:`suspension_regen.cli.main`."""
    interrupt_signals()
    try:
        from suspension_regen.cli import console_main as command_line
    except (KeyboardInterrupt, ImportError):
        if not SIGNALLED.is_set():
            raise
        print("suspension-regen: interrupted", file=sys.stderr, flush=True)
        os._exit(EXIT_INTERRUPTED)
    command_line()


if __name__ == "__main__":
    console_main()
