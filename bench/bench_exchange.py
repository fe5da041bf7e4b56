"""Benchmark: the pipelined exchange against the sequential one, in accuracy and in speed.

1. Accuracy (``--only accuracy``): ``simulate`` of each drive with ``sim.exchange`` sequential
   and pipelined, every physics metric side by side; the worst deviation per drive, and over
   all with its drive (target: within 1 % on every physics metric). Rough drives are chaotic:
   beside each one the same sequential drive at a speed 1e-9 apart shows how far a perturbation
   that small moves its figures, the drive's own sensitivity; and over ``--seeds`` roads of the
   rough drive's grade, each metric's mean difference between the exchanges with its standard
   error (what a study over seeds sees: a bias stays, chaos averages out).
2. Speed (``--only speed``): lockstep graph runs at 1 kHz on the default config, one process and
   one process per node, each exchange, beside ``simulate`` of the same drive in the same run
   (targets for one process per node, pipelined: at least 2 x real time and 1/150 of
   ``simulate``).
3. Vehicles (``--only vehicles``): ``simulate --vehicle`` of the shipped independent corners
   and of the full car, both exchanges, on the vehicles' own road (grade B) and on grade C at
   60 km/h, each beside the same sequential drive at a speed 1e-9 apart; the full car's
   offline speed in each exchange, and ``run --vehicle`` of the full car in one process.

    .venv/bin/python bench/bench_exchange.py [--only accuracy,speed,vehicles] [--duration S]
        [--repeat N] [--seeds N]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable
from pathlib import Path

from timing import console_json

from suspension_regen.config import default_config_path, resolve
from suspension_regen.convergence import METRICS as PHYSICS
from suspension_regen.simulation import simulate
from suspension_regen.vehicle import load_vehicle, simulate_vehicle

TABLE_3 = {
    f"Table 3, {speed:g} km/h": [f"road_profile.speed_kmh={speed}"] for speed in (10, 30, 40, 60)
}
SMOOTH = {
    "regen, grade B": ["active_controller.mode=regen"],
    "semi-active skyhook, grade B": ["active_controller.mode=semi_skyhook"],
    "semi-active groundhook, grade B": ["active_controller.mode=semi_groundhook"],
    "active skyhook, grade B": ["active_controller.mode=active_skyhook"],
    "active LQR, grade B": ["active_controller.mode=active_lqr"],
    "bump": ["road_profile.profile=bump"],
    "sweep": ["road_profile.profile=sweep"],
}
ROUGH = {
    f"{mode}, grade {grade}, {speed:g} km/h": [
        f"active_controller.mode={mode}",
        f"road_profile.grade={grade}",
        f"road_profile.speed_kmh={speed}",
    ]
    for mode, grade, speed in (
        ("regen", "C", 60),
        ("energy_aware", "C", 60),
        ("active_skyhook", "C", 60),
        ("semi_groundhook", "C", 60),
        ("energy_aware", "D", 40),
        ("semi_skyhook", "D", 40),
        ("regen", "E", 60),
        ("energy_aware", "E", 60),
    )
}
ROUGH["regen, one-way clutch, grade D, 40 km/h"] = [
    "active_controller.mode=regen",
    "road_profile.grade=D",
    "linkage_generator.clutch=one_way",
]
ACCURACY_TARGET = 0.01
SPEED_TARGET = 2.0
SIMULATE_SHARE_TARGET = 1.0 / 150.0


def deviations(reference: dict[str, float], other: dict[str, float]) -> list[tuple[float, str]]:
    """Each physics metric's relative deviation, largest first."""
    found = []
    for key in PHYSICS:
        base, value = reference.get(key), other.get(key)
        if base is None or value is None:
            continue
        found.append((abs(value - base) / abs(base) if base else abs(value), key))
    return sorted(found, reverse=True)


def metrics(overrides: list[str], duration_s: float) -> dict[str, float]:
    return simulate(resolve(None, overrides, duration_s), keep_trace=False).metrics


def paired_means(
    overrides: list[str],
    seeds: int,
    duration_s: float,
    measure: Callable[[list[str], float], dict[str, float]] | None = None,
) -> list[tuple[float, float, str]]:
    """Over roads of ``seeds`` seeds, each physics metric's mean difference pipelined minus
    sequential (the same road in both), relative to its sequential mean, with that mean's
    standard error: largest magnitude first (``measure``: a drive's figures, by default
    ``simulate``'s physics metrics). A bias of the exchange stays as seeds are added; a rough
    drive's chaos averages out."""
    physics_only = measure is None
    measure = measure or metrics
    pairs = [
        [
            measure([*overrides, f"road_profile.seed={seed}", *exchange], duration_s)
            for exchange in ([], ["sim.exchange=pipelined"])
        ]
        for seed in range(1, seeds + 1)
    ]
    found = []
    for key, value in pairs[0][0].items():
        if not isinstance(value, float) or key.endswith("energy_balance_error"):
            continue
        if physics_only and key not in PHYSICS:
            continue
        base = statistics.mean(sequential[key] for sequential, _ in pairs)
        if base == 0.0:
            continue
        differences = [pipelined[key] - sequential[key] for sequential, pipelined in pairs]
        error = statistics.stdev(differences) / math.sqrt(len(differences))
        found.append((statistics.mean(differences) / abs(base), error / abs(base), key))
    return sorted(found, key=lambda item: -abs(item[0]))


def accuracy(duration_s: float, seeds: int) -> None:
    print(f"accuracy: simulate of {duration_s:g} s drives, pipelined against sequential")
    worst = (0.0, "", "")
    worst_mean = (0.0, "", "")
    for drive, overrides in {**TABLE_3, **SMOOTH, **ROUGH}.items():
        sequential = metrics(overrides, duration_s)
        pipelined = metrics([*overrides, "sim.exchange=pipelined"], duration_s)
        found = deviations(sequential, pipelined)
        top, key = found[0]
        line = (
            f"  {drive:42s} worst {100 * top:6.2f} % ({key}); audit"
            f" {100 * sequential['energy_balance_error']:.3f} % -> "
            f"{100 * pipelined['energy_balance_error']:.3f} %"
        )
        if drive in ROUGH:
            speed = resolve(None, overrides, duration_s)["road_profile.speed_kmh"]
            nudged = metrics(
                [*overrides, f"road_profile.speed_kmh={speed * (1 + 1e-9)}"], duration_s
            )
            chaos, chaos_key = deviations(sequential, nudged)[0]
            line += f"; sequential at a speed 1e-9 apart: {100 * chaos:.2f} % ({chaos_key})"
            if seeds > 1:
                mean, error, mean_key = paired_means(overrides, seeds, duration_s)[0]
                line += (
                    f"; mean over {seeds} seeds: {100 * mean:+.2f} +- {100 * error:.2f} %"
                    f" ({mean_key})"
                )
                worst_mean = max(
                    worst_mean, (abs(mean), drive, f"{mean_key}, +- {100 * error:.2f} %")
                )
        print(line, flush=True)
        worst = max(worst, (top, drive, key))
    top, drive, key = worst
    verdict = "met" if top <= ACCURACY_TARGET else "MISSED"
    print(
        f"  worst over all: {100 * top:.2f} % ({key}, {drive}); target at most"
        f" {100 * ACCURACY_TARGET:g} %: {verdict}"
    )
    if seeds > 1:
        top, drive, key = worst_mean
        verdict = "met" if top <= ACCURACY_TARGET else "MISSED"
        print(
            f"  worst mean over {seeds} seeds of a rough drive: {100 * top:.2f} % ({key},"
            f" {drive}); target at most {100 * ACCURACY_TARGET:g} %: {verdict}"
        )


def speed(duration_s: float, repeat: int) -> None:
    print(f"speed: lockstep graph drives of {duration_s:g} s at 1 kHz, best of {repeat}")
    simulate(resolve(None, duration_s=0.1))  # the compiled steps loaded before the clock starts
    began = time.perf_counter()
    simulate(resolve(None, duration_s=duration_s), keep_trace=False)
    offline = duration_s / (time.perf_counter() - began)
    print(f"  simulate                                    {offline:8.1f} x real time")
    for mode in ("--single-process", "--multi-process"):
        for exchange in ("sequential", "pipelined"):
            factor = max(
                console_json(
                    [
                        "run",
                        "--json",
                        "--no-record",
                        "--duration",
                        f"{duration_s}",
                        mode,
                        "--set",
                        f"sim.exchange={exchange}",
                    ]
                )["real_time_factor"]
                for _ in range(max(1, repeat))
            )
            line = (
                f"  graph {mode[2:]:15s} {exchange:10s}        {factor:8.2f} x real time"
                f"  (1/{offline / factor:.0f} of simulate; {1e6 / (factor * 1000):6.0f} us a step)"
            )
            if mode == "--multi-process" and exchange == "pipelined":
                fast = "met" if factor >= SPEED_TARGET else "MISSED"
                share = "met" if factor / offline >= SIMULATE_SHARE_TARGET else "MISSED"
                line += (
                    f"  target {SPEED_TARGET:g} x: {fast}; target"
                    f" 1/{1 / SIMULATE_SHARE_TARGET:.0f} of simulate: {share}"
                )
            print(line, flush=True)


VEHICLE_DRIVES = {
    "own road (grade B)": [],
    "grade C, 60 km/h": ["road_profile.grade=C", "road_profile.speed_kmh=60"],
}


def vehicle_metrics(path: Path | None, overrides: list[str], duration_s: float) -> dict[str, float]:
    found = simulate_vehicle(load_vehicle(path, overrides, duration_s)).metrics
    return {key: value for key, value in found.items() if isinstance(value, float)}


def vehicle_deviations(
    reference: dict[str, float], other: dict[str, float]
) -> list[tuple[float, str]]:
    """Each figure's relative deviation but the audits' (residuals), largest first."""
    return sorted(
        (
            (abs(other[key] - value) / abs(value) if value else abs(other[key]), key)
            for key, value in reference.items()
            if not key.endswith("energy_balance_error")
        ),
        reverse=True,
    )


def vehicles(duration_s: float, repeat: int, seeds: int) -> None:
    full_car = default_config_path("full_car.yaml")
    print(f"vehicles: simulate --vehicle of {duration_s:g} s drives, pipelined against sequential")
    for name, path in (("independent corners", None), ("full car", full_car)):
        for drive, overrides in VEHICLE_DRIVES.items():
            sequential = vehicle_metrics(path, overrides, duration_s)
            pipelined = vehicle_metrics(path, [*overrides, "sim.exchange=pipelined"], duration_s)
            speed = resolve(None, overrides, duration_s)["road_profile.speed_kmh"]
            nudged = vehicle_metrics(
                path, [*overrides, f"road_profile.speed_kmh={speed * (1 + 1e-9)}"], duration_s
            )
            top, key = vehicle_deviations(sequential, pipelined)[0]
            chaos, chaos_key = vehicle_deviations(sequential, nudged)[0]
            print(
                f"  {name:19s} {drive:18s} worst {100 * top:6.2f} % ({key}); sequential at a"
                f" speed 1e-9 apart: {100 * chaos:.2f} % ({chaos_key})",
                flush=True,
            )
    if seeds > 1:
        rough = VEHICLE_DRIVES["grade C, 60 km/h"]
        mean, error, key = paired_means(
            rough, seeds, duration_s, lambda overrides, s: vehicle_metrics(full_car, overrides, s)
        )[0]
        print(
            f"  full car, grade C, 60 km/h, mean over {seeds} seeds: {100 * mean:+.2f} +-"
            f" {100 * error:.2f} % ({key})",
            flush=True,
        )
    simulate_vehicle(load_vehicle(full_car, ["sim.exchange=pipelined"], 0.1))
    offline = {}
    for exchange in ("sequential", "pipelined"):
        began = time.perf_counter()
        simulate_vehicle(load_vehicle(full_car, [f"sim.exchange={exchange}"], duration_s))
        offline[exchange] = duration_s / (time.perf_counter() - began)
    for exchange in ("sequential", "pipelined"):
        factor = max(
            console_json(
                [
                    "run",
                    "--vehicle",
                    str(full_car),
                    "--json",
                    "--no-record",
                    "--single-process",
                    "--duration",
                    f"{duration_s}",
                    "--set",
                    f"sim.exchange={exchange}",
                ]
            )["real_time_factor"]
            for _ in range(max(1, repeat))
        )
        print(
            f"  full car, {exchange:10s}: simulate --vehicle {offline[exchange]:6.1f} x real"
            f" time; run --vehicle, one process, {factor:5.2f} x"
            f" (1/{offline[exchange] / factor:.0f} of simulate)",
            flush=True,
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument(
        "--only", default="accuracy,speed,vehicles", help="accuracy, speed, vehicles"
    )
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds a drive")
    parser.add_argument("--repeat", type=int, default=2, help="graph runs per figure, best kept")
    parser.add_argument("--seeds", type=int, default=32, help="roads per rough drive's means")
    args = parser.parse_args()
    sections = set(args.only.split(","))
    if "accuracy" in sections:
        accuracy(args.duration, args.seeds)
    if "speed" in sections:
        speed(args.duration, args.repeat)
    if "vehicles" in sections:
        vehicles(args.duration, args.repeat, args.seeds)


if __name__ == "__main__":
    main()
