"""Every command the parser offers has its handler, and every handler its command."""

from conftest import cli, refused_in_one_line

from suspension_regen.cli.main import HANDLERS, build_parser


def test_every_command_has_a_handler_and_every_handler_a_command():
    parser = build_parser()
    (commands,) = [a for a in parser._actions if a.dest == "command"]
    assert commands.choices is not None
    offered = set(commands.choices)
    assert offered - {"foxglove"} == set(HANDLERS)  # foxglove goes to the bridge's own parser


def test_a_command_without_its_arguments_is_refused_in_one_line(capsys):
    line = refused_in_one_line(capsys, "sweep")
    assert "sweep" in line and "(see --help)" in line


def test_unknown_command_and_missing_command():
    assert cli("fly").returncode == 2
    assert cli().returncode == 2
