"""Ctrl-C or SIGTERM at any moment of a run: it ends within 2 s with status 130, every node
stopped, the bag complete.

The moments cover start-up (imports, DDS discovery, the nodes configuring and matching) in
steps of 0.15 s, then stepping; the signals alternate between SIGINT and SIGTERM.
"""

import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import default_signal_dispositions
from mcap.reader import make_reader

pytestmark = [pytest.mark.graph, pytest.mark.slow]

MOMENTS_S = [0.3 + 0.15 * index for index in range(16)] + [3.5, 5.0, 6.5, 8.0]
CASES = [
    (moment, signal.SIGINT if index % 2 == 0 else signal.SIGTERM)
    for index, moment in enumerate(MOMENTS_S)
]


def processes_of(namespace):
    found = subprocess.run(["pgrep", "-f", f"__ns:={namespace}"], capture_output=True, check=False)
    return [int(pid) for pid in found.stdout.split() if int(pid) != os.getpid()]


@pytest.mark.parametrize(("moment_s", "how"), CASES, ids=[f"{m:.2f}s-{h.name}" for m, h in CASES])
def test_a_signal_at_any_moment_ends_the_run_within_2_s(tmp_path, moment_s, how):
    namespace = f"/interrupt_{os.getpid()}_{int(moment_s * 100)}"
    command = [sys.executable, "-m", "suspension_regen.cli", "run", "--duration", "10"]
    process = subprocess.Popen(
        [*command, "--namespace", namespace, "--record", "bag"],
        cwd=tmp_path,
        preexec_fn=default_signal_dispositions,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(moment_s)
    assert process.poll() is None, "the run ended before it was signalled"
    sent = time.monotonic()
    process.send_signal(how)
    _, err = process.communicate(timeout=30)
    took_s = time.monotonic() - sent
    assert process.returncode == 130, err
    assert took_s <= 2.0, f"ended {took_s:.2f} s after the signal"
    assert err.strip().splitlines()[-1].startswith("suspension-regen:"), err
    assert processes_of(namespace) == []
    bag = tmp_path / "bag"
    if bag.exists():
        assert (bag / "metadata.yaml").is_file()
        with open(bag / "bag_0.mcap", "rb") as handle:
            assert make_reader(handle).get_summary() is not None
