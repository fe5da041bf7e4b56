"""Where users install: a wheel in a read-only site-packages runs (numba's kernels cached under
the user's home instead), and several processes compiling the kernels at once into one fresh
cache all run and agree.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
RUN = (
    "import json, sys, suspension_regen; print(suspension_regen.__file__, file=sys.stderr);"
    " from suspension_regen.blocks import build_road, warm_up;"
    " from suspension_regen.config import resolve;"
    " config = resolve(None, ['road_profile.grade=C'], 0.2); warm_up(config, 'road_profile');"
    " print(json.dumps({'height_m': build_road(config).step().height_m}))"
)
"""The installed package's road compiled (its kernel is the quickest to compile) and stepped,
in a fresh process: enough to show where numba puts the cache of a read-only install."""
HARVEST = (
    "from suspension_regen.blocks import build_linkage_generator, warm_up;"
    " from suspension_regen.config import resolve;"
    " config = resolve(None, ['active_controller.mode=regen'], 0.2);"
    " warm_up(config, 'linkage_generator');"
    " print(build_linkage_generator(config).step(0.001, 0.2, 1.0, 40.0, 0.05))"
)
"""A harvester's first step in a fresh process: it compiles (or loads) the linkage-generator's
kernels, the block with most of them but the plant, and prints the step."""

pytestmark = pytest.mark.slow


def cache_files(folder):
    return sorted(path.relative_to(folder) for path in folder.rglob("*.nbi"))


def test_a_wheel_in_a_read_only_site_packages_runs_and_caches_under_home(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(wheels), str(ROOT)],
        check=True,
        capture_output=True,
    )
    site = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(site)]
        + [str(path) for path in wheels.glob("*.whl")],
        check=True,
        capture_output=True,
    )
    home = tmp_path / "home"
    home.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(HOME=str(home), PYTHONPATH=str(site))
    env.pop("XDG_CACHE_HOME", None)
    command = [sys.executable, "-c", RUN]
    if os.geteuid() == 0:  # root writes through permissions: mount the install read-only
        if shutil.which("unshare") is None:
            pytest.skip("needs unshare to mount the install read-only as root")
        mount = f'mount --bind {site} {site} && mount -o remount,ro,bind {site} && exec "$@"'
        command = ["unshare", "-m", "sh", "-c", mount, "sh", *command]
    else:
        subprocess.run(["chmod", "-R", "a-w", str(site)], check=True)
    done = subprocess.run(
        command, check=False, capture_output=True, text=True, env=env, timeout=600, cwd=tmp_path
    )
    if os.geteuid() != 0:
        subprocess.run(["chmod", "-R", "u+w", str(site)], check=True)
    assert done.returncode == 0, done.stderr
    assert done.stderr.startswith(str(site)), done.stderr
    assert abs(json.loads(done.stdout)["height_m"]) < 1.0
    assert cache_files(site) == []
    assert cache_files(home / ".cache" / "numba")


def test_processes_starting_together_share_a_fresh_cache(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    command = [sys.executable, "-c", HARVEST]
    started = [
        subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
        )
        for _ in range(4)
    ]
    outputs = [process.communicate(timeout=600) for process in started]
    assert all(process.returncode == 0 for process in started), [err for _, err in outputs]
    assert len({out for out, _ in outputs}) == 1
    again = subprocess.run(
        command, check=False, capture_output=True, text=True, env=env, timeout=600
    )
    assert again.returncode == 0 and again.stdout == outputs[0][0]
    assert cache_files(tmp_path / "cache")
