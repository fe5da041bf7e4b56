"""The schema's sections: each holds only its own block's keys, every key once, and the live keys
are keys of the blocks' own sections (each default passing its own check: ``test_parameter``)."""

from suspension_regen.config import LIVE_KEYS, NODE_NAMES, SCHEMA, SPECS
from suspension_regen.config.schema import SECTIONS


def test_each_section_holds_its_own_blocks_keys_and_every_key_is_declared_once():
    for block, section in SECTIONS.items():
        assert section, block
        assert all(spec.key.split(".", 1)[0] == block for spec in section), block
    assert set(SECTIONS) - {"sim"} == set(NODE_NAMES)
    assert len(SPECS) == len(SCHEMA)  # every key once


def test_every_live_key_is_a_key_of_a_blocks_own_section():
    assert set(SPECS) >= LIVE_KEYS
    assert all(SPECS[key].node != "/**" for key in LIVE_KEYS)
