"""Supercapacitor bus: Thevenin view, charging, leakage, rated voltage, energy split."""

import math

import pytest

from suspension_regen.model.rectifier_supercap import RectifierSupercap, RectifierSupercapParameters


def bus(**changes):
    values = {
        "capacitance_f": 10.0,
        "esr_ohm": 0.05,
        "leakage_resistance_ohm": 1e4,
        "rated_voltage_v": 16.0,
        "initial_voltage_v": 12.0,
        "load_resistance_ohm": 100.0,
    }
    values.update(changes)
    return RectifierSupercap(RectifierSupercapParameters(**values), 0.001)


def test_load_alone_without_capacitor():
    storage = bus(capacitance_f=0.0, load_resistance_ohm=50.0)
    assert storage.thevenin() == (0.0, 50.0)
    step = storage.step(0.5e-3, 0.25e-3)
    assert step.load_j == pytest.approx(50.0 * 0.25e-3)
    assert step.terminal_voltage_v == pytest.approx(25.0)


def test_constant_current_charges_and_energy_splits():
    storage = bus()
    current, steps = 2.0, 5000
    delivered = 0.0
    start = storage.stored_energy_j
    for _ in range(steps):
        source_v, source_ohm = storage.thevenin()
        delivered += source_v * current * 0.001 + source_ohm * current**2 * 0.001
        storage.step(current * 0.001, current**2 * 0.001)
    ledger = storage.ledger
    assert ledger.stored_change_j == pytest.approx(storage.stored_energy_j - start, rel=1e-12)
    split = (
        ledger.load_j + ledger.esr_j + ledger.leakage_j + ledger.shunt_j + ledger.stored_change_j
    )
    assert split == pytest.approx(delivered, rel=1e-4)
    expected_rise = (current - 12.0 / 100.0) * 5.0 / 10.0
    assert storage.capacitor_voltage_v - 12.0 == pytest.approx(expected_rise, rel=0.02)


def test_self_discharge_through_load_and_leakage():
    storage = bus(load_resistance_ohm=1e9)
    for _ in range(10000):
        storage.step(0.0, 0.0)
    tau = 10.0 / (1.0 / (1e9 + 0.05) + 1.0 / 1e4)
    assert storage.capacitor_voltage_v == pytest.approx(12.0 * math.exp(-10.0 / tau), rel=1e-6)
    assert storage.ledger.leakage_j == pytest.approx(
        0.5 * 10.0 * (12.0**2 - storage.capacitor_voltage_v**2), rel=1e-3
    )


def test_never_exceeds_rated_voltage_and_counts_the_shunt():
    storage = bus(initial_voltage_v=15.9)
    for _ in range(2000):
        step = storage.step(50.0 * 0.001, 2500.0 * 0.001)
        assert step.capacitor_voltage_v <= 16.0
    assert storage.capacitor_voltage_v == 16.0
    assert storage.ledger.shunt_j > 0.0


def test_initial_above_rated_is_refused():
    with pytest.raises(ValueError, match="above the rated voltage"):
        bus(initial_voltage_v=20.0)
