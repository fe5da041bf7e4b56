"""The rectifier, the supercapacitor bus and its load."""

from __future__ import annotations

from suspension_regen.config.parameter import ParameterSpec

SECTION: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "rectifier_supercap.capacitance_f",
        10.0,
        "F",
        "Supercapacitor capacitance; 0 means no storage (the load alone, as on the bench).",
        0.0,
        1.0e5,
    ),
    ParameterSpec(
        "rectifier_supercap.esr_ohm",
        0.05,
        "ohm",
        "Equivalent series resistance of the supercapacitor.",
        1.0e-6,
        100.0,
    ),
    ParameterSpec(
        "rectifier_supercap.leakage_resistance_ohm",
        1.0e4,
        "ohm",
        "Self-discharge (leakage) resistance across the capacitor.",
        1.0,
        1.0e12,
    ),
    ParameterSpec(
        "rectifier_supercap.rated_voltage_v",
        48.0,
        "V",
        "Rated voltage the capacitor never exceeds; charge beyond it is shunted.",
        1.0,
        1000.0,
    ),
    ParameterSpec(
        "rectifier_supercap.initial_voltage_v",
        46.0,
        "V",
        "Capacitor voltage at the start of a run.",
        0.0,
        1000.0,
    ),
    ParameterSpec(
        "rectifier_supercap.load_resistance_ohm",
        1000.0,
        "ohm",
        "Resistive load across the bus (the consumers; 50 ohm on the paper's bench).",
        0.01,
        1.0e9,
    ),
)
