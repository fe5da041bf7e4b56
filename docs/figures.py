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


def pareto_figures() -> None:
    """The self-powered Pareto fronts (inhibition against tyre load) at 40 and 60 km/h."""
    for speed in ("40", "60"):
        spec = ROOT / "config" / "studies" / f"optimize_grade_b_{speed}kmh.yaml"
        with tempfile.TemporaryDirectory() as scratch:
            out = Path(scratch) / "study"
            print(suspension_regen("optimize", str(spec), "--out", str(out), "--workers", "2"))
            shutil.copy(out / "pareto.png", OUT / f"pareto_grade_b_{speed}kmh.png")
            shutil.copy(out / "pareto.csv", OUT / f"pareto_grade_b_{speed}kmh.csv")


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


FIGURES: dict[str, Callable[[], None]] = {
    "bench": bench_figure,
    "ride": ride_figure,
    "tradeoff": tradeoff_figure,
    "pareto": pareto_figures,
    "drive": drive_figures,
    "vehicle": vehicle_figure,
    "harvest": harvest_figure,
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
