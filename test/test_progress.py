"""The progress bar: on a terminal it shows simulated time and speed; elsewhere nothing at all."""

import io
import subprocess
import sys

from suspension_regen.progress import Progress


def test_no_bar_when_stderr_is_not_a_terminal():
    done = subprocess.run(
        [sys.executable, "-m", "suspension_regen.cli", "simulate", "--duration", "3"],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0
    assert done.stderr == ""


def test_the_bar_follows_whether_stderr_is_a_terminal(monkeypatch):
    class Stream(io.StringIO):
        def __init__(self, terminal):
            super().__init__()
            self.terminal = terminal

        def isatty(self):
            return self.terminal

    for terminal in (False, True):
        stream = Stream(terminal)
        monkeypatch.setattr(sys, "stderr", stream)
        progress = Progress(10.0, "simulate")
        progress.advance(4.0)
        progress.close()
        assert progress.enabled is terminal
        assert ("4.0/10.0 sim s" in stream.getvalue()) is terminal
        assert ("x real time" in stream.getvalue()) is terminal


def test_late_steps_are_shown_in_real_time(capsys):
    progress = Progress(10.0, "run", enabled=True)
    progress._refreshed = -1.0
    progress.update(2.5, late_steps=7)
    progress.close()
    shown = capsys.readouterr().err
    assert "7 late steps" in shown and "2.5/10.0 sim s" in shown
