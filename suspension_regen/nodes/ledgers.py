"""What a node reports on ``/diagnostics`` as it finishes, and how: the keys of each block's
ledger and run facts in one table, their one text encoding (the exact ``repr`` of each number,
since a diagnostic's values are strings) and its one decoding, used by the run monitor and by
``evaluate`` over a bag's recorded reports.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from suspension_regen.model.energy import RECTIFIER_SUPERCAP_TERMS, linkage_generator_term_names

PLANT_LEDGER = ("mechanical_input_j", "air_time_s", "end_stop_time_s", "end_stop_j")
"""The quarter car's (and each corner of a full car's, prefixed ``CORNER.``): the work the road
and the linkage did on it, its time in the air and at the bump stops, the stops' energy."""
LINKAGE_COUNTS = ("engaged_steps", "end_stop_steps")
LINKAGE_FIGURES = ("peak_dc_current_a", "force_square_n2_s", "dc_energy_j", "dc_drawn_j")
STORAGE_FIGURES = ("final_capacitor_voltage_v",)
ROAD_FACTS = ("late_steps", "paced_steps", "worst_lateness_ms", "step_latency_p99_ms")
"""The road's account of its pace, in every report of a real-time run."""


def linkage_ledger() -> tuple[str, ...]:
    """The linkage-generator's keys: its energy terms, counts of steps, and figures."""
    return (*linkage_generator_term_names(), *LINKAGE_COUNTS, *LINKAGE_FIGURES)


def storage_ledger() -> tuple[str, ...]:
    """The rectifier-supercapacitor's keys: its energy terms and final voltage."""
    return (*RECTIFIER_SUPERCAP_TERMS, *STORAGE_FIGURES)


def encoded(values: Mapping[str, float | int]) -> dict[str, str]:
    """Numbers as a diagnostic's values: integers as themselves, floats as their exact repr."""
    return {
        key: str(value) if isinstance(value, int) else repr(float(value))
        for key, value in values.items()
    }


def decoded(values: Mapping[str, str]) -> dict[str, float]:
    """The numbers among a diagnostic's values (the rest, such as its phase, left out)."""
    numbers = {}
    for key, text in values.items():
        try:
            numbers[key] = float(text)
        except ValueError:
            continue
    return numbers


def figure(numbers: Mapping[str, float], key: str) -> float:
    """One number of a decoded report, NaN where the node did not report it (a bag recorded
    before the key existed)."""
    return numbers.get(key, math.nan)
