"""A resolved config: the shipped default is valid and holds every key; a duration given on the
command line is checked as the key it overrides."""

import math

import pytest
import yaml

from suspension_regen.config import SPECS, default_config_path, resolve
from suspension_regen.errors import ConfigError


def test_default_config_is_valid_and_complete():
    config = resolve()
    assert set(config.values) == set(SPECS)
    document = yaml.safe_load(default_config_path().read_text())
    assert set(document) >= {"/**", "/**/road_profile", "/**/quarter_car", "/**/active_controller"}


def test_duration_override_is_checked():
    assert resolve(None, duration_s=5.0)["sim.duration_s"] == 5.0
    with pytest.raises(ConfigError, match=r"sim\.duration_s"):
        resolve(None, duration_s=math.inf)
