"""Each argument validator takes what is allowed and refuses the rest with a line saying what is
allowed."""

import argparse
import math

import pytest

from suspension_regen.cli import arguments


@pytest.mark.parametrize(
    ("check", "good", "value"),
    [
        (arguments.port, "0", 0),
        (arguments.port, "65535", 65535),
        (arguments.count, "3", 3),
        (arguments.speed, "250", 250.0),
        (arguments.speeds, "10,60.5", [10.0, 60.5]),
        (arguments.frequencies, "0.5,100", [0.5, 100.0]),
        (arguments.gains, "0,1e6", [0.0, 1.0e6]),
        (arguments.rate, "0.25", 0.25),
        (arguments.positive_seconds, "1e-3", 1.0e-3),
        (arguments.namespace, "car/front_left", "/car/front_left"),
        (arguments.namespace, "/_a1/", "/_a1"),
        (arguments.key_list, " a.b , c.d ,", ["a.b", "c.d"]),
    ],
)
def test_what_is_allowed_is_taken(check, good, value):
    assert check(good) == value


@pytest.mark.parametrize(
    ("check", "bad", "says"),
    [
        (arguments.port, "65536", "port"),
        (arguments.port, "80.5", "port"),
        (arguments.count, "0", "whole number"),
        (arguments.speed, "0", "(0, 250] km/h"),
        (arguments.speed, "nan", "(0, 250] km/h"),
        (arguments.speeds, "fast", "speed in km/h"),
        (arguments.frequencies, "101", "(0, 100] Hz"),
        (arguments.gains, "-1", "[0, 1e6] N s/m"),
        (arguments.rate, "inf", "(0, 1000]"),
        (arguments.positive_seconds, "-2", "positive, finite number of seconds"),
        (arguments.namespace, "1car", "not a ROS namespace"),
        (arguments.namespace, "a//b", "not a ROS namespace"),
        (arguments.new_png, "plot.jpg", "not a .png"),
    ],
)
def test_what_is_not_allowed_is_refused_saying_what_is(check, bad, says):
    with pytest.raises(argparse.ArgumentTypeError) as refused:
        check(bad)
    assert says in str(refused.value) and repr(bad) in str(refused.value)


def test_paths_that_exist_are_refused(tmp_path):
    taken = tmp_path / "taken"
    taken.write_text("")
    for check in (arguments.fresh_bag, arguments.new_file_path, arguments.fresh_directory):
        with pytest.raises(argparse.ArgumentTypeError, match="already exists"):
            check(str(taken))
    empty = tmp_path / "empty"
    empty.mkdir()
    assert arguments.fresh_directory(str(empty)) == empty


def test_metrics_print_one_aligned_line_each(capsys):
    arguments.print_metrics({"a": 1.0 / 3.0, "longer_key": None, "n": 7}, as_json=False)
    lines = capsys.readouterr().out.splitlines()
    assert lines == ["a           0.333333", "longer_key  -", "n           7"]
    arguments.print_metrics({"x": math.pi}, as_json=True)
    assert capsys.readouterr().out == '{"x": 3.141592653589793}\n'
