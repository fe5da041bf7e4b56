"""The energy audit on rough roads: the worst ``energy_balance_error`` over grades C to E, 20 to
80 km/h, every controller mode and clutch the config accepts, and a few seeds (issue 11).

    .venv/bin/python bench/audit_rough.py [--duration S] [--seeds N] [--workers N]

Each case is one ``simulate`` of the default config with the case's keys set; a case the config
refuses (a motoring mode needs a locked clutch) is skipped. Prints one line per case, sorted by
error, and the worst case with its end-stop and lift-off fractions; exit 1 if any case's error is
above 1 %.
"""

from __future__ import annotations

import argparse
import itertools
from concurrent.futures import ProcessPoolExecutor

from suspension_regen.config import resolve
from suspension_regen.errors import ConfigError
from suspension_regen.model.kinds import Clutch, ControllerMode
from suspension_regen.simulation import simulate

GRADES = ("C", "D", "E")
SPEEDS_KMH = (20.0, 50.0, 80.0)
LIMIT = 0.01


def run_case(case: tuple[str, float, str, str, int, float]) -> tuple[tuple, dict | None]:
    grade, speed, mode, clutch, seed, duration = case
    overrides = [
        f"road_profile.grade={grade}",
        f"road_profile.speed_kmh={speed}",
        f"active_controller.mode={mode}",
        f"linkage_generator.clutch={clutch}",
        f"road_profile.seed={seed}",
    ]
    try:
        metrics = simulate(resolve(None, overrides, duration)).metrics
    except ConfigError:
        return case, None
    return case, {
        key: metrics[key]
        for key in ("energy_balance_error", "linkage_end_stop_fraction", "wheel_lift_off_fraction")
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    modes = [mode for mode in ControllerMode if mode != ControllerMode.PASSIVE]
    cases = [
        (*combination, args.duration)
        for combination in itertools.product(
            GRADES, SPEEDS_KMH, modes, tuple(Clutch), range(1, args.seeds + 1)
        )
    ]
    with ProcessPoolExecutor(args.workers) as pool:
        results = [(case, found) for case, found in pool.map(run_case, cases) if found is not None]
    results.sort(key=lambda item: item[1]["energy_balance_error"])
    for (grade, speed, mode, clutch, seed, _), found in results:
        print(
            f"{grade} {speed:4.0f} km/h {mode:16s} {clutch:8s} seed {seed}:"
            f" audit {found['energy_balance_error'] * 100:6.3f} %,"
            f" end stop {found['linkage_end_stop_fraction'] * 100:5.1f} %,"
            f" lift-off {found['wheel_lift_off_fraction'] * 100:5.2f} %"
        )
    (grade, speed, mode, clutch, seed, _), worst = results[-1]
    print(
        f"worst of {len(results)} runs ({args.duration:g} s each):"
        f" {worst['energy_balance_error'] * 100:.3f} %"
        f" (limit {LIMIT * 100:g} %) at grade {grade}, {speed:g} km/h, {mode}, clutch {clutch},"
        f" seed {seed}"
    )
    return 0 if worst["energy_balance_error"] <= LIMIT else 1


if __name__ == "__main__":
    raise SystemExit(main())
