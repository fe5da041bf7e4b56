"""Benchmark: a vehicle is four corners. The lockstep real-time factor of ``run --vehicle``,
single- and multi-process, beside one corner's ``run`` of the same drive in the same run (the
baseline), for the shipped vehicle (four independent corners) and the full car (its body in one
``full_car`` node), and ``simulate --vehicle`` of each.

Every graph figure is the run's own ``real_time_factor`` (``suspension-regen run ... --json``
started as a subprocess); the ratio column is the vehicle's over the single corner's in the same
mode: 0.25 would mean a vehicle costs exactly four corners.

    .venv/bin/python bench/bench_vehicle.py [--duration S]
"""

from __future__ import annotations

import argparse
import sys
import time

from bench_graph import run_command

from suspension_regen.config import default_config_path
from suspension_regen.vehicle import load_vehicle, simulate_vehicle

VEHICLES = {"vehicle (independent corners)": None, "full car": "full_car.yaml"}


def graph_factor(duration_s: float, *extra: str) -> float:
    """The lockstep real-time factor ``run`` prints for this drive (``bench_graph``'s run)."""
    return float(run_command(duration_s, "--no-record", *extra)[0]["real_time_factor"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    args = parser.parse_args(argv)
    print(f"lockstep real-time factor, {args.duration:g} s at 1 kHz (ratio: over one corner's)")
    print(f"{'run':<34} {'multi-process':>14} {'ratio':>7} {'single-process':>15} {'ratio':>7}")
    corner = {
        mode: graph_factor(args.duration, *flags)
        for mode, flags in (("multi", ("--multi-process",)), ("single", ("--single-process",)))
    }
    print(
        f"{'one corner':<34} {corner['multi']:>13.2f}x {1.0:>7.2f} {corner['single']:>14.2f}x"
        f" {1.0:>7.2f}"
    )
    for label, file in VEHICLES.items():
        chosen = ["--vehicle"] + ([str(default_config_path(file))] if file else [])
        multi = graph_factor(args.duration, *chosen, "--multi-process")
        single = graph_factor(args.duration, *chosen, "--single-process")
        print(
            f"{label:<34} {multi:>13.2f}x {multi / corner['multi']:>7.2f}"
            f" {single:>14.2f}x {single / corner['single']:>7.2f}"
        )
    print("offline (simulate --vehicle)")
    for label, file in VEHICLES.items():
        vehicle = load_vehicle(default_config_path(file) if file else None, [], args.duration)
        began = time.perf_counter()
        simulate_vehicle(vehicle)
        factor = args.duration / (time.perf_counter() - began)
        print(f"{label:<34} {factor:>13.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
