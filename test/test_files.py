"""Outputs are written whole or not at all, and never replace what exists."""

import pytest

from suspension_regen.files import new_directory, new_file


def test_a_directory_appears_only_when_its_block_ends_well(tmp_path):
    destination = tmp_path / "out"
    with new_directory(destination) as staging:
        (staging / "a.txt").write_text("a")
        assert not destination.exists()
    assert (destination / "a.txt").read_text() == "a"
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_a_failed_block_leaves_no_directory_and_no_staging(tmp_path):
    destination = tmp_path / "out"
    with pytest.raises(RuntimeError), new_directory(destination) as staging:
        (staging / "a.txt").write_text("a")
        raise RuntimeError("half-way")
    assert list(tmp_path.iterdir()) == []


def test_an_empty_directory_is_replaced_and_a_full_one_kept(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    with new_directory(empty) as staging:
        (staging / "b.txt").write_text("b")
    assert (empty / "b.txt").is_file()
    with pytest.raises(OSError), new_directory(empty) as staging:
        (staging / "c.txt").write_text("c")
    assert sorted(p.name for p in empty.iterdir()) == ["b.txt"]


def test_a_file_never_replaces_one_that_appeared_meanwhile(tmp_path):
    destination = tmp_path / "plot.png"
    with pytest.raises(FileExistsError), new_file(destination) as staging:
        staging.write_text("new")
        destination.write_text("theirs")
    assert destination.read_text() == "theirs"
    assert [p.name for p in tmp_path.iterdir()] == ["plot.png"]
