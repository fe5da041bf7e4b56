"""Ctrl-C or SIGTERM at any moment of any command: it ends within 2 s with status 130 and one
line, every node stopped, the bag complete.

The moments cover start-up (the console script's own imports, DDS discovery, the nodes
configuring and matching), stepping at 1 kHz (a signal sent once the bag holds steps, so it
lands while the graph steps whatever the machine's speed) and shutdown (held open by
``test/faults`` while it closes the bag). The runs cover both graph modes, lockstep and real
time, and a whole vehicle; the tools cover replay, evaluate, sweep and optimize. SIGINT and
SIGTERM alternate.
"""

import os
import signal
import subprocess
import sys
import time

import psutil
import pytest
from conftest import FAULTS, default_signal_dispositions
from mcap.reader import make_reader

pytestmark = [pytest.mark.graph, pytest.mark.slow]

CONSOLE = [sys.executable, "-m", "suspension_regen.console"]
STEPPING_BYTES = 200_000
"""A bag this large holds steps (start-up writes only a few kB of diagnostics)."""
LIMIT_S = 2.0


def processes_of(namespace):
    found = subprocess.run(["pgrep", "-f", f"__ns:={namespace}"], capture_output=True, check=False)
    return [int(pid) for pid in found.stdout.split() if int(pid) != os.getpid()]


def start(arguments, cwd, env=None):
    return subprocess.Popen(
        [*CONSOLE, *arguments],
        cwd=cwd,
        preexec_fn=default_signal_dispositions,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def wait_until(process, ready, timeout_s=120.0):
    deadline = time.monotonic() + timeout_s
    while not ready():
        assert process.poll() is None, f"ended before it was signalled: {process.stderr.read()}"
        assert time.monotonic() < deadline, "never reached the moment to signal"
        time.sleep(0.02)


def signal_and_check(process, how):
    """Signal ``process``: it must end within 2 s, with 130 and one closing line, and leave none
    of the processes it started running."""
    assert process.poll() is None, "ended before it was signalled"
    started = psutil.Process(process.pid).children(recursive=True)
    sent = time.monotonic()
    process.send_signal(how)
    try:
        _, err = process.communicate(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    took_s = time.monotonic() - sent
    assert process.returncode == 130, err
    assert took_s <= LIMIT_S, f"ended {took_s:.2f} s after the signal: {err}"
    assert "Traceback" not in err, err
    assert err.strip().splitlines()[-1].startswith("suspension-regen:"), err
    deadline = time.monotonic() + 1.0  # a helper (multiprocessing's tracker) sees its pipe close
    while (left := [child for child in started if running(child)]) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert left == [], f"processes it started still run: {[c.cmdline() for c in left]}"
    return err


def running(process):
    try:
        return process.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def assert_complete_bag(bag, steps_expected):
    assert (bag / "metadata.yaml").is_file()
    with open(bag / "bag_0.mcap", "rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    if steps_expected:
        assert summary.statistics is not None and summary.statistics.message_count > 1000


def bag_bytes(bag):
    return sum(f.stat().st_size for f in bag.glob("*.mcap")) if bag.is_dir() else 0


STARTUP = [
    (moment, mode, signal.SIGINT if index % 2 == 0 else signal.SIGTERM)
    for index, (moment, mode) in enumerate(
        [
            (0.15, ""),
            (0.3, ""),
            (0.7, ""),
            (1.2, ""),
            (2.0, ""),
            (3.0, ""),
            (0.3, "single"),
            (1.0, "single"),
            (1.8, "single"),
        ]
    )
]


@pytest.mark.parametrize(
    ("moment_s", "mode", "how"),
    STARTUP,
    ids=[f"{m:.2f}s-{mode or 'multi'}-{h.name}" for m, mode, h in STARTUP],
)
def test_a_signal_during_start_up_ends_the_run_within_2_s(tmp_path, moment_s, mode, how):
    namespace = f"/interrupt_{os.getpid()}_{int(moment_s * 100)}_{mode}"
    extra = [] if mode else ["--multi-process"]
    process = start(
        ["run", "--duration", "30", "--namespace", namespace, "--record", "bag", *extra], tmp_path
    )
    time.sleep(moment_s)
    signal_and_check(process, how)
    assert processes_of(namespace) == []
    if (tmp_path / "bag").exists():
        assert_complete_bag(tmp_path / "bag", steps_expected=False)


STEPPING = [
    ("multi", "lockstep", signal.SIGINT),
    ("multi", "realtime", signal.SIGTERM),
    ("single", "lockstep", signal.SIGTERM),
    ("single", "lockstep", signal.SIGINT),
    ("single", "realtime", signal.SIGINT),
    ("vehicle-single", "lockstep", signal.SIGTERM),
    ("vehicle-multi", "lockstep", signal.SIGINT),
]


@pytest.mark.parametrize(
    ("mode", "pace", "how"), STEPPING, ids=[f"{m}-{p}-{h.name}" for m, p, h in STEPPING]
)
def test_a_signal_while_stepping_ends_the_run_within_2_s(tmp_path, mode, pace, how):
    namespace = f"/stepping_{os.getpid()}_{mode.replace('-', '_')}_{pace}"
    arguments = ["run", "--duration", "120", "--record", "bag"]
    if mode.startswith("vehicle"):
        arguments.append("--vehicle")
    else:
        arguments += ["--namespace", namespace]
    if mode.endswith("multi"):
        arguments.append("--multi-process")
    if pace == "realtime":
        arguments.append("--realtime")
    process = start(arguments, tmp_path)
    bag = tmp_path / "bag"
    wait_until(process, lambda: bag_bytes(bag) > STEPPING_BYTES)
    time.sleep(0.3)
    signal_and_check(process, how)
    if not mode.startswith("vehicle"):
        assert processes_of(namespace) == []
    else:
        for corner in ("front_left", "front_right", "rear_left", "rear_right"):
            assert processes_of(f"/{corner}") == []
    assert_complete_bag(bag, steps_expected=True)


@pytest.mark.parametrize(
    ("mode", "how"), [("multi", signal.SIGTERM), ("single", signal.SIGINT)], ids=["multi", "single"]
)
def test_a_signal_while_the_run_shuts_down_still_ends_it_as_interrupted(tmp_path, mode, how):
    """The run has stepped to its end and is closing its bag when the signal lands: shutdown is
    not cut short (the bag is whole), and the command still reports the interrupt."""
    marker = tmp_path / "closing"
    namespace = f"/closing_{os.getpid()}_{mode}"
    extra = [] if mode == "single" else ["--multi-process"]
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(FAULTS), os.environ.get("PYTHONPATH", "")]),
        "SUSPENSION_REGEN_TEST_FAULT": "slow_shutdown",
        "SUSPENSION_REGEN_TEST_FAULT_MARKER": str(marker),
    }
    arguments = ["run", "--duration", "1", "--namespace", namespace, "--record", "bag", *extra]
    process = start(arguments, tmp_path, env=env)
    wait_until(process, marker.exists)
    signal_and_check(process, how)
    assert processes_of(namespace) == []
    assert_complete_bag(tmp_path / "bag", steps_expected=True)


@pytest.fixture(scope="module")
def long_recording(tmp_path_factory):
    """A 30 s drive's bag, for the tools."""
    where = tmp_path_factory.mktemp("recorded")
    subprocess.run(
        [*CONSOLE, "run", "--duration", "30", "--single-process", "--record", "bag"],
        cwd=where,
        check=True,
        capture_output=True,
        timeout=300,
    )
    return where / "bag"


def test_a_signal_ends_replay_within_2_s(long_recording, tmp_path):
    process = start(["replay", str(long_recording)], tmp_path)
    time.sleep(4.0)
    signal_and_check(process, signal.SIGINT)


def test_a_signal_ends_evaluate_within_2_s(long_recording, tmp_path):
    process = start(["evaluate", str(long_recording), "--plots", "plots"], tmp_path)
    time.sleep(1.5)
    signal_and_check(process, signal.SIGTERM)
    assert not (tmp_path / "plots").exists()


STUDY_SPECS = {
    "sweep": "set:\n  sim.duration_s: 30.0\ngrid:\n  road_profile.speed_kmh: [20.0, 40.0, 60.0]\n"
    "seeds: 4\nroot_seed: 0\n",
    "optimize": "set:\n  sim.duration_s: 30.0\ndesign:\n"
    "  linkage_generator.gear_ratio: [5.0, 40.0]\n"
    "seeds: 1\ntrials: 40\npopulation: 8\nroot_seed: 0\n",
}


@pytest.mark.parametrize(
    ("command", "how"), [("sweep", signal.SIGINT), ("optimize", signal.SIGTERM)]
)
def test_a_signal_ends_a_study_within_2_s(tmp_path, command, how):
    spec = tmp_path / "spec.yaml"
    spec.write_text(STUDY_SPECS[command])
    out = tmp_path / "out"
    process = start([command, str(spec), "--out", str(out), "--workers", "1"], tmp_path)
    wait_until(process, out.is_dir)
    time.sleep(2.0)
    signal_and_check(process, how)
