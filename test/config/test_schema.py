"""The schema's sections: each holds only its own block's keys, every key once, each default
allowed by its own declaration, and the live keys are keys of the schema."""

from suspension_regen.config import LIVE_KEYS, NODE_NAMES, SCHEMA, SPECS, check_value
from suspension_regen.config.sections import (
    active_controller,
    linkage_generator,
    quarter_car,
    rectifier_supercap,
    road_profile,
    sim,
)

SECTIONS = {
    "sim": sim.SECTION,
    "road_profile": road_profile.SECTION,
    "quarter_car": quarter_car.SECTION,
    "linkage_generator": linkage_generator.SECTION,
    "rectifier_supercap": rectifier_supercap.SECTION,
    "active_controller": active_controller.SECTION,
}


def test_each_section_holds_its_own_blocks_keys_and_the_schema_is_their_sum():
    for block, section in SECTIONS.items():
        assert section, block
        assert all(spec.key.split(".", 1)[0] == block for spec in section), block
    assert set(SECTIONS) - {"sim"} == set(NODE_NAMES)
    assert list(SCHEMA) == [spec for section in SECTIONS.values() for spec in section]
    assert len(SPECS) == len(SCHEMA)


def test_every_default_is_allowed_and_every_live_key_exists():
    for spec in SCHEMA:
        assert check_value(spec, spec.default) == spec.default, spec.key
    assert set(SPECS) >= LIVE_KEYS
    assert all(SPECS[key].node != "/**" for key in LIVE_KEYS)
