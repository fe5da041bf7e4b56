"""Energy audit of a harvesting run: where every joule the suspension gave the linkage went.

    mechanical input = end stops + linkage twist + gear + friction + clutch
                     + rotor kinetic change                               (mechanism)
                     + copper + diode + commutation + switch
                     + magnetic change                    (machine, bridge, inverter)
                     + load + ESR + leakage + shunt + stored change             (bus)

Each term is computed by the block it belongs to from its own currents, voltages,
speeds and torques; the input is the work the plant's actuator force actually did.
The residual is what the composition failed to conserve (the exchange's
start-of-step motion against the plant's true motion, and the sub-step
integration), and ``relative_error`` is that residual over the energy moved: the
input, or where a motoring drive spent stored energy on the plant (a negative
stored change against a small net input), the sum of every term's magnitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING

from suspension_regen.model.rectifier_supercap import RectifierSupercapLedger

if TYPE_CHECKING:
    from suspension_regen.model.linkage_generator import LinkageGeneratorLedger


@dataclass(frozen=True)
class EnergyAudit:
    """Input, every term, residual."""

    mechanical_input_j: float
    terms_j: dict[str, float]
    steps: int = 0
    engaged_steps: int = 0
    end_stop_steps: int = 0
    peak_dc_current_a: float = 0.0
    final_capacitor_voltage_v: float = 0.0
    linkage_force_square_n2_s: float = math.nan
    """The linkage force squared, integrated over the run within each step (its exact RMS); NaN
    where the ledgers do not give it."""
    bus_delivered_j: float = math.nan
    """What the linkage-generator delivered to the bus and drew from it, each current-loop period
    on its own; NaN where the ledgers do not give them."""
    bus_drawn_j: float = math.nan

    @property
    def accounted_j(self) -> float:
        """Sum of all terms."""
        return sum(self.terms_j.values())

    @property
    def residual_j(self) -> float:
        """Input minus everything accounted for."""
        return self.mechanical_input_j - self.accounted_j

    @property
    def relative_error(self) -> float:
        """``|residual|`` over the larger of ``|input|`` and the terms' total magnitude (zero when
        nothing moved).
        """
        scale = max(
            abs(self.mechanical_input_j), sum(abs(value) for value in self.terms_j.values())
        )
        return abs(self.residual_j) / scale if scale > 0.0 else 0.0


def linkage_generator_terms(linkage_generator: LinkageGeneratorLedger) -> dict[str, float]:
    """The linkage-generator's audit terms (drivetrain, machine, bridge, inverter)."""
    electrical = linkage_generator.electrical
    return {
        "end_stop_j": linkage_generator.end_stop_j,
        "torsion_change_j": linkage_generator.torsion_change_j,
        "gear_j": linkage_generator.gear_j,
        "friction_j": linkage_generator.friction_j,
        "clutch_j": linkage_generator.clutch_j,
        "rotor_kinetic_change_j": linkage_generator.rotor_kinetic_change_j,
        "copper_j": electrical.copper_j,
        "diode_j": electrical.diode_j,
        "commutation_j": electrical.commutation_j,
        "switch_j": electrical.switch_j,
        "magnetic_change_j": electrical.magnetic_j,
    }


def rectifier_supercap_terms(storage: RectifierSupercapLedger) -> dict[str, float]:
    """The bus's audit terms."""
    return {
        "load_j": storage.load_j,
        "esr_j": storage.esr_j,
        "leakage_j": storage.leakage_j,
        "shunt_j": storage.shunt_j,
        "stored_change_j": storage.stored_change_j,
    }


def with_stops(
    mechanical_input_j: float, terms_j: dict[str, float], stops_j: float
) -> tuple[float, dict[str, float]]:
    """The input and terms with the bump stops' energy added to both.

    The plant integrates the bump stops beyond the linkage's end stops (they act between body
    and wheel, and their contact is located inside the step), so what they took from the
    suspension is part of what the linkage's end took, and it is the end-stop term's, beside
    the rotor's kinetic energy that an end stop arrests.
    """
    return mechanical_input_j + stops_j, {**terms_j, "end_stop_j": terms_j["end_stop_j"] + stops_j}


def shared_bus_audit(
    corner_inputs_j: list[float],
    corner_terms_j: list[dict[str, float]],
    corner_stops_j: list[float],
    storage_terms_j: dict[str, float],
    steps: int,
    engaged_steps: int,
    end_stop_steps: int,
    peak_dc_current_a: float,
    final_capacitor_voltage_v: float,
) -> EnergyAudit:
    """A vehicle's audit on one shared bus: what every corner's linkage and bump stops took from
    the plant against every corner's linkage terms and the bus's terms once (a corner alone has
    no audit there: the bus is every corner's)."""
    terms: dict[str, float] = {}
    for corner in corner_terms_j:
        for key, value in corner.items():
            terms[key] = terms.get(key, 0.0) + value
    total_input, terms = with_stops(
        sum(corner_inputs_j), {**terms, **storage_terms_j}, sum(corner_stops_j)
    )
    return EnergyAudit(
        total_input,
        terms,
        steps=steps,
        engaged_steps=engaged_steps,
        end_stop_steps=end_stop_steps,
        peak_dc_current_a=peak_dc_current_a,
        final_capacitor_voltage_v=final_capacitor_voltage_v,
    )


def audit(
    mechanical_input_j: float,
    linkage_generator: LinkageGeneratorLedger,
    storage: RectifierSupercapLedger,
    steps: int,
    final_capacitor_voltage_v: float,
    stops_j: float = 0.0,
) -> EnergyAudit:
    """Collect the blocks' ledgers into one audit, with the run's step counts and final state.

    ``mechanical_input_j`` is the work the linkage's force took from the plant, ``stops_j``
    what the plant's bump stops took.
    """
    total_input, terms = with_stops(
        mechanical_input_j,
        {**linkage_generator_terms(linkage_generator), **rectifier_supercap_terms(storage)},
        stops_j,
    )
    return EnergyAudit(
        total_input,
        terms,
        steps=steps,
        engaged_steps=linkage_generator.engaged_steps,
        end_stop_steps=linkage_generator.end_stop_steps,
        peak_dc_current_a=linkage_generator.peak_dc_current_a,
        final_capacitor_voltage_v=final_capacitor_voltage_v,
        linkage_force_square_n2_s=linkage_generator.force_square_n2_s,
        bus_delivered_j=linkage_generator.electrical.dc_energy_j
        + linkage_generator.electrical.dc_drawn_j,
        bus_drawn_j=linkage_generator.electrical.dc_drawn_j,
    )


@cache
def linkage_generator_term_names() -> tuple[str, ...]:
    """Names of the linkage-generator's audit terms, in audit order (read off a fresh ledger, so
    the linkage-generator's compiled kernels load only when asked).
    """
    from suspension_regen.model.linkage_generator import LinkageGeneratorLedger

    return tuple(linkage_generator_terms(LinkageGeneratorLedger()))


RECTIFIER_SUPERCAP_TERMS: tuple[str, ...] = tuple(
    rectifier_supercap_terms(RectifierSupercapLedger())
)
"""Names of the bus's audit terms, in audit order."""
