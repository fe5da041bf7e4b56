"""The implementation against the reference traces of ``test/make_reference_traces.py``: every
column of a fixed set of runs (passive, regen with each clutch, each controller mode, a variable
road, the mean-value bridge, the compliant linkage) and the bench rig's Table 2 points, to 1e-9 of
each column's largest magnitude.

A deliberate change of the physics regenerates the file (and says so in its commit); a rewrite
that should compute the same numbers must pass unchanged.

One difference of arithmetic is allowed for: the reference was made when the plant's steps that
change phase (reaching a stop, lifting off) took their matrix exponentials from scipy, and the
compiled plant computes them itself, which rounds differently in the last bits (the plant's columns
then differ by about 1e-11). The diode bridge's waveform is discontinuous in the rotor's speed:
that shifts its commutation instants and its phase currents, torque and peak bus current by up to
about 5e-9. Those columns are held to ``WAVEFORM_TOLERANCE``; every other column to ``TOLERANCE``.
"""

from pathlib import Path

import numpy as np
import pytest
from make_reference_traces import OUT, RUNS, traces

TOLERANCE = 1e-9
WAVEFORM_TOLERANCE = 2e-8
WAVEFORM_COLUMNS = frozenset(
    {
        "phase_current_a_a",
        "phase_current_b_a",
        "phase_current_c_a",
        "electromagnetic_torque_n_m",
        "dc_peak_current_a",
    }
)


@pytest.fixture(scope="module")
def current():
    return traces()


@pytest.fixture(scope="module")
def reference():
    with np.load(OUT) as stored:
        return {name: stored[name] for name in stored.files}


def test_the_reference_covers_every_run_and_column(current, reference):
    assert set(current) == set(reference)
    assert {name.split("/", 1)[0] for name in reference} == {*RUNS, "bench"}


@pytest.mark.parametrize("run", [*RUNS, "bench"])
def test_every_column_equals_the_reference(current, reference, run):
    for name in sorted(key for key in reference if key.startswith(f"{run}/")):
        expected, got = reference[name], current[name]
        assert got.shape == expected.shape, name
        scale = max(float(np.max(np.abs(expected))), 1e-300)
        worst = float(np.max(np.abs(got - expected))) / scale
        column = name.split("/", 1)[1]
        allowed = WAVEFORM_TOLERANCE if column in WAVEFORM_COLUMNS else TOLERANCE
        assert worst <= allowed, f"{name}: {worst:.2e} of its largest value"


def test_the_reference_file_is_small():
    assert Path(OUT).stat().st_size < 2_000_000
