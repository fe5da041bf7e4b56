"""A run's plots: written whole into a new directory or not at all, one PNG per signal group the
run has (the energy chain's only with it, the road's spatial PSD once the road is long enough)."""

import pytest

from suspension_regen.config import resolve
from suspension_regen.plots import write_run_plots
from suspension_regen.simulation import simulate


@pytest.mark.parametrize(
    ("mode", "names"),
    [
        ("passive", ["accelerations.png", "road_psd.png"]),
        ("energy_aware", ["accelerations.png", "current.png", "road_psd.png", "storage.png"]),
    ],
)
def test_each_signal_group_of_the_run_is_one_png(tmp_path, mode, names):
    config = resolve(None, [f"active_controller.mode={mode}"], 3.0)
    written = write_run_plots(simulate(config).trace, config, tmp_path / "plots")
    assert sorted(path.name for path in written) == names
    for path in written:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 5000
    assert sorted(path.name for path in (tmp_path / "plots").iterdir()) == names


def test_a_directory_holding_something_is_refused_and_kept(tmp_path):
    (tmp_path / "plots").mkdir()
    (tmp_path / "plots" / "mine.txt").write_text("keep")
    config = resolve(None, [], 0.5)
    with pytest.raises(FileExistsError, match="not an empty directory"):
        write_run_plots(simulate(config).trace, config, tmp_path / "plots")
    assert [path.name for path in (tmp_path / "plots").iterdir()] == ["mine.txt"]
