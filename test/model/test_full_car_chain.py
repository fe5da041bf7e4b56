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


@pytest.mark.parametrize("storage_bus", ["own", "shared"])
def test_the_pipelined_full_car_gives_the_sequential_ones_physics(tmp_path, storage_bus):
    """On the shipped full car's road (grade B, no stop met), each corner stepping from its
    prediction corrected with all four forces gives the sequential exchange's figures: every
    corner's, the car's and the body's within 0.05 %, with one bus per corner or one shared."""
    from suspension_regen.config import default_config_path
    from suspension_regen.vehicle import load_vehicle, simulate_vehicle

    text = default_config_path("full_car.yaml").read_text()
    if storage_bus == "shared":
        text = text.replace("\nvehicle:\n", "\nvehicle:\n  storage_bus: shared\n", 1)
        assert "storage_bus: shared" in text
    path = tmp_path / "car.yaml"
    path.write_text(text)
    sequential = simulate_vehicle(load_vehicle(path, [], 3.0)).metrics
    pipelined = simulate_vehicle(load_vehicle(path, ["sim.exchange=pipelined"], 3.0)).metrics
    assert set(pipelined) == set(sequential)
    compared = 0
    for key, value in sequential.items():
        if isinstance(value, float) and "balance" not in key and abs(value) > 1e-9:
            assert pipelined[key] == pytest.approx(value, rel=5e-4), key
            compared += 1
    assert compared > 40
    assert pipelined["front_left.harvested_energy_j"] != sequential["front_left.harvested_energy_j"]
