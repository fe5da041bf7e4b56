"""The manual's and the README's figures, every one from actual runs of the package.

    .venv/bin/python docs/figures.py [NAME ...]      (default: every figure)

NAME is one of ``FIGURES``. Each writes its pictures under ``docs/figures/`` and the numbers they
show beside them (JSON or CSV), and prints the command lines it ran and the Markdown tables the
README and the manual quote. Run from the repository root with the package installed (the
README's set-up).
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

OUT = Path(__file__).resolve().parent / "figures"
ROOT = OUT.parent.parent
VEHICLE_CASES = (("B", 40.0), ("B", 60.0), ("C", 40.0), ("C", 60.0))
"""(grade, speed) of the vehicle figure."""


def suspension_regen(*arguments: str) -> str:
    """``suspension-regen ARGUMENTS`` as a user runs it; its stdout. Prints the command."""
    print(f"$ suspension-regen {' '.join(arguments)}", flush=True)
    done = subprocess.run(
        [sys.executable, "-m", "suspension_regen.cli", *arguments],
        check=False,
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    if done.returncode != 0:
        raise SystemExit(f"suspension-regen {' '.join(arguments)} failed: {done.stderr.strip()}")
    return done.stdout


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# The paper's tables ------------------------------------------------------------------------


def bench_figure() -> None:
    """Table 2: the bench test's peaks, simulated against the paper's."""
    result = json.loads(suspension_regen("bench", "--json"))
    (OUT / "bench_table2.json").write_text(json.dumps(result, indent=1) + "\n")
    plt = _pyplot()
    points = result["points"]
    frequency = [point["excitation_hz"] for point in points]
    figure, axes = plt.subplots(1, 3, figsize=(11, 3.2))
    for axis, (key, label) in zip(
        axes,
        (
            ("max_current_a", "peak current (A)"),
            ("max_voltage_v", "peak voltage (V)"),
            ("max_power_w", "peak power (W)"),
        ),
        strict=True,
    ):
        axis.plot(frequency, [p[f"paper_{key}"] for p in points], "ks", label="paper, Table 2")
        axis.plot(frequency, [p[key] for p in points], "o-", label="simulated")
        axis.set_xlabel("excitation (Hz)")
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    figure.suptitle("Bench test: 7 mm sine stroke on the linkage, 50 ohm load")
    figure.tight_layout()
    figure.savefig(OUT / "bench_table2.png", dpi=110)
    plt.close(figure)
    print(
        "| f (Hz) | I max (A), paper | simulated | U max (V), paper | simulated"
        " | P max (W), paper | simulated |"
    )
    print("|---|---|---|---|---|---|---|")
    for p in points:
        print(
            f"| {p['excitation_hz']:.2f} | {p['paper_max_current_a']:.2f}"
            f" | {p['max_current_a']:.3f}"
            f" ({100 * p['error_max_current_a']:+.1f} %) | {p['paper_max_voltage_v']:.2f}"
            f" | {p['max_voltage_v']:.2f} ({100 * p['error_max_voltage_v']:+.1f} %)"
            f" | {p['paper_max_power_w']:.2f} | {p['max_power_w']:.2f}"
            f" ({100 * p['error_max_power_w']:+.1f} %) |"
        )


def ride_figure() -> None:
    """Table 3: the energy-fed default's inhibition of body acceleration by speed, against the
    paper's, and its net energy."""
    result = json.loads(suspension_regen("ride", "--json"))
    (OUT / "ride_table3.json").write_text(json.dumps(result, indent=1) + "\n")
    rows = result["rows"]
    plt = _pyplot()
    speed = [row["speed_kmh"] for row in rows]
    figure, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    axes[0].plot(
        speed, [row["paper_inhibition_ratio_pct"] for row in rows], "ks-", label="paper, Table 3"
    )
    axes[0].plot(
        speed, [row["inhibition_ratio_pct"] for row in rows], "o-", label="energy-fed default"
    )
    axes[0].set_xlabel("speed (km/h)")
    axes[0].set_ylabel("inhibition of RMS body acceleration (%)")
    axes[0].legend(fontsize=8)
    axes[1].bar(speed, [row["net_energy_j"] for row in rows], width=6)
    axes[1].set_xlabel("speed (km/h)")
    axes[1].set_ylabel("net energy over the drive (J)")
    for axis in axes:
        axis.grid(alpha=0.3)
    figure.suptitle("Grade B, passive against energy-fed, same road")
    figure.tight_layout()
    figure.savefig(OUT / "ride_table3.png", dpi=110)
    plt.close(figure)
    print(
        "| v (km/h) | inhibition, paper | simulated | harvested (J) | spent (J) | net (J)"
        " | tyre load fed / passive |"
    )
    print("|---|---|---|---|---|---|---|")
    for row in rows:
        tyre = row["energy_fed_rms_dynamic_tire_load_n"] / row["passive_rms_dynamic_tire_load_n"]
        print(
            f"| {row['speed_kmh']:g} | {row['paper_inhibition_ratio_pct']:.1f} %"
            f" | {row['inhibition_ratio_pct']:.1f} % | {row['harvested_energy_j']:.1f}"
            f" | {row['actuation_energy_j']:.1f} | {row['net_energy_j']:.1f}"
            f" | {tyre:.2f} |"
        )


# Studies -------------------------------------------------------------------------------------


def tradeoff_figure() -> None:
    """Comfort against net power over the skyhook gain, four clutch and mode choices."""
    with tempfile.TemporaryDirectory() as scratch:
        picture = Path(scratch) / "tradeoff.png"
        points = suspension_regen("tradeoff", "--out", str(picture), "--duration", "60", "--json")
        shutil.copy(picture, OUT / "tradeoff.png")
    (OUT / "tradeoff.json").write_text(points)


# A recorded drive --------------------------------------------------------------------------


def drive_figures() -> None:
    """A 30 s drive of the node graph, recorded, and the plots ``evaluate --plots`` draws of its
    bag: accelerations, bus current, storage, and the road's PSD against the ISO 8608 lines."""
    with tempfile.TemporaryDirectory() as scratch:
        bag = Path(scratch) / "drive"
        suspension_regen("run", "--duration", "30", "--record", str(bag), "--json")
        plots = Path(scratch) / "plots"
        suspension_regen("evaluate", str(bag), "--plots", str(plots), "--json")
        for picture in plots.glob("*.png"):
            shutil.copy(picture, OUT / f"drive_{picture.name}")


# The whole vehicle -------------------------------------------------------------------------


def vehicle_runs(duration_s: float) -> list[dict[str, Any]]:
    """The shipped full car (``config/full_car.yaml``), passive and energy-fed, on each case's
    two-track road, and the default quarter car's Table 3 comparison on the same road."""
    from suspension_regen.config import default_config_path, resolve
    from suspension_regen.ride import compare_at
    from suspension_regen.vehicle import load_vehicle, simulate_vehicle

    rows = []
    for grade, speed in VEHICLE_CASES:
        road = [f"road_profile.grade={grade}", f"road_profile.speed_kmh={speed}"]
        row: dict[str, Any] = {"grade": grade, "speed_kmh": speed}
        for label, extra in (("passive", ["active_controller.mode=passive"]), ("fed", [])):
            vehicle = load_vehicle(
                default_config_path("full_car.yaml"), [*road, *extra], duration_s
            )
            row[label] = simulate_vehicle(vehicle).metrics
        corner = compare_at(resolve(None, duration_s=duration_s), speed, grade)
        row["corner_inhibition_pct"] = corner.inhibition_ratio_pct
        rows.append(row)
    return rows


def _inhibition_pct(row: dict[str, Any], key: str) -> float:
    return 100.0 * (1.0 - row["fed"][key] / row["passive"][key])


def vehicle_tables(rows: list[dict[str, Any]]) -> str:
    """The vehicle's two tables (Markdown)."""
    from suspension_regen.model.kinds import CORNERS

    lines = [
        "| road | harvested power FL / FR / RL / RR (W) | total (W) | net (W) |"
        " W_k at the seat, passive → fed (m/s²) | RMS dynamic tyre load FL, passive → fed (N) |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        fed, passive = row["fed"], row["passive"]
        duration = fed["vehicle.harvested_energy_j"] / fed["vehicle.mean_harvested_power_w"]
        powers = " / ".join(f"{fed[f'{name}.mean_harvested_power_w']:.1f}" for name in CORNERS)
        lines.append(
            f"| grade {row['grade']}, {row['speed_kmh']:g} km/h | {powers}"
            f" | {fed['vehicle.mean_harvested_power_w']:.1f}"
            f" | {fed['vehicle.net_energy_j'] / duration:.1f}"
            f" | {passive['vehicle.rms_weighted_seat_accel_mps2']:.3f} →"
            f" {fed['vehicle.rms_weighted_seat_accel_mps2']:.3f}"
            f" | {passive['front_left.rms_dynamic_tire_load_n']:.0f} →"
            f" {fed['front_left.rms_dynamic_tire_load_n']:.0f} |"
        )
    lines += [
        "",
        "| road | a corner's inhibition (quarter car, Table 3's measure) | full car: heave |"
        " pitch | roll | W_k at the seat |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        cells = [
            f"{_inhibition_pct(row, f'vehicle.{key}'):.1f} %"
            for key in (
                "rms_heave_accel_mps2",
                "rms_pitch_accel_radps2",
                "rms_roll_accel_radps2",
                "rms_weighted_seat_accel_mps2",
            )
        ]
        lines.append(
            f"| grade {row['grade']}, {row['speed_kmh']:g} km/h"
            f" | {row['corner_inhibition_pct']:.1f} % | {' | '.join(cells)} |"
        )
    return "\n".join(lines)


def vehicle_figure(duration_s: float = 20.0) -> None:
    """Harvested power per corner and in total, seat comfort and tyre load, passive against
    energy-fed, at 40 and 60 km/h on grades B and C (``simulate --vehicle
    config/full_car.yaml``, 20 s per drive)."""
    import numpy as np

    from suspension_regen.model.kinds import CORNERS

    print(f"simulate --vehicle config/full_car.yaml, {duration_s:g} s per drive", flush=True)
    rows = vehicle_runs(duration_s)
    (OUT / "vehicle.json").write_text(json.dumps(rows, indent=1) + "\n")
    plt = _pyplot()
    labels = [f"{row['grade']}, {row['speed_kmh']:g} km/h" for row in rows]
    x = np.arange(len(rows))
    figure, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    width = 0.16
    for index, name in enumerate(CORNERS):
        powers = [row["fed"][f"{name}.mean_harvested_power_w"] for row in rows]
        axes[0].bar(x + (index - 1.5) * width, powers, width, label=name.replace("_", " "))
    axes[0].plot(
        x, [row["fed"]["vehicle.mean_harvested_power_w"] for row in rows], "ko-", label="total"
    )
    axes[0].set_ylabel("mean harvested power (W)")
    axes[0].set_title("energy-fed: harvested power")
    axes[0].legend(fontsize=7)
    for offset, label in ((-0.18, "passive"), (0.18, "fed")):
        seat = [row[label]["vehicle.rms_weighted_seat_accel_mps2"] for row in rows]
        tyre = [row[label]["front_left.rms_dynamic_tire_load_n"] for row in rows]
        axes[1].bar(x + offset, seat, 0.36, label=label)
        axes[2].bar(x + offset, tyre, 0.36, label=label)
    axes[1].set_ylabel("W_k-weighted RMS at the seat (m/s²)")
    axes[1].set_title("ISO 2631-1 comfort")
    axes[2].set_ylabel("RMS dynamic tyre load, front left (N)")
    axes[2].set_title("road holding")
    for axis in axes:
        axis.set_xticks(x, labels, fontsize=8)
        axis.grid(axis="y", alpha=0.3)
    axes[1].legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(OUT / "vehicle.png", dpi=110)
    plt.close(figure)
    print(vehicle_tables(rows))


HARVEST_SPEEDS_KMH = (20.0, 40.0, 60.0, 80.0, 100.0)
HARVEST_GRADES = ("A", "B", "C")
"""Speeds and ISO 8608 grades of the whole car's harvest table (good to average roads)."""


def harvest_runs(duration_s: float) -> list[dict[str, Any]]:
    """The shipped full car, energy-fed, at each speed and grade: its mean harvested power in
    all and per wheel, beside the Zuo-Zhang ceiling of the same road and tyres (the power a
    passive damper dissipates, ``pi^2 k_t Gq(n0) n0^2 v`` a wheel, whatever the damper)."""
    from suspension_regen.config import default_config_path
    from suspension_regen.model.iso8608 import grade as iso_grade
    from suspension_regen.model.kinds import CORNERS
    from suspension_regen.model.theory import damper_power_ceiling_w
    from suspension_regen.vehicle import load_vehicle, simulate_vehicle

    rows = []
    for letter in HARVEST_GRADES:
        for speed_kmh in HARVEST_SPEEDS_KMH:
            road = [f"road_profile.grade={letter}", f"road_profile.speed_kmh={speed_kmh}"]
            vehicle = load_vehicle(default_config_path("full_car.yaml"), road, duration_s)
            metrics = simulate_vehicle(vehicle).metrics
            ceiling = sum(
                float(
                    damper_power_ceiling_w(
                        vehicle.corners[name]["quarter_car.tire_stiffness_n_per_m"],
                        iso_grade(letter).nominal_m3,
                        speed_kmh / 3.6,
                    )
                )
                for name in CORNERS
            )
            rows.append(
                {
                    "grade": letter,
                    "speed_kmh": speed_kmh,
                    "harvested_w": metrics["vehicle.mean_harvested_power_w"],
                    "per_wheel_w": {
                        name: metrics[f"{name}.mean_harvested_power_w"] for name in CORNERS
                    },
                    "ceiling_w": ceiling,
                }
            )
    return rows


def harvest_table(rows: list[dict[str, Any]]) -> str:
    """The whole car's harvest against speed and grade (Markdown)."""
    lines = [
        "| grade | speed (km/h) | harvested, whole car (W) | a wheel, front / rear (W) |"
        " passive-damper ceiling, whole car (W) | share of the ceiling |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        wheels = row["per_wheel_w"]
        front = 0.5 * (wheels["front_left"] + wheels["front_right"])
        rear = 0.5 * (wheels["rear_left"] + wheels["rear_right"])
        lines.append(
            f"| {row['grade']} | {row['speed_kmh']:g} | {row['harvested_w']:.1f}"
            f" | {front:.1f} / {rear:.1f} | {row['ceiling_w']:.1f}"
            f" | {100.0 * row['harvested_w'] / row['ceiling_w']:.0f} % |"
        )
    return "\n".join(lines)


def harvest_figure(duration_s: float = 20.0) -> None:
    """The shipped full car's harvested power against speed on grades A, B and C, beside the
    passive-damper ceiling of the same roads (``simulate --vehicle config/full_car.yaml``, 20 s
    per drive)."""
    print(f"simulate --vehicle config/full_car.yaml, {duration_s:g} s per drive", flush=True)
    rows = harvest_runs(duration_s)
    (OUT / "harvest.json").write_text(json.dumps(rows, indent=1) + "\n")
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(6.4, 4.0))
    for letter, colour in zip(HARVEST_GRADES, ("tab:green", "tab:blue", "tab:red"), strict=True):
        chosen = [row for row in rows if row["grade"] == letter]
        speeds = [row["speed_kmh"] for row in chosen]
        axis.plot(
            speeds,
            [row["harvested_w"] for row in chosen],
            "o-",
            color=colour,
            label=f"grade {letter}, harvested",
        )
        axis.plot(
            speeds,
            [row["ceiling_w"] for row in chosen],
            "--",
            color=colour,
            label=f"grade {letter}, passive-damper ceiling",
        )
    axis.set_yscale("log")
    axis.set_xlabel("speed (km/h)")
    axis.set_ylabel("mean power, whole car (W)")
    axis.set_title("the shipped full car, energy-fed")
    axis.grid(alpha=0.3, which="both")
    axis.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(OUT / "harvest.png", dpi=110)
    plt.close(figure)
    print(harvest_table(rows))


# The hybrid question -----------------------------------------------------------------------

HYBRID_CARS = ("quarter_car", "full_car")
FRESH_SEEDS = 3
"""Fresh road seeds a design is driven on again before it answers the question."""
CANDIDATES = 8
"""The study's designs that answer yes, least parallel damping first, tried on fresh seeds."""


def hybrid_spec(car: str, letter: str, speed_kmh: float) -> Path:
    """The optimize spec of one car on one road (``config/studies/optimize_hybrid_*.yaml``)."""
    name = f"optimize_hybrid_{car}_grade_{letter.lower()}_{speed_kmh:g}kmh.yaml"
    return ROOT / "config" / "studies" / name


def _corner_config(spec: Any, design: dict[str, Any], seed: int) -> Any:
    """The config of a design's corner driven alone on the study's road."""
    from suspension_regen.config import Config
    from suspension_regen.studies.spec import SEED_KEY

    values = {**spec.base_values, **spec.fixed, **design, SEED_KEY: seed}
    return Config(values=values, source="figures")


def hybrid_case(car: str, letter: str, speed_kmh: float, scratch: Path) -> dict[str, Any]:
    """One study of the hybrid question, run and answered (``suspension_regen.studies.hybrid``)."""
    from dataclasses import asdict
    from statistics import mean

    from suspension_regen.ride import paper_table3
    from suspension_regen.studies.hybrid import (
        DAMPING_KEY,
        FRESH_ROOT_SEED,
        front_of,
        open_study,
        qualifying,
        rescore,
        scored_trials,
        wheel_hop,
    )
    from suspension_regen.studies.optimize import load_optimize_spec, starting_design
    from suspension_regen.studies.spec import road_seeds

    path = hybrid_spec(car, letter, speed_kmh)
    out = scratch / path.stem
    print(suspension_regen("optimize", str(path), "--out", str(out), "--workers", "2"), flush=True)
    shutil.copy(out / "pareto.csv", OUT / f"{path.stem.removeprefix('optimize_')}.csv")
    spec = load_optimize_spec(path)
    study = open_study(out)
    feasible = scored_trials(study)
    front = front_of(spec, study)
    paper_pct = paper_table3()[speed_kmh]["inhibition_ratio_pct"]
    shipped = starting_design(spec)
    fresh_seed = road_seeds(FRESH_ROOT_SEED, 1)[0]
    passive_hop = wheel_hop(
        _corner_config(spec, {**shipped, "active_controller.mode": "passive"}, fresh_seed)
    )
    case: dict[str, Any] = {
        "car": car,
        "grade": letter,
        "speed_kmh": speed_kmh,
        "duration_s": spec.fixed["sim.duration_s"],
        "paper_inhibition_pct": paper_pct,
        "trials": len(study.trials),
        "feasible": [feasible_point(design) for design in feasible],
        "front": [
            {
                **asdict(design),
                "wheel_hop": asdict(
                    wheel_hop(_corner_config(spec, dict(design.design), fresh_seed))
                ),
            }
            for design in front
        ],
        "passive_wheel_hop": asdict(passive_hop),
        "shipped": asdict(rescore(spec, shipped, FRESH_SEEDS)),
        "shipped_wheel_hop": asdict(wheel_hop(_corner_config(spec, shipped, fresh_seed))),
        "answer": None,
    }
    for candidate in qualifying(feasible, paper_pct)[:CANDIDATES]:
        fresh = rescore(spec, candidate.design, FRESH_SEEDS)
        if mean(fresh.inhibition_pct) < paper_pct or mean(fresh.tire_load_ratio) > 1.0:
            continue
        if mean(fresh.net_energy_j) < 0.0:
            continue
        lighter = {**candidate.design, DAMPING_KEY: shipped[DAMPING_KEY]}
        case["answer"] = {
            "design": asdict(candidate),
            "fresh": asdict(fresh),
            "with_shipped_damping": asdict(rescore(spec, lighter, FRESH_SEEDS)),
        }
        break
    return case


def feasible_point(design: Any) -> dict[str, float]:
    """What the figure shows of a self-powered design that is not on the front."""
    return {
        "parallel_damping_n_s_per_m": design.parallel_damping_n_s_per_m,
        "inhibition_pct": design.inhibition_pct,
        "tire_load_ratio": design.tire_load_ratio,
    }


def hybrid_answer_table(cases: list[dict[str, Any]]) -> str:
    """Each study's answer (Markdown, as the design studies page quotes it)."""
    from statistics import mean

    lines = [
        "| car | road | paper's inhibition | self-powered designs (front) | best inhibition with"
        " the passive tyre load or better | parallel damping such designs need | best tyre"
        " load ratio beating the paper | a design that answers yes on fresh seeds |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for case in cases:
        front, paper = case["front"], case["paper_inhibition_pct"]
        holding = [design for design in front if design["tire_load_ratio"] <= 1.0]
        riding = [design for design in front if design["inhibition_pct"] >= paper]
        damping = [
            design["design"]["quarter_car.parasitic_damping_n_s_per_m"] for design in holding
        ]
        best = max((design["inhibition_pct"] for design in holding), default=math.nan)
        if riding:
            least = min(riding, key=lambda design: design["tire_load_ratio"])
            shipped = least["number"] == 0  # a new study tries the shipped car first
            ratio = f"{least['tire_load_ratio']:.2f}" + (
                " (the shipped default)" if shipped else ""
            )
        else:
            top = max(design["inhibition_pct"] for design in front)
            ratio = f"none beats it (best {top:.1f} %)"
        answer = case["answer"]
        if answer is None:
            yes = "none"
        else:
            fresh = answer["fresh"]
            parallel = answer["design"]["design"]["quarter_car.parasitic_damping_n_s_per_m"]
            with_it = mean(fresh["harvested_energy_j"]) / case["duration_s"]
            without = (
                mean(answer["with_shipped_damping"]["harvested_energy_j"]) / case["duration_s"]
            )
            yes = (
                f"{mean(fresh['inhibition_pct']):.1f} % at {mean(fresh['tire_load_ratio']):.2f},"
                f" {parallel:.0f} N s/m, costing {without - with_it:.1f} W of {without:.1f} W"
            )
        lines.append(
            f"| {case['car'].replace('_', ' ')} | grade {case['grade']}, {case['speed_kmh']:g} km/h"
            f" | {paper:.1f} % | {len(case['feasible'])} ({len(front)}) | {best:.1f} %"
            f" | {min(damping, default=math.nan):.0f} N s/m or more | {ratio} | {yes} |"
        )
    return "\n".join(lines)


def hybrid_figure() -> None:
    """The hybrid question on both cars and four roads: every feasible design by its parallel
    damping, the fronts, the paper's inhibition and the passive car's tyre load; and the
    wheel-hop mode's damping ratio along each front."""
    with tempfile.TemporaryDirectory() as scratch:
        cases = [
            hybrid_case(car, letter, speed_kmh, Path(scratch))
            for car in HYBRID_CARS
            for letter, speed_kmh in VEHICLE_CASES
        ]
    for case in cases:
        case["challengers"] = default_challengers(case)
    hybrid_results(cases, across_roads(cases))


def hybrid_results(cases: list[dict[str, Any]], across: dict[str, Any]) -> None:
    """``hybrid.json``, the two figures, and the tables the manual quotes."""
    (OUT / "hybrid.json").write_text(
        json.dumps({"cases": cases, "across_roads": across}, indent=1) + "\n"
    )
    hybrid_plots(cases)
    print(hybrid_answer_table(cases))
    print(challenger_lines(cases))
    for car, found in across.items():
        print(
            f"{car}: {found['tried']} designs that beat the default on grade C, on grade B at"
            f" 40 km/h: {found['beating']} beat it there on every seed; their inhibition there"
            f" {found['inhibition_pct'][0]:.1f} to {found['inhibition_pct'][1]:.1f} %, tyre load"
            f" {found['tire_load_ratio'][0]:.2f} to {found['tire_load_ratio'][1]:.2f}"
        )


def across_roads(cases: list[dict[str, Any]]) -> dict[str, Any]:
    """Whether a design that beats the shipped default on grade C (every objective, every fresh
    seed) also beats it on the default's own road, grade B at 40 km/h, on the same fresh seeds:
    a default must be better everywhere it is shipped for, not on one road."""
    from statistics import mean

    from suspension_regen.studies.hybrid import Rescored, dominates_on_every_seed, rescore
    from suspension_regen.studies.optimize import load_optimize_spec

    across: dict[str, Any] = {}
    for car in HYBRID_CARS:
        own = [case for case in cases if case["car"] == car]
        home = next(case for case in own if (case["grade"], case["speed_kmh"]) == ("B", 40.0))
        spec = load_optimize_spec(hybrid_spec(car, "B", 40.0))
        shipped = Rescored(**{key: tuple(value) for key, value in home["shipped"].items()})
        scores = []
        for case in own:
            if case["grade"] != "C":
                continue
            winners = {c["number"] for c in case["challengers"] if c["better_on_every_seed"]}
            for design in case["front"]:
                if design["number"] in winners:
                    fresh = rescore(spec, design["design"], FRESH_SEEDS)
                    scores.append((fresh, dominates_on_every_seed(fresh, shipped)))
        inhibition = [mean(fresh.inhibition_pct) for fresh, _ in scores]
        tire = [mean(fresh.tire_load_ratio) for fresh, _ in scores]
        across[car] = {
            "tried": len(scores),
            "beating": sum(beats for _, beats in scores),
            "inhibition_pct": [
                min(inhibition, default=math.nan),
                max(inhibition, default=math.nan),
            ],
            "tire_load_ratio": [min(tire, default=math.nan), max(tire, default=math.nan)],
        }
    return across


def default_challengers(case: dict[str, Any]) -> list[dict[str, Any]]:
    """The front designs whose study scores beat the shipped default's (on fresh seeds) in
    every objective, each driven on the same fresh seeds as the default: whether it is better
    on every seed in every objective (``studies.hybrid.dominates_on_every_seed``)."""
    from dataclasses import asdict
    from statistics import mean

    from suspension_regen.studies.hybrid import Rescored, dominates_on_every_seed, rescore
    from suspension_regen.studies.optimize import load_optimize_spec

    spec = load_optimize_spec(hybrid_spec(case["car"], case["grade"], case["speed_kmh"]))
    shipped = Rescored(**{key: tuple(value) for key, value in case["shipped"].items()})
    found = []
    for design in case["front"]:
        if (
            design["inhibition_pct"] > mean(shipped.inhibition_pct)
            and design["tire_load_ratio"] < mean(shipped.tire_load_ratio)
            and design["net_energy_j"] > mean(shipped.net_energy_j)
        ):
            fresh = rescore(spec, design["design"], FRESH_SEEDS)
            found.append(
                {
                    "number": design["number"],
                    "fresh": asdict(fresh),
                    "better_on_every_seed": dominates_on_every_seed(fresh, shipped),
                }
            )
    return found


def challenger_lines(cases: list[dict[str, Any]]) -> str:
    """Which front designs beat the shipped default, per study (plain lines)."""
    lines = []
    for case in cases:
        where = f"{case['car']} grade {case['grade']} {case['speed_kmh']:g} km/h"
        better = [c["number"] for c in case["challengers"] if c["better_on_every_seed"]]
        lines.append(
            f"{where}: {len(case['challengers'])} front designs beat the default in the study,"
            f" {len(better)} on every fresh seed in every objective {better}"
        )
    return "\n".join(lines)


def hybrid_plots(cases: list[dict[str, Any]]) -> None:
    """``hybrid.png`` (the designs and fronts) and ``hybrid_wheel_hop.png`` from the cases."""
    from statistics import mean

    plt = _pyplot()
    figure, axes = plt.subplots(
        2, 4, figsize=(13.0, 6.4), sharex=True, sharey="row", layout="constrained"
    )
    scale = None
    for axis, case in zip(axes.flat, cases, strict=True):
        feasible = case["feasible"]
        scale = axis.scatter(
            [design["tire_load_ratio"] for design in feasible],
            [design["inhibition_pct"] for design in feasible],
            c=[design["parallel_damping_n_s_per_m"] for design in feasible],
            cmap="viridis",
            vmin=0.0,
            vmax=3000.0,
            s=9,
        )
        front = sorted(case["front"], key=lambda design: design["tire_load_ratio"])
        axis.plot(
            [design["tire_load_ratio"] for design in front],
            [design["inhibition_pct"] for design in front],
            "k-",
            lw=1.0,
            label="front",
        )
        shipped = case["shipped"]
        axis.plot(
            mean(shipped["tire_load_ratio"]),
            mean(shipped["inhibition_pct"]),
            "r*",
            ms=10,
            label="shipped default",
        )
        axis.axhline(case["paper_inhibition_pct"], color="tab:red", ls="--", lw=0.8)
        axis.axvline(1.0, color="tab:blue", ls="--", lw=0.8)
        axis.set_title(
            f"{case['car'].replace('_', ' ')}, grade {case['grade']}, {case['speed_kmh']:g} km/h",
            fontsize=9,
        )
        axis.grid(alpha=0.3)
    axes[0, 0].set_ylabel("inhibition of body acceleration (%)")
    axes[1, 0].set_ylabel("inhibition at the driver's seat (%)")
    for axis in axes[1]:
        axis.set_xlabel("tyre load / passive car's (worst wheel)")
    axes[0, 0].legend(fontsize=7)
    figure.colorbar(scale, ax=axes, label="parallel passive damping (N s/m)", shrink=0.8)
    figure.savefig(OUT / "hybrid.png", dpi=100)
    plt.close(figure)

    figure, axis = plt.subplots(figsize=(6.4, 4.0))
    for case in cases:
        front = sorted(case["front"], key=lambda design: design["tire_load_ratio"])
        axis.plot(
            [design["tire_load_ratio"] for design in front],
            [design["wheel_hop"]["damping_ratio"] for design in front],
            "o-" if case["car"] == "quarter_car" else "s--",
            ms=3,
            label=f"{case['car'].replace('_', ' ')}, {case['grade']} {case['speed_kmh']:g}",
        )
    axis.axhline(
        cases[0]["passive_wheel_hop"]["damping_ratio"], color="k", ls=":", label="passive car"
    )
    axis.set_xlabel("tyre load / passive car's (along the front)")
    axis.set_ylabel("wheel-hop damping ratio")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=6, ncol=2)
    figure.tight_layout()
    figure.savefig(OUT / "hybrid_wheel_hop.png", dpi=110)
    plt.close(figure)


FIGURES: dict[str, Callable[[], None]] = {
    "bench": bench_figure,
    "ride": ride_figure,
    "tradeoff": tradeoff_figure,
    "drive": drive_figures,
    "vehicle": vehicle_figure,
    "harvest": harvest_figure,
    "hybrid": hybrid_figure,
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("names", nargs="*", metavar="NAME", help=f"of {', '.join(FIGURES)}")
    args = parser.parse_args(argv)
    unknown = [name for name in args.names if name not in FIGURES]
    if unknown:
        parser.error(f"no figure {unknown[0]!r}; allowed: {', '.join(FIGURES)}")
    OUT.mkdir(exist_ok=True)
    for name in args.names or list(FIGURES):
        print(f"## {name}", flush=True)
        FIGURES[name]()
    return 0


if __name__ == "__main__":
    sys.exit(main())
