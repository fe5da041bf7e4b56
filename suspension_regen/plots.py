"""PNG plots of a run's signals: accelerations (the paper's Fig. 20-21), bus current (Fig. 19),
storage voltage and energy, and the road's spatial PSD against the ISO 8608 grade lines."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy import signal

from suspension_regen.config import Config
from suspension_regen.files import new_directory
from suspension_regen.metrics import uniform_profile
from suspension_regen.model import iso8608


def _figure(rows: int = 1):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(rows, 1, figsize=(8.0, 2.8 * rows), sharex=rows > 1, squeeze=False)
    return plt, figure, axes[:, 0]


def _save(plt, figure, path: Path) -> None:
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def write_run_plots(trace: Mapping[str, np.ndarray], config: Config, directory: Path) -> list[Path]:
    """Write the plots into ``directory`` (new or empty), whole or not at all; returns the files."""
    if directory.exists() and not (directory.is_dir() and not any(directory.iterdir())):
        raise FileExistsError(
            f"{directory}: already exists and is not an empty directory; choose a new one"
        )
    with new_directory(directory) as staging:
        names = _plot_all(trace, config, staging)
    return [directory / name for name in names]


def _plot_all(trace: Mapping[str, np.ndarray], config: Config, out: Path) -> list[str]:
    time_s = trace["time_s"]
    names = []
    plt, figure, (body, wheel) = _figure(2)
    body.plot(time_s, trace["body_accel_mps2"], linewidth=0.6)
    body.set_ylabel("body accel (m/s^2)")
    wheel.plot(time_s, trace["wheel_accel_mps2"], linewidth=0.6, color="tab:orange")
    wheel.set_ylabel("wheel accel (m/s^2)")
    wheel.set_xlabel("time (s)")
    body.set_title(f"{config['active_controller.mode']}, {config['road_profile.profile']} road")
    _save(plt, figure, out / "accelerations.png")
    names.append("accelerations.png")
    if "bus_current_a" in trace:
        plt, figure, (current,) = _figure()
        current.plot(time_s, trace["bus_current_a"], linewidth=0.6)
        current.set_ylabel("bus current (A)")
        current.set_xlabel("time (s)")
        current.axhline(0.0, color="grey", linewidth=0.6)
        _save(plt, figure, out / "current.png")
        names.append("current.png")
        plt, figure, (voltage, energy) = _figure(2)
        voltage.plot(time_s, trace["capacitor_voltage_v"], linewidth=0.8)
        voltage.set_ylabel("capacitor voltage (V)")
        energy.plot(
            time_s,
            0.5 * config["rectifier_supercap.capacitance_f"] * trace["capacitor_voltage_v"] ** 2,
            linewidth=0.8,
            color="tab:green",
        )
        energy.set_ylabel("stored energy (J)")
        energy.set_xlabel("time (s)")
        _save(plt, figure, out / "storage.png")
        names.append("storage.png")
    profile = uniform_profile(trace)
    if profile is not None and profile[0].size >= 64:
        heights, spacing = profile
        n, psd = signal.welch(
            heights, fs=1.0 / spacing, nperseg=min(4096, heights.size // 4), detrend="linear"
        )
        plt, figure, (axes,) = _figure()
        keep = n > 0.0
        axes.loglog(n[keep], psd[keep], linewidth=0.8, color="black", label="road driven")
        lines = np.array([n[keep][0], n[keep][-1]])
        for letter, grade in iso8608.GRADES.items():
            n0 = iso8608.REFERENCE_SPATIAL_FREQUENCY_PER_M
            axes.loglog(
                lines,
                grade.nominal_m3 * (lines / n0) ** -iso8608.WAVINESS,
                linewidth=0.6,
                linestyle="--",
                label=f"ISO 8608 {letter}",
            )
        axes.set_xlabel("spatial frequency n (1/m)")
        axes.set_ylabel("Gq(n) (m^3)")
        axes.legend(fontsize=6, ncol=3)
        _save(plt, figure, out / "road_psd.png")
        names.append("road_psd.png")
    return names


def pareto_plot(
    study: Any, front: Sequence[Any], names: Sequence[str], constraint: str, path: Path
) -> None:
    """Every finished design of a two-objective study (feasible and not) and its Pareto front,
    as a PNG written whole at ``path``."""
    import os

    from optuna.trial import TrialState

    plt, figure, axes = _figure()
    axis = axes[0]
    trials = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    feasible = [t for t in trials if max(t.constraints.values(), default=1.0) <= 0.0]
    infeasible = [t for t in trials if max(t.constraints.values(), default=1.0) > 0.0]
    for group, style, label in (
        (infeasible, {"color": "0.7", "marker": "x"}, f"infeasible ({constraint} > 0)"),
        (feasible, {"color": "tab:blue", "marker": "o", "alpha": 0.5}, "feasible"),
    ):
        if group:
            axis.scatter(
                [t.values[0] for t in group],
                [t.values[1] for t in group],
                s=14,
                label=label,
                **style,
            )
    if front:
        axis.plot(
            [t.values[0] for t in front],
            [t.values[1] for t in front],
            "o-",
            color="tab:red",
            label="Pareto front",
        )
    axis.set_xlabel(names[0])
    axis.set_ylabel(names[1])
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best", fontsize=8)
    staging = path.with_name(f".{path.name}.partial.png")
    _save(plt, figure, staging)
    os.replace(staging, path)
