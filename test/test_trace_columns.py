"""A run's trace columns: the plant's always, the energy chain's unless passive, each named
once."""

from suspension_regen.config import resolve
from suspension_regen.trace_columns import ENERGY_COLUMNS, PLANT_COLUMNS, trace_columns


def test_a_passive_run_records_the_plant_and_any_other_the_energy_chain_too():
    assert trace_columns(resolve(None, ["active_controller.mode=passive"])) == PLANT_COLUMNS
    assert trace_columns(resolve()) == PLANT_COLUMNS + ENERGY_COLUMNS


def test_every_column_is_named_once_with_its_unit():
    columns = PLANT_COLUMNS + ENERGY_COLUMNS
    assert len(set(columns)) == len(columns)
    units = ("_m", "_mps", "_mps2", "_n", "_j", "_s", "_rad", "_rad_s", "_n_m", "_a", "_v", "_w")
    unitless = {"clutch_engaged", "linkage_end_stop", "drive_mode"}
    assert [c for c in columns if not c.endswith(units) and c not in unitless] == []
