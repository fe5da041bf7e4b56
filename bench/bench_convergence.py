"""Benchmark: does every physics metric converge as the step shrinks? (issue 29)

Each case is one ``simulate`` drive, run at the default rate times 1, 2, 4, 8 and 16; the table
prints every checked metric at each rate and its deviation at the default rate from its value at
8 times the rate (the validation suite's 2 % rule). A result that changes with ``sim.rate_hz`` is
a numerical artefact, not physics.

    .venv/bin/python bench/bench_convergence.py [--factors 1,2,4,8,16] [--cases "NAME;..."]
        [--set KEY=VALUE ...]   (every case with these keys too, e.g. a torque limiter)
        [--base-rate-hz HZ]     (the 1x rate, to judge another default; the config's otherwise)
"""

from __future__ import annotations

import argparse
import time

from suspension_regen.config import resolve
from suspension_regen.convergence import (
    CASES,
    METRICS,
    TOLERANCE,
    case_metrics,
    checked,
    deviation,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--factors", default="1,2,4,8,16", help="multiples of the default rate")
    parser.add_argument("--cases", default=";".join(CASES), help="cases to run, by name (;)")
    parser.add_argument("--set", action="append", default=[], help="KEY=VALUE for every case")
    parser.add_argument(
        "--base-rate-hz", type=float, default=None, help="the 1x rate (default: the config's)"
    )
    args = parser.parse_args()
    factors = [float(f) for f in args.factors.split(",")]
    base_rate = args.base_rate_hz or float(resolve(None, [], 1.0)["sim.rate_hz"])
    worst: list[tuple[float, str, str]] = []
    for name in args.cases.split(";"):
        _, duration_s = CASES[name]
        began = time.perf_counter()
        rows = {factor: case_metrics(name, base_rate * factor, *args.set) for factor in factors}
        print(f"\n{name} ({duration_s:g} s; {time.perf_counter() - began:.0f} s to run)")
        header = "".join(f"{f'{f:g}x':>12}" for f in factors)
        print(f"  {'metric':34}{header}  1x vs 8x")
        for metric in METRICS:
            values = [rows[factor].get(metric) for factor in factors]
            if values[0] is None:
                continue
            cells = "".join(f"{float(v or 0.0):12.5g}" for v in values)
            verdict = ""
            if 1.0 in rows and 8.0 in rows:
                verdict = "-"
                if checked(rows[8.0], metric):
                    off = deviation(float(rows[1.0][metric]), float(rows[8.0][metric]))
                    verdict = f"{100 * off:6.2f} %{'' if off <= TOLERANCE else ' !'}"
                    worst.append((off, name, metric))
            print(f"  {metric:34}{cells}  {verdict}")
    if worst:
        off, name, metric = max(worst)
        failing = sum(1 for value, _, _ in worst if value > TOLERANCE)
        print(
            f"\nworst 1x-vs-8x deviation {100 * off:.2f} % ({name}: {metric}); {failing} of"
            f" {len(worst)} checked figures beyond {100 * TOLERANCE:g} %"
        )


if __name__ == "__main__":
    main()
