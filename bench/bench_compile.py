"""What the compiled kernels cost a process (issue 12): for each node's block, the first-ever
compile (a fresh numba cache) and the warm start (its kernels loaded from the cache, and a first
step), and the same for ``simulate``'s compiled loop; beside them, the same process without any
kernel (imports and config) as the baseline. Each figure comes from a fresh process, measured
inside it.

    .venv/bin/python bench/bench_compile.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

BLOCKS = (
    "road_profile",
    "quarter_car",
    "active_controller",
    "linkage_generator",
    "rectifier_supercap",
)
TARGET_WARM_S = 0.5
PROBE = """
import sys, time
began = time.perf_counter()
from suspension_regen.blocks import warm_up
from suspension_regen.config import resolve
config = resolve(None, [], 0.01)
ready = time.perf_counter()
if sys.argv[1] == "simulate":
    from suspension_regen.simulation import simulate
    simulate(config)
elif sys.argv[1] != "none":
    warm_up(config, sys.argv[1])
print(ready - began, time.perf_counter() - ready)
"""


def measure(what: str, cache: str) -> tuple[float, float]:
    """Seconds to import and resolve the config, and then to load (or compile) ``what``."""
    done = subprocess.run(
        [sys.executable, "-c", PROBE, what],
        check=True,
        capture_output=True,
        text=True,
        env={**os.environ, "NUMBA_CACHE_DIR": cache},
    )
    imports, loaded = done.stdout.split()
    return float(imports), float(loaded)


def main() -> int:
    with tempfile.TemporaryDirectory() as cache:
        base_imports, _ = measure("none", cache)
        print(f"imports and config, no kernel (baseline): {base_imports:.3f} s")
        print(f"{'':20s} {'first-ever compile':>20s} {'warm start':>12s}")
        worst = 0.0
        for what in (*BLOCKS, "simulate"):
            _, compile_s = measure(what, cache)
            warm_s = min(measure(what, cache)[1] for _ in range(3))
            if what != "simulate":
                worst = max(worst, warm_s)
            print(f"{what:20s} {compile_s:18.2f} s {warm_s:10.3f} s")
    verdict = "meets" if worst <= TARGET_WARM_S else "MISSES"
    print(
        f"slowest warm start of a node's block: {worst:.3f} s, {verdict} the target of at most"
        f" {TARGET_WARM_S:g} s ({worst / TARGET_WARM_S:.2f} of it)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
