"""The model's closed sets: each member parses from the word parameters and messages use, the
drives' trace codes are their places in order, and the groups of modes the rules name divide
the modes between them."""

import pytest

from suspension_regen.model.kinds import (
    DRIVES,
    INVERTER_MODES,
    MODE_LAWS,
    MODES,
    MOTORING_MODES,
    UNCONTROLLED_MODES,
    Clutch,
    ControllerMode,
    Drive,
)


@pytest.mark.parametrize("kind", [Clutch, Drive, ControllerMode])
def test_each_member_parses_from_and_prints_as_its_word(kind):
    for member in kind:
        assert kind(str(member)) is member
        assert f"{member}" == member.value


def test_the_drives_codes_are_their_places_in_order():
    assert [drive.code for drive in DRIVES] == [0.0, 1.0, 2.0]
    assert DRIVES == (Drive.OFF, Drive.REGENERATE, Drive.MOTOR)


def test_every_mode_is_uncontrolled_or_runs_the_inverter_and_motoring_needs_the_inverter():
    assert set(MODES) == INVERTER_MODES | UNCONTROLLED_MODES
    assert not INVERTER_MODES & UNCONTROLLED_MODES
    assert MOTORING_MODES <= INVERTER_MODES


def test_every_controlled_mode_but_the_energy_aware_one_has_a_fixed_law():
    assert set(MODE_LAWS) == INVERTER_MODES - {ControllerMode.ENERGY_AWARE}
