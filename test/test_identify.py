"""The fit of the prototype's unknown parameters to Table 2: from a neutral start it lands on the
values the shipped prototype holds, and the car carries the identified generator."""

import pytest
import yaml

from suspension_regen.config import default_config_path, resolve
from suspension_regen.identify import identify, with_values

PROTOTYPE = default_config_path("prototype.yaml")


@pytest.mark.slow
def test_prototype_values_come_from_identify():
    """From a neutral start the least-squares fit lands on the values config/prototype.yaml
    holds.
    """
    shipped = resolve(PROTOTYPE)
    start = with_values(
        shipped,
        {
            "linkage_generator.emf_constant_v_s_per_rad": 0.15,
            "linkage_generator.phase_inductance_h": 0.03,
        },
    )
    keys = ["linkage_generator.emf_constant_v_s_per_rad", "linkage_generator.phase_inductance_h"]
    result = identify(start, keys)
    for key in keys:
        assert result.values[key] == pytest.approx(shipped[key], rel=0.02)
    assert result.rms_relative_error < 0.02


def test_car_default_carries_the_identified_generator():
    car = yaml.safe_load(default_config_path().read_text())["/**/linkage_generator"][
        "ros__parameters"
    ]
    bench = yaml.safe_load(PROTOTYPE.read_text())["/**/linkage_generator"]["ros__parameters"]
    for key in (
        "emf_constant_v_s_per_rad",
        "phase_inductance_h",
        "phase_resistance_ohm",
        "pole_pairs",
        "gear_ratio",
        "rotor_inertia_kg_m2",
    ):
        assert car[key] == bench[key], key
