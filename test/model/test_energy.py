"""The energy audit's arithmetic: the residual is the input less every term, its relative error
is over the energy moved, the bump stops enter input and end-stop term alike, and a shared bus
is counted once for a vehicle's corners."""

import pytest

from suspension_regen.model.energy import (
    RECTIFIER_SUPERCAP_TERMS,
    EnergyAudit,
    linkage_generator_term_names,
    shared_bus_audit,
    with_stops,
)


def test_the_residual_is_the_input_less_every_term():
    audit = EnergyAudit(10.0, {"gear_j": 3.0, "load_j": 6.5})
    assert audit.accounted_j == 9.5
    assert audit.residual_j == pytest.approx(0.5)
    assert audit.relative_error == pytest.approx(0.05)


def test_the_relative_error_is_over_the_energy_moved_when_stored_energy_drives_the_plant():
    """A motoring drive spends stored energy on the plant: the net input is small, the flows are
    not, and the error is judged against the flows."""
    audit = EnergyAudit(0.5, {"copper_j": 4.0, "stored_change_j": -3.0, "gear_j": -0.4})
    assert audit.residual_j == pytest.approx(-0.1)
    assert audit.relative_error == pytest.approx(0.1 / 7.4)
    assert EnergyAudit(0.0, {"load_j": 0.0}).relative_error == 0.0


def test_the_bump_stops_enter_the_input_and_the_end_stop_term_alike():
    total, terms = with_stops(10.0, {"end_stop_j": 1.0, "gear_j": 2.0}, 0.75)
    assert total == 10.75
    assert terms == {"end_stop_j": 1.75, "gear_j": 2.0}
    assert (
        EnergyAudit(total, terms).residual_j
        == EnergyAudit(10.0, {"end_stop_j": 1.0, "gear_j": 2.0}).residual_j
    )


def test_a_shared_bus_is_counted_once_for_all_corners():
    corner = {"end_stop_j": 0.5, "gear_j": 1.0}
    storage = {"load_j": 2.0, "stored_change_j": 1.0}
    audit = shared_bus_audit(
        [3.0, 2.5], [corner, corner], [0.25, 0.0], storage, 10, 4, 1, 2.0, 40.0
    )
    assert audit.mechanical_input_j == 5.75
    assert audit.terms_j == {
        "end_stop_j": 1.25,
        "gear_j": 2.0,
        "load_j": 2.0,
        "stored_change_j": 1.0,
    }
    assert audit.residual_j == pytest.approx(-0.5)
    assert (audit.steps, audit.engaged_steps, audit.end_stop_steps) == (10, 4, 1)


def test_the_term_names_are_each_blocks_own_in_audit_order():
    linkage = linkage_generator_term_names()
    assert linkage[0] == "end_stop_j" and "copper_j" in linkage and "magnetic_change_j" in linkage
    assert RECTIFIER_SUPERCAP_TERMS == (
        "load_j",
        "esr_j",
        "leakage_j",
        "shunt_j",
        "stored_change_j",
    )
    assert not set(linkage) & set(RECTIFIER_SUPERCAP_TERMS)
