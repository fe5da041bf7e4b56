"""Six-diode bridge: conduction threshold, exact solution, complementarity; mean-value formula."""

import itertools
import math

import numpy as np
import pytest

from suspension_regen.model.rectifier import (
    firing_factor,
    mean_value_dc_current_a,
    solve_bridge,
    solve_pattern,
)


def test_nothing_flows_below_bus_plus_two_drops():
    emf = (5.0, -2.0, -3.0)
    assert solve_bridge(*emf, 1.0, 0.7, 6.7, 0.1)[:4] == (0.0, 0.0, 0.0, 0.0)
    assert solve_bridge(*emf, 1.0, 0.7, 6.5, 0.1)[3] > 0.0


def test_two_phase_conduction_closed_form():
    i0, i1, i2, dc_current, dc_voltage, positive, negative = solve_bridge(
        10.0, 0.0, -10.0, 2.0, 0.5, 12.0, 1.0
    )
    assert dc_current == pytest.approx((20.0 - 12.0 - 1.0) / (4.0 + 1.0))
    assert i0 + i1 + i2 == pytest.approx(0.0, abs=1e-12)
    assert dc_voltage == pytest.approx(12.0 + dc_current)
    assert (positive, negative) == (1, 4)


def _is_consistent(
    emf: tuple[float, float, float], resistance, drop, source_v, source_ohm, positive, negative
):
    *currents, dc_current, u, star = solve_pattern(
        *emf, resistance, drop, source_v, source_ohm, positive, negative
    )
    for k in range(3):
        terminal = emf[k] + star - resistance * currents[k]
        if positive >> k & 1:
            if currents[k] <= 0 or abs(terminal - (u + drop)) > 1e-9:
                return None
        elif negative >> k & 1:
            if currents[k] >= 0 or abs(terminal + drop) > 1e-9:
                return None
        elif not (-drop - 1e-9 <= terminal <= u + drop + 1e-9):
            return None
    if abs(sum(currents)) < 1e-9 and abs(u - source_v - source_ohm * dc_current) < 1e-9:
        return currents
    return None


def test_solution_is_the_unique_consistent_conduction_pattern():
    """Against brute force over every conduction pattern, on random bridges."""
    rng = np.random.default_rng(0)
    for _ in range(300):
        e0, e1, e2 = rng.normal(0.0, 20.0, 3).tolist()
        emf = (e0, e1, e2)
        resistance, drop = rng.uniform(0.1, 10.0), rng.uniform(0.0, 1.0)
        source_v, source_ohm = rng.uniform(0.0, 30.0), rng.uniform(0.0, 5.0)
        valid = []
        for positive_count in (1, 2):
            for positive in itertools.combinations(range(3), positive_count):
                rest = [k for k in range(3) if k not in positive]
                for negative_count in range(1, len(rest) + 1):
                    for negative in itertools.combinations(rest, negative_count):
                        masks = sum(1 << k for k in positive), sum(1 << k for k in negative)
                        currents = _is_consistent(
                            emf, resistance, drop, source_v, source_ohm, *masks
                        )
                        if currents is not None:
                            valid.append(currents)
        solution = solve_bridge(*emf, resistance, drop, source_v, source_ohm)
        if not valid:
            assert solution[3] == 0.0
        else:
            assert len(valid) == 1
            assert np.allclose(solution[:3], valid[0], atol=1e-9)


def test_firing_factor_follows_the_papers_two_branches():
    assert firing_factor(0.0) == 1.0
    at_60 = math.radians(60)
    assert firing_factor(at_60) == pytest.approx(0.5)
    assert firing_factor(at_60 + 1e-9) == pytest.approx(0.5, abs=1e-8)
    assert firing_factor(math.radians(90)) == pytest.approx(1 + math.cos(math.radians(150)))
    assert firing_factor(math.radians(120)) == pytest.approx(0.0, abs=1e-12)


def test_mean_value_current():
    assert mean_value_dc_current_a(30.0, 1.0, 3.0, 0.5, 20.0, 1.0) == pytest.approx(
        (30 - 1 - 20) / (2 + 3 + 1)
    )
    assert mean_value_dc_current_a(20.0, 1.0, 3.0, 0.5, 20.0, 1.0) == 0.0
