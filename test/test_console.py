"""The ``suspension-regen`` console script hands the command line its arguments and exits with
its status: help with 0, a missing command with 2 in one line."""

import subprocess
import sys

CONSOLE = [sys.executable, "-m", "suspension_regen.console"]


def console(*arguments):
    return subprocess.run(
        [*CONSOLE, *arguments], check=False, capture_output=True, text=True, timeout=120
    )


def test_help_lists_the_commands_and_exits_0():
    done = console("--help")
    assert done.returncode == 0
    for command in ("simulate", "run", "evaluate", "replay", "sweep", "optimize"):
        assert command in done.stdout


def test_a_missing_command_is_one_line_and_exit_2():
    done = console()
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
