"""The paper's bench test (section 5, Table 2): a sine stroke imposed on the linkage.

The rig's crank drives the suspension travel directly, ``A sin(2 pi f t)`` with ``A =
road_profile.sine_amplitude_m``; the generator feeds the bus of ``rectifier_supercap``
(on the paper's bench: no capacitor, a 50 ohm load). Per frequency the run lasts
``BENCH_CYCLES`` periods and the peaks are taken over the last ``MEASURED_CYCLES``,
when the rotor's start-up has died out, from the bus current resolved within each
exchange step: peak current, ``U = I R_L`` and ``P = U^2 / R_L`` as the paper measured.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from importlib import resources

from suspension_regen.blocks import build_linkage_generator, build_rectifier_supercap, period_s
from suspension_regen.config import Config

BENCH_CYCLES = 6
MEASURED_CYCLES = 3


@dataclass(frozen=True)
class BenchPoint:
    """Peak load current, voltage and power at one excitation frequency."""

    excitation_hz: float
    max_current_a: float
    max_voltage_v: float
    max_power_w: float
    mean_power_w: float
    mechanical_power_w: float


def paper_table2() -> list[dict[str, float]]:
    """Rows of the paper's Table 2 (shipped as package data)."""
    text = resources.files("suspension_regen.data").joinpath("bench_table2.csv").read_text()
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    return [{key: float(value) for key, value in row.items()} for row in rows]


def run_bench_point(config: Config, excitation_hz: float) -> BenchPoint:
    """Drive the linkage with the bench's sine stroke at ``excitation_hz`` and measure the load."""
    linkage_generator = build_linkage_generator(config, strut_mass=math.inf)
    storage = build_rectifier_supercap(config)
    load_ohm = config["rectifier_supercap.load_resistance_ohm"]
    amplitude = config["road_profile.sine_amplitude_m"]
    dt = period_s(config)
    omega = 2.0 * math.pi * excitation_hz
    steps = round(BENCH_CYCLES / excitation_hz / dt)
    measured_from = steps - round(MEASURED_CYCLES / excitation_hz / dt)
    peak_current = energy_to_load = mechanical = 0.0
    for index in range(steps):
        t = index * dt
        source_v, source_ohm = storage.thevenin()
        phase = omega * t
        step = linkage_generator.step(
            amplitude * math.sin(phase),
            amplitude * omega * math.cos(phase),
            -amplitude * omega * omega * math.sin(phase),
            source_v,
            source_ohm,
        )
        bus = storage.step(step.dc_charge_c, step.dc_square_a2s)
        if index >= measured_from:
            load_current = (source_v + source_ohm * step.dc_peak_current_a) / load_ohm
            peak_current = max(peak_current, load_current)
            energy_to_load += bus.load_j
            mechanical += step.mechanical_energy_j
    measured_s = (steps - measured_from) * dt
    peak_voltage = peak_current * load_ohm
    return BenchPoint(
        excitation_hz,
        peak_current,
        peak_voltage,
        peak_voltage**2 / load_ohm,
        energy_to_load / measured_s,
        mechanical / measured_s,
    )
