"""``rectifier_supercap`` node: the DC bus (supercapacitor, ESR, leakage, shunt, load).

It reports the bus at ``t_0`` as soon as it is configured, then per step ``k`` takes
the charge the machine delivered (``linkage/dc_output``), steps the bus and publishes
``storage/state`` (the step's means) and ``storage/bus`` at ``t_k+1`` (the source the
next step's bridge and controller see). The load resistance may change live.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from sensor_msgs.msg import BatteryState

from suspension_regen.blocks import build_rectifier_supercap
from suspension_regen.config import LIVE_KEYS, Config, Value
from suspension_regen.model.energy import rectifier_supercap_terms
from suspension_regen.model.rectifier_supercap import RectifierSupercap
from suspension_regen.nodes.block_node import BlockNode, Input, require_finite
from suspension_regen.nodes.interfaces import (
    DC_OUTPUT,
    STORAGE_BUS,
    STORAGE_STATE,
    StorageBus,
    StorageState,
    Topic,
    carried,
)
from suspension_regen.nodes.node_main import run_node

SECONDS_PER_HOUR = 3600.0


class RectifierSupercapNode(BlockNode):
    """The storage block."""

    block = "rectifier_supercap"
    live_keys = frozenset(key for key in LIVE_KEYS if key.startswith("rectifier_supercap."))
    inputs: tuple[Input, ...] = (Input(DC_OUTPUT),)
    bus_topics: tuple[Topic, ...] = (STORAGE_BUS,)
    state_topics: tuple[Topic, ...] = (STORAGE_STATE,)
    """Where the bus and its state go (a vehicle's shared bus: to every corner)."""

    def __init__(self, **node_options: Any) -> None:
        super().__init__(**node_options)
        for topic in (*self.bus_topics, *self.state_topics):
            self.publisher(topic)
        self.storage: RectifierSupercap
        self._shunting = False

    def configure(self, config: Config) -> None:
        self.storage = build_rectifier_supercap(config)
        self._publish_bus(0)

    def apply_live(self, changes: dict[str, Value], config: Config) -> None:
        self.storage.params = dataclasses.replace(
            self.storage.params,
            load_resistance_ohm=config["rectifier_supercap.load_resistance_ohm"],
        )

    def _publish_bus(self, step: int) -> None:
        source_v, source_ohm = self.storage.thevenin()
        bus = StorageBus(source_v, source_ohm, self.storage.capacitor_voltage_v)
        for topic in self.bus_topics:
            self.send(topic, step, bus)

    def delivered(self, messages: dict[str, Any]) -> tuple[float, float]:
        """The charge and ``int I^2 dt`` the bridge delivered in the step."""
        dc = messages[DC_OUTPUT.name]
        return dc.dc_charge_c, dc.dc_square_a2s

    def on_step(self, step: int, messages: dict[str, Any]) -> None:
        bus = self.storage.step(*self.delivered(messages))
        require_finite(*bus)
        p = self.storage.params
        state = StorageState(
            voltage_v=bus.terminal_voltage_v,
            current_a=bus.terminal_current_a,
            charge_ah=p.capacitance_f * bus.capacitor_voltage_v / SECONDS_PER_HOUR,
            capacity_ah=p.capacitance_f * p.rated_voltage_v / SECONDS_PER_HOUR,
            percentage=(
                bus.capacitor_voltage_v / p.rated_voltage_v if p.capacitance_f > 0.0 else math.nan
            ),
            power_supply_status=(
                BatteryState.POWER_SUPPLY_STATUS_CHARGING
                if bus.terminal_current_a > 0.0
                else BatteryState.POWER_SUPPLY_STATUS_DISCHARGING
            ),
            power_supply_health=(
                BatteryState.POWER_SUPPLY_HEALTH_OVERVOLTAGE
                if bus.shunt_j > 0.0
                else BatteryState.POWER_SUPPLY_HEALTH_GOOD
            ),
            capacitor_voltage_v=bus.capacitor_voltage_v,
        )
        state = carried(state)
        for topic in self.state_topics:
            self.send(topic, step, state)
        if bus.shunt_j > 0.0 and not self._shunting:
            self.warn(
                f"supercapacitor at its rated {p.rated_voltage_v:g} V: harvested energy is shunted"
            )
        self._shunting = bus.shunt_j > 0.0
        self._publish_bus(step + 1)

    def ledger_values(self) -> dict[str, float | int]:
        values: dict[str, float | int] = dict(rectifier_supercap_terms(self.storage.ledger))
        values["final_capacitor_voltage_v"] = self.storage.capacitor_voltage_v
        return values

    def health_values(self) -> dict[str, str]:
        if self.config is None:
            return {}
        p = self.storage.params
        return {
            "capacitor_voltage_v": f"{self.storage.capacitor_voltage_v:.4f}",
            "stored_energy_j": f"{self.storage.stored_energy_j:.3f}",
            "state_of_charge": (
                f"{self.storage.capacitor_voltage_v / p.rated_voltage_v:.4f}"
                if p.capacitance_f > 0.0
                else "-"
            ),
        }


def main(args: list[str] | None = None) -> int:
    """Console entry point ``rectifier_supercap``."""
    return run_node(RectifierSupercapNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
