"""The full car's compiled loop against the full car stepped in Python and numpy: every metric of
the reference drives (``test/make_reference_traces.py``, written by the Python loop before the
compiled one) to 1e-9, rough roads with their end stops and lift-off among them."""

import json
import math

import pytest
from make_reference_traces import FULL_CAR_OUT, full_car_metrics

TOLERANCE = 1e-9
AUDIT_FLOOR = 1e-11
"""The audit's relative error is a residual, the difference of energies a million times larger:
it is held to this absolute floor (its rounding), every other metric to ``TOLERANCE`` of itself.
The compiled plant's matrix exponentials round differently from scipy's in the last bits."""


@pytest.fixture(scope="module")
def current(tmp_path_factory):
    return full_car_metrics(tmp_path_factory.mktemp("full_car"))


def test_every_metric_of_the_reference_drives_is_unchanged(current):
    reference = json.loads(FULL_CAR_OUT.read_text())
    assert set(current) == set(reference)
    for drive, metrics in reference.items():
        assert set(current[drive]) == set(metrics), drive
        for name, value in metrics.items():
            now = current[drive][name]
            if isinstance(value, float) and math.isfinite(value):
                floor = AUDIT_FLOOR if name.endswith("energy_balance_error") else 1e-12
                assert now == pytest.approx(value, rel=TOLERANCE, abs=floor), (drive, name)
            else:
                assert now == value, (drive, name)
