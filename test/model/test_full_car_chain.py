"""The full car's compiled loop against the full car stepped in Python: every metric of the
reference drives (``test/make_reference_traces.py``, written by the Python loop before the
compiled one) to 1e-9, and on a rough road both the compiled free-phase steps and the plant's
phased advance at work."""

import json
import math

import pytest
from make_reference_traces import FULL_CAR_OUT, full_car_metrics

from suspension_regen.model.full_car import FullCar

TOLERANCE = 1e-9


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
                assert now == pytest.approx(value, rel=TOLERANCE, abs=1e-12), (drive, name)
            else:
                assert now == value, (drive, name)


def test_a_rough_road_takes_both_the_compiled_steps_and_the_phased_advance(monkeypatch, tmp_path):
    from suspension_regen.config import default_config_path
    from suspension_regen.vehicle import load_vehicle, simulate_vehicle

    phased = []
    advance = FullCar.advance

    def counted(self, *arguments):
        phased.append(1)
        return advance(self, *arguments)

    monkeypatch.setattr(FullCar, "advance", counted)
    steps = 2000
    rough = ["road_profile.grade=C", "road_profile.speed_kmh=40"]
    simulate_vehicle(load_vehicle(default_config_path("full_car.yaml"), rough, steps / 1000.0))
    assert 0 < len(phased) < steps
