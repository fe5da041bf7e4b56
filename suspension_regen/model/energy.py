"""Energy audit of a harvesting run: where every joule the suspension gave the linkage went.

    mechanical input = end stops + linkage twist + gear + friction + clutch + rotor kinetic change
                     + copper + diode + commutation + switch + magnetic change  (machine, bridge, inverter)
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

from dataclasses import dataclass

from suspension_regen.model.harvester import HarvesterLedger
from suspension_regen.model.storage import StorageLedger


@dataclass(frozen=True)
class EnergyAudit:
    """Input, every term, residual."""

    mechanical_input_j: float
    terms_j: dict[str, float]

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
        """``|residual|`` over the larger of ``|input|`` and the terms' total magnitude (zero when nothing moved)."""
        scale = max(abs(self.mechanical_input_j), sum(abs(value) for value in self.terms_j.values()))
        return abs(self.residual_j) / scale if scale > 0.0 else 0.0


def audit(mechanical_input_j: float, harvester: HarvesterLedger, storage: StorageLedger) -> EnergyAudit:
    """Collect the blocks' ledgers into one audit."""
    electrical = harvester.electrical
    terms = {
        "end_stop_j": harvester.end_stop_j,
        "torsion_change_j": harvester.torsion_change_j,
        "gear_j": harvester.gear_j,
        "friction_j": harvester.friction_j,
        "clutch_j": harvester.clutch_j,
        "rotor_kinetic_change_j": harvester.rotor_kinetic_change_j,
        "copper_j": electrical.copper_j,
        "diode_j": electrical.diode_j,
        "commutation_j": electrical.commutation_j,
        "switch_j": electrical.switch_j,
        "magnetic_change_j": electrical.magnetic_j,
        "load_j": storage.load_j,
        "esr_j": storage.esr_j,
        "leakage_j": storage.leakage_j,
        "shunt_j": storage.shunt_j,
        "stored_change_j": storage.stored_change_j,
    }
    return EnergyAudit(mechanical_input_j, terms)
