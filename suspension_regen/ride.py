"""Ride comfort of the energy-fed suspension against the passive one (the paper's Table 3).

Per speed both suspensions drive the same ISO 8608 road (same grade, seed and
duration): the passive car with its conventional damper, and the configured
energy-fed one. The inhibition ratio is ``1 - rms_fed / rms_passive`` of the body
acceleration; the energy figures are the fed run's bus flows: ``harvested`` what the
machine delivered, ``actuation`` what the drive drew back to motor, ``net`` their
difference (self-powered when ``net >= 0``).

:func:`tradeoff` sweeps the controller's main gain for several clutch and mode
choices, each point one such pair of runs, for the comfort-energy plot.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from suspension_regen.config import Config, with_values
from suspension_regen.errors import ConfigError
from suspension_regen.model.kinds import ControllerMode
from suspension_regen.progress import Progress
from suspension_regen.simulation import simulate

TABLE3_SPEEDS_KMH = (10.0, 30.0, 40.0, 60.0)
TABLE3_GRADE = "B"
SWEEP_KEY = "active_controller.skyhook_damping_n_s_per_m"
DEFAULT_GAINS = (500.0, 1000.0, 2000.0, 3000.0, 5000.0, 8000.0)
DEFAULT_VARIANTS: tuple[tuple[str, str], ...] = (
    ("locked", "active_skyhook"),
    ("locked", "semi_skyhook"),
    ("dual", "semi_skyhook"),
    ("one_way", "semi_skyhook"),
)
"""(clutch, mode) pairs of the trade-off sweep: the one clutch that can motor, and the three for
semi-active load modulation.
"""


@dataclass(frozen=True)
class RideRow:
    """Passive against energy-fed at one speed."""

    speed_kmh: float
    passive_rms_body_accel_mps2: float
    energy_fed_rms_body_accel_mps2: float
    inhibition_ratio_pct: float
    harvested_energy_j: float
    actuation_energy_j: float
    net_energy_j: float
    self_powered: bool
    passive_rms_suspension_travel_m: float
    energy_fed_rms_suspension_travel_m: float
    energy_fed_rms_dynamic_tire_load_n: float
    passive_rms_dynamic_tire_load_n: float
    energy_fed_end_stop_fraction: float
    energy_balance_error: float
    storage_final_voltage_v: float
    paper_passive_rms_body_accel_mps2: float | None
    paper_energy_fed_rms_body_accel_mps2: float | None
    paper_inhibition_ratio_pct: float | None


def paper_table3() -> dict[float, dict[str, float]]:
    """The paper's Table 3 by speed (shipped as package data)."""
    text = resources.files("suspension_regen.data").joinpath("ride_table3.csv").read_text()
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    return {
        float(row["speed_kmh"]): {key: float(value) for key, value in row.items()} for row in rows
    }


def _on_road(config: Config, speed_kmh: float, grade: str) -> Config:
    return with_values(
        config,
        {
            "road_profile.profile": "iso8608",
            "road_profile.grade": grade,
            "road_profile.speed_kmh": float(speed_kmh),
        },
    )


def compare_at(
    config: Config, speed_kmh: float, grade: str = TABLE3_GRADE, progress: Progress | None = None
) -> RideRow:
    """Run passive and the energy-fed ``config`` on the same road at one speed."""
    if not config.has_energy_chain:
        raise ConfigError(
            "active_controller.mode: 'passive' has nothing to compare; the ride comparison needs an"
            " energy-fed mode"
        )
    fed_config = _on_road(config, speed_kmh, grade)
    passive = simulate(
        with_values(fed_config, {"active_controller.mode": ControllerMode.PASSIVE.value}),
        progress,
        keep_trace=False,
    ).metrics
    fed = simulate(fed_config, progress, keep_trace=False).metrics
    paper = paper_table3().get(float(speed_kmh)) if grade == TABLE3_GRADE else None
    return RideRow(
        speed_kmh=float(speed_kmh),
        passive_rms_body_accel_mps2=passive["rms_body_accel_mps2"],
        energy_fed_rms_body_accel_mps2=fed["rms_body_accel_mps2"],
        inhibition_ratio_pct=100.0
        * (1.0 - fed["rms_body_accel_mps2"] / passive["rms_body_accel_mps2"]),
        harvested_energy_j=fed["harvested_energy_j"],
        actuation_energy_j=fed["actuation_energy_j"],
        net_energy_j=fed["net_energy_j"],
        self_powered=fed["net_energy_j"] >= 0.0,
        passive_rms_suspension_travel_m=passive["rms_suspension_travel_m"],
        energy_fed_rms_suspension_travel_m=fed["rms_suspension_travel_m"],
        energy_fed_rms_dynamic_tire_load_n=fed["rms_dynamic_tire_load_n"],
        passive_rms_dynamic_tire_load_n=passive["rms_dynamic_tire_load_n"],
        energy_fed_end_stop_fraction=fed["linkage_end_stop_fraction"],
        energy_balance_error=fed["energy_balance_error"],
        storage_final_voltage_v=fed["storage_final_voltage_v"],
        paper_passive_rms_body_accel_mps2=paper["passive_rms_ba"] if paper else None,
        paper_energy_fed_rms_body_accel_mps2=paper["energy_fed_rms_ba"] if paper else None,
        paper_inhibition_ratio_pct=paper["inhibition_ratio_pct"] if paper else None,
    )


def ride_comparison(
    config: Config,
    speeds_kmh: Sequence[float] = TABLE3_SPEEDS_KMH,
    grade: str = TABLE3_GRADE,
    progress: Progress | None = None,
) -> list[RideRow]:
    """:func:`compare_at` at every speed."""
    return [compare_at(config, speed, grade, progress) for speed in speeds_kmh]


def row_dict(row: RideRow) -> dict[str, Any]:
    """A row as a plain mapping (for JSON)."""
    return asdict(row)


@dataclass(frozen=True)
class TradeoffPoint:
    """One gain of one clutch and mode choice."""

    clutch: str
    mode: str
    gain: float
    inhibition_ratio_pct: float
    net_energy_j: float
    harvested_energy_j: float
    actuation_energy_j: float
    duration_s: float


def tradeoff(
    config: Config,
    gains: Sequence[float] = DEFAULT_GAINS,
    variants: Sequence[tuple[str, str]] = DEFAULT_VARIANTS,
    speed_kmh: float = 40.0,
    grade: str = TABLE3_GRADE,
    progress: Progress | None = None,
) -> list[TradeoffPoint]:
    """Inhibition ratio and net energy over a sweep of ``SWEEP_KEY`` for each ``(clutch, mode)``."""
    road = _on_road(config, speed_kmh, grade)
    passive_rms = simulate(
        with_values(road, {"active_controller.mode": ControllerMode.PASSIVE.value}),
        progress,
        keep_trace=False,
    ).metrics["rms_body_accel_mps2"]
    points = []
    for clutch, mode in variants:
        for gain in gains:
            run = with_values(
                road,
                {
                    "linkage_generator.clutch": clutch,
                    "active_controller.mode": mode,
                    SWEEP_KEY: float(gain),
                },
            )
            metrics = simulate(run, progress, keep_trace=False).metrics
            points.append(
                TradeoffPoint(
                    clutch=clutch,
                    mode=mode,
                    gain=float(gain),
                    inhibition_ratio_pct=100.0
                    * (1.0 - metrics["rms_body_accel_mps2"] / passive_rms),
                    net_energy_j=metrics["net_energy_j"],
                    harvested_energy_j=metrics["harvested_energy_j"],
                    actuation_energy_j=metrics["actuation_energy_j"],
                    duration_s=metrics["duration_s"],
                )
            )
    return points


def plot_tradeoff(points: Sequence[TradeoffPoint], path: Path, title: str) -> None:
    """Inhibition ratio against net power, one line per clutch and mode, each point labelled with
    its gain.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7.5, 5.0))
    for variant in dict.fromkeys((point.clutch, point.mode) for point in points):
        line = [point for point in points if (point.clutch, point.mode) == variant]
        x = [point.net_energy_j / point.duration_s for point in line]
        y = [point.inhibition_ratio_pct for point in line]
        axes.plot(x, y, marker="o", label=f"{variant[1]}, {variant[0]} clutch")
        for point, xi, yi in zip(line, x, y, strict=True):
            axes.annotate(
                f"{point.gain:g}", (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=7
            )
    axes.axvline(0.0, color="grey", linewidth=0.8)
    axes.axhline(0.0, color="grey", linewidth=0.8)
    axes.set_xlabel("net harvested power (W): harvested minus drawn to motor")
    axes.set_ylabel("body-acceleration inhibition vs passive (%)")
    axes.set_title(title, fontsize=9)
    axes.legend(fontsize=8)
    axes.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
