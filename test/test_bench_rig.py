"""The paper's bench test (Table 2): the prototype within ten percent of the table, its voltage
growing more slowly than the frequency because of the winding inductance."""

import itertools

import pytest

from suspension_regen.bench_rig import paper_table2, run_bench_point
from suspension_regen.config import default_config_path, resolve

PROTOTYPE = default_config_path("prototype.yaml")


def test_bench_reproduces_table_2_within_ten_percent():
    config = resolve(PROTOTYPE)
    for row in paper_table2():
        point = run_bench_point(config, row["excitation_hz"])
        assert point.max_current_a == pytest.approx(row["max_current_a"], rel=0.10)
        assert point.max_voltage_v == pytest.approx(row["max_voltage_v"], rel=0.10)
        assert point.max_power_w == pytest.approx(row["max_power_w"], rel=0.10)
        assert point.max_power_w == pytest.approx(point.max_voltage_v**2 / 50.0)


def test_bench_voltage_grows_more_slowly_than_frequency_and_between_table_points():
    config = resolve(PROTOTYPE)
    frequencies = [0.5, 0.83, 1.0, 1.16, 1.49, 1.82, 2.5]
    volts = [run_bench_point(config, f).max_voltage_v for f in frequencies]
    assert all(b > a for a, b in itertools.pairwise(volts))
    per_hz = [v / f for v, f in zip(volts, frequencies, strict=True)]
    assert all(b < a for a, b in itertools.pairwise(per_hz))
    assert volts[0] < volts[1] and volts[1] < volts[2] < volts[3]


def test_without_inductance_the_growth_is_nearly_linear():
    """The sublinear growth comes from the winding inductance, not from the fit."""
    config = resolve(PROTOTYPE, ["linkage_generator.phase_inductance_h=0.0"])
    low, high = (run_bench_point(config, f).max_voltage_v for f in (0.83, 1.82))
    assert high / low > 0.85 * 1.82 / 0.83
