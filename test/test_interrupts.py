"""A signal that lands where an exception cannot travel (a finaliser, an at-fork hook) still
ends the command as interrupted, and Python prints no "Exception ignored" traceback for it;
every other lost exception is still reported."""

import subprocess
import sys
import textwrap

from conftest import default_signal_dispositions

SCRIPT = textwrap.dedent(
    """
    import os, signal, sys, time
    from suspension_regen.interrupts import SIGNALLED, interrupt_signals

    interrupt_signals()

    class SignalledInFinaliser:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):
                time.sleep(0.001)

    class FailsInFinaliser:
        def __del__(self):
            raise ValueError("a real fault in a finaliser")

    if sys.argv[1] == "signal":
        SignalledInFinaliser()
        print("signalled" if SIGNALLED.is_set() else "not signalled")
    elif sys.argv[1] == "loop":
        tick = -1
        try:
            SignalledInFinaliser()
            for tick in range(500):  # a long loop that never looks at SIGNALLED
                time.sleep(0.01)
            print("ran to the end")
        except KeyboardInterrupt:
            print(f"interrupted at tick {tick}")
    else:
        FailsInFinaliser()
        print("done")
    """
)


def run(case):
    return subprocess.run(
        [sys.executable, "-c", SCRIPT, case],
        capture_output=True,
        text=True,
        timeout=60,
        preexec_fn=default_signal_dispositions,
        check=False,
    )


def test_an_interrupt_lost_in_a_finaliser_is_noted_and_not_reported():
    done = run("signal")
    assert done.stdout.strip() == "signalled", done
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr, done.stderr


def test_an_interrupt_lost_in_a_finaliser_still_ends_a_loop_that_never_checks():
    done = run("loop")
    assert done.stdout.startswith("interrupted at tick"), done
    assert int(done.stdout.split()[-1]) < 50, done.stdout
    assert "Traceback" not in done.stderr, done.stderr


def test_any_other_exception_lost_in_a_finaliser_is_still_reported():
    done = run("fault")
    assert done.stdout.strip() == "done", done
    assert "Exception ignored" in done.stderr and "a real fault" in done.stderr, done.stderr
