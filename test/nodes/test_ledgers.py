"""The ledgers' one encoding on ``/diagnostics``: every number comes back exactly, and the key
table names what the audit reads."""

import math

from suspension_regen.model.energy import RECTIFIER_SUPERCAP_TERMS, linkage_generator_term_names
from suspension_regen.nodes.ledgers import (
    decoded,
    encoded,
    figure,
    linkage_ledger,
    storage_ledger,
)


def test_numbers_come_back_exactly_and_text_is_left_out():
    values = {"a_j": 0.1 + 0.2, "tiny_j": 5e-324, "negative_j": -1.0e300, "engaged_steps": 12345}
    text = encoded(values)
    assert text["engaged_steps"] == "12345"
    back = decoded({**text, "phase": "finished"})
    assert back == values and all(type(back[key]) is float for key in back)


def test_a_key_a_bag_does_not_hold_reads_as_nan():
    assert math.isnan(figure({}, "force_square_n2_s"))
    assert figure({"force_square_n2_s": 2.0}, "force_square_n2_s") == 2.0


def test_the_table_holds_every_term_the_energy_audit_sums():
    assert set(linkage_generator_term_names()) <= set(linkage_ledger())
    assert set(RECTIFIER_SUPERCAP_TERMS) <= set(storage_ledger())
    assert len(set(linkage_ledger())) == len(linkage_ledger())
