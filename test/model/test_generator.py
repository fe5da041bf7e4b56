"""Three-phase PM generator on the diode bridge: energy identity, threshold, waveforms, mean
value.
"""

import math
from typing import Any

import numpy as np
import pytest

from suspension_regen.model.generator import (
    ElectricalTally,
    Generator,
    GeneratorParameters,
    trapezoid,
)


def machine(**changes: Any) -> Generator:
    values: dict[str, Any] = {
        "emf_constant_v_s_per_rad": 0.28,
        "pole_pairs": 4,
        "phase_resistance_ohm": 2.0,
        "phase_inductance_h": 0.1,
        "diode_forward_drop_v": 0.7,
    }
    values.update(changes)
    return Generator(GeneratorParameters(**values))


def spin(generator, speed, seconds, source_v, source_ohm, substeps_per_period=24):
    tally = ElectricalTally()
    h = 2 * math.pi / (generator.params.pole_pairs * abs(speed) * substeps_per_period)
    angle = 0.0
    for _ in range(int(seconds / h)):
        generator.substep(
            generator.params.pole_pairs * (angle + 0.5 * speed * h),
            speed,
            h,
            source_v,
            source_ohm,
            tally,
        )
        angle += speed * h
    return tally


@pytest.mark.parametrize("shape", ["sinusoidal", "trapezoidal"])
@pytest.mark.parametrize(("source_v", "source_ohm"), [(0.0, 50.0), (12.0, 0.05), (30.0, 1.0)])
def test_emf_work_is_exactly_copper_diode_magnetic_and_dc(shape, source_v, source_ohm):
    generator = machine(emf_shape=shape)
    tally = spin(generator, 150.0, 0.5, source_v, source_ohm)
    stored = 0.5 * generator.params.phase_inductance_h * sum(i * i for i in generator.currents_a)
    assert tally.emf_j > 0.0
    assert tally.magnetic_j == pytest.approx(stored, rel=1e-9, abs=1e-12)
    accounted = (
        tally.copper_j + tally.diode_j + tally.magnetic_j + tally.dc_energy_j + tally.commutation_j
    )
    assert accounted == pytest.approx(tally.emf_j, rel=1e-9)
    assert tally.commutation_j < 1e-3 * tally.emf_j


def test_no_current_until_line_emf_exceeds_bus_plus_two_drops():
    k = 0.28
    threshold_speed = (12.0 + 1.4) / (math.sqrt(3) * k)
    below = spin(machine(), 0.97 * threshold_speed, 0.2, 12.0, 0.05)
    above = spin(machine(), 1.1 * threshold_speed, 0.2, 12.0, 0.05)
    assert below.emf_j == 0.0 and below.dc_charge_c == 0.0
    assert above.dc_charge_c > 0.0
    assert machine().is_idle(0.97 * threshold_speed, 12.0)
    assert not machine().is_idle(1.03 * threshold_speed, 12.0)


def test_inductance_limits_current_at_high_electrical_frequency():
    """With reactance dominant the DC current saturates instead of growing with speed."""
    low_l = [
        spin(machine(phase_inductance_h=1e-4), w, 0.3, 0.0, 50.0).dc_charge_c / 0.3
        for w in (100.0, 200.0)
    ]
    high_l = [
        spin(machine(phase_inductance_h=0.2), w, 0.3, 0.0, 50.0).dc_charge_c / 0.3
        for w in (100.0, 200.0)
    ]
    assert low_l[1] / low_l[0] == pytest.approx(2.0, rel=0.05)
    assert high_l[1] / high_l[0] < 1.5


def test_resistive_bridge_matches_the_six_pulse_mean_output():
    """L -> 0 on a resistive load: mean DC voltage is 3 sqrt(3)/pi E_peak less the drops (within
    ripple effects).
    """
    generator = machine(
        phase_inductance_h=1e-6, phase_resistance_ohm=1e-3, diode_forward_drop_v=0.0
    )
    speed, load = 100.0, 50.0
    tally = spin(generator, speed, 0.5, 0.0, load, substeps_per_period=240)
    mean_voltage = load * tally.dc_charge_c / 0.5
    assert mean_voltage == pytest.approx(3 * math.sqrt(3) / math.pi * 0.28 * speed, rel=0.01)


def test_mean_value_model_balances_and_drops_with_commutation():
    generator = machine(electrical_model="mean_value")
    tally = ElectricalTally()
    generator.substep(0.0, 200.0, 0.01, 12.0, 0.05, tally)
    assert tally.emf_j == pytest.approx(
        tally.copper_j + tally.diode_j + tally.dc_energy_j, rel=1e-12
    )
    no_l = ElectricalTally()
    machine(electrical_model="mean_value", phase_inductance_h=0.0).substep(
        0.0, 200.0, 0.01, 12.0, 0.05, no_l
    )
    assert tally.dc_charge_c < no_l.dc_charge_c


def test_trapezoid_shape():
    degrees = np.arange(0, 360, 15)
    values = [trapezoid(math.radians(d)) for d in degrees]
    assert np.allclose(values[2:11], 1.0)
    assert np.allclose(values[14:23], -1.0)
    assert trapezoid(0.0) == 0.0 and trapezoid(math.pi) == pytest.approx(0.0, abs=1e-12)


def test_unknown_shape_and_model_are_refused():
    with pytest.raises(ValueError, match="EMF shape"):
        machine(emf_shape="square")
    with pytest.raises(ValueError, match="electrical model"):
        machine(electrical_model="magic")
