"""The paper's results: ``bench`` (Table 2), ``identify`` (the fit to it), ``ride`` (Table 3)
and ``tradeoff`` (comfort against energy over the skyhook gain).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import yaml

from suspension_regen.cli.arguments import (
    add_config_arguments,
    add_json_option,
    frequencies,
    gains,
    key_list,
    new_file_path,
    new_png,
    speed,
    speeds,
)
from suspension_regen.config import default_config_path, resolve
from suspension_regen.files import new_file
from suspension_regen.progress import Progress


def add_parsers(commands: Any) -> None:
    """The ``bench``, ``ride``, ``tradeoff`` and ``identify`` commands."""
    bench = commands.add_parser(
        "bench", help="the paper's bench test (Table 2): sine stroke on the linkage, 50 ohm load"
    )
    add_config_arguments(bench, "prototype.yaml", duration=None)
    bench.add_argument(
        "--frequencies",
        type=frequencies,
        metavar="LIST",
        help="comma-separated excitation frequencies in Hz (default: Table 2's)",
    )
    add_json_option(bench, "the results")

    ride = commands.add_parser(
        "ride", help="passive against energy-fed on a grade B road at the paper's Table 3 speeds"
    )
    add_config_arguments(ride, "default.yaml", "simulated seconds per run")
    ride.add_argument(
        "--speeds",
        type=speeds,
        metavar="LIST",
        help="comma-separated speeds in km/h (default: 10,30,40,60)",
    )
    add_json_option(ride, "the rows")

    trade = commands.add_parser(
        "tradeoff",
        help="comfort against net energy over a sweep of the skyhook gain, per clutch (PNG)",
    )
    add_config_arguments(trade, "default.yaml", "simulated seconds per run")
    trade.add_argument(
        "--out", type=new_png, required=True, metavar="PNG", help="new PNG file for the plot"
    )
    trade.add_argument(
        "--speed",
        type=speed,
        default=40.0,
        metavar="KMH",
        help="vehicle speed on the grade B road (default 40)",
    )
    trade.add_argument(
        "--gains",
        type=gains,
        metavar="LIST",
        help="comma-separated skyhook gains in N s/m (default: 500,1000,2000,3000,5000,8000)",
    )
    add_json_option(trade, "the points")

    fit = commands.add_parser(
        "identify", help="fit the prototype's unknown parameters to Table 2 by least squares"
    )
    add_config_arguments(fit, "prototype.yaml", duration=None)
    fit.add_argument(
        "--fit",
        type=key_list,
        metavar="KEYS",
        help="comma-separated keys to fit (default: EMF constant and phase inductance)",
    )
    fit.add_argument(
        "--out",
        type=new_file_path,
        metavar="FILE",
        help="write the starting config with the fitted values to a new params file",
    )
    add_json_option(fit, "the fit")


def _prototype_config(path: Path | None) -> Path:
    return path if path is not None else default_config_path("prototype.yaml")


def bench_command(args: argparse.Namespace) -> int:
    from suspension_regen.bench_rig import paper_table2, run_bench_point

    config = resolve(_prototype_config(args.config), args.overrides)
    paper = {row["excitation_hz"]: row for row in paper_table2()}
    frequencies = args.frequencies or list(paper)
    rows = []
    for frequency in frequencies:
        point = run_bench_point(config, frequency)
        row: dict[str, Any] = {
            "excitation_hz": frequency,
            "max_current_a": point.max_current_a,
            "max_voltage_v": point.max_voltage_v,
            "max_power_w": point.max_power_w,
            "mean_power_w": point.mean_power_w,
            "mechanical_power_w": point.mechanical_power_w,
        }
        reference = paper.get(frequency)
        if reference is not None:
            for key in ("max_current_a", "max_voltage_v", "max_power_w"):
                row[f"paper_{key}"] = reference[key]
                row[f"error_{key}"] = row[key] / reference[key] - 1.0
        rows.append(row)
    if args.json:
        print(
            json.dumps(
                {"load_ohm": config["rectifier_supercap.load_resistance_ohm"], "points": rows}
            )
        )
        return 0
    print(
        f"bench: sine stroke {config['road_profile.sine_amplitude_m'] * 1000:g} mm on the linkage,"
        f" {config['rectifier_supercap.load_resistance_ohm']:g} ohm load"
    )
    print(
        f"{'f (Hz)':>7} {'I max (A)':>10} {'paper':>7} {'err':>7} {'U max (V)':>10} {'paper':>7}"
        f" {'err':>7} {'P max (W)':>10} {'paper':>7} {'err':>7} {'P mean (W)':>11}"
    )
    for row in rows:
        cells = [f"{row['excitation_hz']:>7.2f}"]
        for key in ("max_current_a", "max_voltage_v", "max_power_w"):
            cells.append(f"{row[key]:>10.3f}")
            if f"paper_{key}" in row:
                cells.append(f"{row[f'paper_{key}']:>7.2f} {100 * row[f'error_{key}']:>+6.1f}%")
            else:
                cells.append(f"{'-':>7} {'-':>7}")
        cells.append(f"{row['mean_power_w']:>11.3f}")
        print(" ".join(cells))
    return 0


def identify_command(args: argparse.Namespace) -> int:
    from suspension_regen.identify import DEFAULT_FIT, check_fit_keys, identify, with_values

    keys = check_fit_keys(args.fit if args.fit is not None else list(DEFAULT_FIT))
    config = resolve(_prototype_config(args.config), args.overrides)
    result = identify(config, keys)
    report = {
        "values": result.values,
        "standard_errors": result.standard_errors,
        "correlation": result.correlation,
        "frequencies_hz": result.frequencies_hz,
        "relative_errors": result.relative_errors,
        "rms_relative_error": result.rms_relative_error,
        "evaluations": result.evaluations,
    }
    if args.out is not None:
        fitted = with_values(config, result.values)
        with new_file(args.out) as staging:
            staging.write_text(yaml.safe_dump(fitted.to_params_file(), sort_keys=False))
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"least-squares fit of peak load voltage to Table 2 ({result.evaluations} bench runs)")
    for key, value in result.values.items():
        print(f"  {key} = {value:.6g} +- {result.standard_errors[key]:.2g}")
    for frequency, error in zip(result.frequencies_hz, result.relative_errors, strict=True):
        print(f"  {frequency:.2f} Hz: peak voltage {100 * error:+.2f} % against the paper")
    print(
        f"  rms relative error {100 * result.rms_relative_error:.2f} %; correlation"
        f" {result.correlation}"
    )
    return 0


def ride_command(args: argparse.Namespace) -> int:
    from suspension_regen.ride import TABLE3_SPEEDS_KMH, ride_comparison, row_dict

    config = resolve(args.config, args.overrides, args.duration)
    speeds = args.speeds or TABLE3_SPEEDS_KMH
    with Progress(2 * len(speeds) * config["sim.duration_s"], "ride") as progress:
        rows = ride_comparison(config, speeds, progress=progress)
    if args.json:
        print(
            json.dumps(
                {
                    "mode": config["active_controller.mode"],
                    "duration_s": config["sim.duration_s"],
                    "rows": [row_dict(row) for row in rows],
                }
            )
        )
        return 0
    print(
        f"ride: passive against {config['active_controller.mode']}"
        f" ({config['linkage_generator.clutch']} clutch), ISO 8608 grade B,"
        f" {config['sim.duration_s']:g} s per run, seed {config['road_profile.seed']}"
    )
    print(
        f"{'v (km/h)':>8} {'passive':>8} {'fed':>7} {'inhib.':>7} | {'paper':>6} {'paper':>6}"
        f" {'paper':>7} | {'harvest':>8} {'spent':>8} {'net':>8} {'self':>5} | {'tyre load':>9}"
    )
    print(
        f"{'':>8} {'(m/s^2)':>8} {'(m/s^2)':>7} {'(%)':>7} | {'pass.':>6} {'fed':>6} {'inh.(%)':>7}"
        f" | {'(J)':>8} {'(J)':>8} {'(J)':>8} {'pow.':>5} | {'fed/pass':>9}"
    )
    for row in rows:
        paper = (
            f"{row.paper_passive_rms_body_accel_mps2:>6.3f}"
            f" {row.paper_energy_fed_rms_body_accel_mps2:>6.3f}"
            f" {row.paper_inhibition_ratio_pct:>7.2f}"
            if row.paper_inhibition_ratio_pct is not None
            else f"{'-':>6} {'-':>6} {'-':>7}"
        )
        print(
            f"{row.speed_kmh:>8g} {row.passive_rms_body_accel_mps2:>8.3f}"
            f" {row.energy_fed_rms_body_accel_mps2:>7.3f} {row.inhibition_ratio_pct:>7.2f} |"
            f" {paper} | {row.harvested_energy_j:>8.1f} {row.actuation_energy_j:>8.1f}"
            f" {row.net_energy_j:>8.1f} {'yes' if row.self_powered else 'no':>5} |"
            f" {row.energy_fed_rms_dynamic_tire_load_n / row.passive_rms_dynamic_tire_load_n:>9.2f}"
        )
    return 0


def tradeoff_command(args: argparse.Namespace) -> int:
    from dataclasses import asdict

    from suspension_regen.ride import (
        DEFAULT_GAINS,
        DEFAULT_VARIANTS,
        SWEEP_KEY,
        plot_tradeoff,
        tradeoff,
    )

    config = resolve(args.config, args.overrides, args.duration)
    gains = args.gains or DEFAULT_GAINS
    runs = 1 + len(gains) * len(DEFAULT_VARIANTS)
    with Progress(runs * config["sim.duration_s"], "tradeoff") as progress:
        points = tradeoff(config, gains, speed_kmh=args.speed, progress=progress)
    title = (
        f"grade B, {args.speed:g} km/h, {config['sim.duration_s']:g} s per run; labels:"
        f" {SWEEP_KEY.split('.')[-1]}"
    )
    with new_file(args.out, suffix=".png") as staging:
        plot_tradeoff(points, staging, title)
    if args.json:
        print(
            json.dumps(
                {
                    "plot": str(args.out),
                    "sweep_key": SWEEP_KEY,
                    "points": [asdict(point) for point in points],
                }
            )
        )
        return 0
    print(f"wrote {args.out}")
    print(f"{'clutch':>8} {'mode':>15} {'gain':>8} {'inhib. (%)':>10} {'net (W)':>8}")
    for point in points:
        print(
            f"{point.clutch:>8} {point.mode:>15} {point.gain:>8g}"
            f" {point.inhibition_ratio_pct:>10.2f} {point.net_energy_j / point.duration_s:>8.3f}"
        )
    return 0
