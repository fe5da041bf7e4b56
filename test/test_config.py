"""Params files, overrides and validation: every bad input names the key, the value and what is
allowed.
"""

import math
import re
import textwrap

import pytest
import yaml

from suspension_regen.config import (
    SCHEMA,
    SPECS,
    check_value,
    default_config_path,
    load_params_file,
    parse_override,
    resolve,
)
from suspension_regen.errors import ConfigError


def write(tmp_path, text, name="run.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_default_config_is_valid_and_complete():
    config = resolve()
    assert set(config.values) == set(SPECS)
    document = yaml.safe_load(default_config_path().read_text())
    assert set(document) >= {"/**", "/**/road_profile", "/**/quarter_car", "/**/active_controller"}


def test_every_default_passes_its_own_check():
    for spec in SCHEMA:
        assert check_value(spec, spec.default) == spec.default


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


def test_cross_key_checks():
    with pytest.raises(
        ConfigError,
        match=(
            r"road_profile.sine_frequency_hz: 300.0 Hz is not below half of sim.rate_hz \(250 Hz\)"
        ),
    ):
        resolve(None, ["sim.rate_hz=500.0", "road_profile.sine_frequency_hz=300.0"])
    with pytest.raises(ConfigError, match="segments disagree in number"):
        resolve(None, ["road_profile.segment_grades=[A, B]"])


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


def test_duration_override_is_checked():
    assert resolve(None, duration_s=5.0)["sim.duration_s"] == 5.0
    with pytest.raises(ConfigError, match=r"sim\.duration_s"):
        resolve(None, duration_s=math.inf)


def _bad_values(spec):
    """A wrong-typed value for every key, and one beyond each bound or outside the choices."""
    kind = spec.kind
    wrong = "text" if kind is not str else 1.5
    yield ([wrong] if spec.is_list else wrong), "has the wrong type"
    if spec.choices is not None:
        yield (
            (["no_such_choice"] if spec.is_list else "no_such_choice"),
            "is not allowed; expected one of",
        )
    for bound, step in ((spec.maximum, 1.0), (spec.minimum, -1.0)):
        if bound is not None:
            value = kind(bound + step * max(1.0, abs(bound)))
            yield ([value] if spec.is_list else value), "is out of range"


@pytest.mark.parametrize("spec", SCHEMA, ids=lambda spec: spec.key)
def test_every_key_refuses_bad_values_by_name(spec):
    for value, says in _bad_values(spec):
        with pytest.raises(ConfigError, match=re.escape(spec.key)) as caught:
            check_value(spec, value)
        assert says in str(caught.value)


def test_a_digital_controller_is_checked_for_stability_at_its_own_sample_rate():
    """A skyhook gain the 1 kHz exchange closes stably becomes unstable when the controller holds
    its command for 10 ms: the check names the controller's rate, not the exchange's."""
    stiff = [
        "active_controller.mode=active_skyhook",
        "active_controller.skyhook_damping_n_s_per_m=100000",
    ]
    resolve(None, [*stiff, "sim.rate_hz=1000"], 1.0)
    with pytest.raises(
        ConfigError, match=r"^active_controller\.sample_rate_hz: at 100 Hz"
    ) as caught:
        resolve(None, [*stiff, "sim.rate_hz=1000", "active_controller.sample_rate_hz=100"], 1.0)
    assert "it needs active_controller.sample_rate_hz >= " in str(caught.value)


def test_a_controller_faster_than_the_exchange_is_checked_at_the_exchanges_rate():
    """The default 1 kHz controller on a 100 Hz exchange samples every step: the loop's rate is
    the exchange's, and the check names ``sim.rate_hz``."""
    stiff = [
        "active_controller.mode=active_skyhook",
        "active_controller.skyhook_damping_n_s_per_m=100000",
    ]
    with pytest.raises(ConfigError, match=r"^sim\.rate_hz: at 100 Hz") as caught:
        resolve(None, [*stiff, "sim.rate_hz=100"], 1.0)
    assert "it needs sim.rate_hz >= " in str(caught.value)
