"""What the energy chain's compiled kernels cost a process (issue 12): the first-ever compile (a
fresh cache), the warm start of a compiled block (its kernels loaded from the cache), and the
same process without the energy chain as the baseline, each in a fresh process and measured
inside it.

    .venv/bin/python bench/bench_compile.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

PROBE = """
import sys, time
began = time.perf_counter()
from suspension_regen.blocks import build_harvester, warm_up_harvester
from suspension_regen.config import resolve
config = resolve(None, [], 1.0)
ready = time.perf_counter()
if sys.argv[1] == "chain":
    warm_up_harvester(config)
    build_harvester(config).step(0.0, 0.05, 0.0, 40.0, 0.05)
print(ready - began, time.perf_counter() - ready)
"""


def measure(what: str, cache: str) -> tuple[float, float]:
    done = subprocess.run(
        [sys.executable, "-c", PROBE, what],
        check=True,
        capture_output=True,
        text=True,
        env={**os.environ, "NUMBA_CACHE_DIR": cache},
    )
    imports, chain = done.stdout.split()
    return float(imports), float(chain)


def main() -> int:
    with tempfile.TemporaryDirectory() as cache:
        base_imports, _ = measure("none", cache)
        _, compile_s = measure("chain", cache)
        warm = [measure("chain", cache)[1] for _ in range(3)]
    print(f"imports and config, no energy chain: {base_imports:.3f} s")
    print(f"energy chain, fresh cache (first-ever compile): {compile_s:.2f} s")
    print(
        f"energy chain, warm cache (load and first step): {min(warm):.3f} s"
        f" (target at most 0.5 s; {min(warm) / 0.5:.2f} of it)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
