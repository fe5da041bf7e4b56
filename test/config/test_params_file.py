"""Params files and ``--set`` overrides: round trips, ROS node names as sections, and every bad
file or override named with the key, the value and what is allowed."""

import textwrap

import pytest
import yaml

from suspension_regen.config import load_params_file, parse_override, resolve
from suspension_regen.errors import ConfigError


def write(tmp_path, text, name="run.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_params_file_round_trips(tmp_path):
    config = resolve(None, ["road_profile.grade=D", "sim.rate_hz=500"])
    path = write(tmp_path, yaml.safe_dump(config.to_params_file()))
    again = resolve(path)
    assert again.values == config.values


def test_node_sections_may_be_written_as_ros_names(tmp_path):
    path = write(
        tmp_path,
        """
        /road_profile:
          ros__parameters:
            grade: E
        /**/quarter_car:
          ros__parameters:
            body_mass_kg: 400.0
    """,
    )
    config = resolve(path)
    assert config["road_profile.grade"] == "E"
    assert config["quarter_car.body_mass_kg"] == 400.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "road_profile:\n  ros__parameters:\n    speed_kmh: 250\n",
            (
                r"road_profile.speed_kmh: int 250 has the wrong type; expected a float in \[0.1,"
                r" 250\] \(write 250.0\)"
            ),
        ),
        (
            "road_profile:\n  ros__parameters:\n    grade: Z\n",
            r"road_profile.grade: 'Z' is not allowed; expected one of A, B, C, D, E, F, G, H",
        ),
        (
            "road_profile:\n  ros__parameters:\n    speed_kmh: .nan\n",
            r"road_profile.speed_kmh: nan is not a finite number",
        ),
        (
            "quarter_car:\n  ros__parameters:\n    body_mass_kg: .inf\n",
            r"quarter_car.body_mass_kg: inf is not a finite number",
        ),
        (
            "quarter_car:\n  ros__parameters:\n    body_mass_kg: -3.0\n",
            r"quarter_car.body_mass_kg: -3.0 is out of range; expected a float in \[10, 5000\]",
        ),
        (
            "quarter_car:\n  ros__parameters:\n    body_mas_kg: 300.0\n",
            r"unknown key 'quarter_car.body_mas_kg'; allowed: quarter_car.body_mass_kg",
        ),
        (
            "road_profile:\n  ros__parameters:\n    seed: 1.5\n",
            r"road_profile.seed: float 1.5 has the wrong type; expected an integer",
        ),
        (
            "road_profile:\n  ros__parameters:\n    segment_grades: [B, X]\n",
            r"road_profile.segment_grades\[1\]: 'X' is not allowed",
        ),
        (
            "road_profile:\n  ros__parameters:\n    segment_lengths_m: []\n",
            r"road_profile.segment_lengths_m: list \[\] is not allowed; expected a list of floats",
        ),
        (
            "wheel_node:\n  ros__parameters:\n    x: 1.0\n",
            r"unknown node section 'wheel_node'; allowed: /\*\*, road_profile",
        ),
        (
            "road_profile:\n  grade: B\n",
            r"section 'road_profile' must hold exactly one mapping, 'ros__parameters'",
        ),
        (
            "/**:\n  ros__parameters:\n    sim:\n      rate: 10.0\n",
            r"unknown key 'sim.rate'; allowed: sim.rate_hz, sim.duration_s",
        ),
        (
            "road_profile:\n  ros__parameters:\n    sim:\n      rate_hz: 10.0\n",
            r"unknown key 'road_profile.sim.rate_hz'",
        ),
        (
            "active_controller:\n  ros__parameters:\n    mode: turbo\n",
            r"active_controller.mode: 'turbo' is not allowed; expected one of passive",
        ),
        ("- just\n- a list\n", r"expected a mapping of node names to 'ros__parameters', got list"),
    ],
)
def test_bad_file_values_are_named(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError, match=message) as caught:
        resolve(path)
    assert str(path) in str(caught.value)


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="config file not found"):
        load_params_file(tmp_path / "absent.yaml")
    with pytest.raises(ConfigError, match=r"malformed YAML at line \d+"):
        load_params_file(write(tmp_path, "road_profile:\n  ros__parameters: [unclosed\n"))
    with pytest.raises(ConfigError, match="cannot read config file"):
        load_params_file(tmp_path)


def test_overrides_parse_yaml_and_widen_integers():
    assert parse_override("road_profile.speed_kmh=72") == ("road_profile.speed_kmh", 72.0)
    assert parse_override("road_profile.segment_speeds_kmh=[30, 50.5]") == (
        "road_profile.segment_speeds_kmh",
        [30.0, 50.5],
    )
    assert parse_override("road_profile.seed=42") == ("road_profile.seed", 42)
    assert parse_override("road_profile.grade=C") == ("road_profile.grade", "C")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("road_profile.grade", "expected KEY=VALUE"),
        ("road_profile.colour=red", "unknown key 'road_profile.colour'"),
        ("road_profile.speed_kmh=fast", "road_profile.speed_kmh: str 'fast' has the wrong type"),
        ("road_profile.speed_kmh=nan", "road_profile.speed_kmh: nan is not a finite number"),
        ("road_profile.speed_kmh=-inf", "road_profile.speed_kmh: -inf is not a finite number"),
        ("road_profile.seed=-1", r"road_profile.seed: -1 is out of range"),
        ("nonsense=1", "unknown key 'nonsense'"),
    ],
)
def test_bad_overrides_are_named(text, message):
    with pytest.raises(ConfigError, match=message):
        parse_override(text)
