"""A progress bar on stderr for long commands: simulated time, real-time factor, late steps.

It shows only where stderr is a terminal, so scripts, pipes and tests see the output they always
did. tqdm draws it.
"""

from __future__ import annotations

import shutil
import sys
import time
from types import TracebackType
from typing import Any

__all__ = ["Progress"]

REFRESH_S = 0.25


class Progress:
    """Simulated seconds done out of ``total_s``; a no-op unless stderr is a terminal."""

    def __init__(self, total_s: float, label: str, enabled: bool | None = None) -> None:
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self._bar: Any = None
        self._done_s = 0.0
        self._began = time.monotonic()
        self._refreshed = 0.0
        if self.enabled:
            from tqdm import tqdm

            self._bar = tqdm(
                total=round(total_s, 3),
                desc=label,
                unit="sim s",
                file=sys.stderr,
                ncols=shutil.get_terminal_size((100, 20)).columns,
                leave=False,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} sim s {postfix}",
            )

    def advance(self, simulated_s: float) -> None:
        """Count ``simulated_s`` more seconds done (the bar redraws at most every ``REFRESH_S``)."""
        self.update(self._done_s + simulated_s)

    def update(self, simulated_s: float, late_steps: int | None = None) -> None:
        """Move the bar to ``simulated_s`` done in all (redrawn at most every ``REFRESH_S``)."""
        self._done_s = simulated_s
        if self._bar is None:
            return
        now = time.monotonic()
        if now - self._refreshed < REFRESH_S:
            return
        self._refreshed = now
        wall_s = max(now - self._began, 1e-9)
        postfix = f"{simulated_s / wall_s:.2f}x real time"
        if late_steps is not None:
            postfix += f", {late_steps} late steps"
        self._bar.set_postfix_str(postfix, refresh=False)
        self._bar.n = round(simulated_s, 3)
        self._bar.refresh()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()
