"""``active_controller`` node: the force the suspension should make this step, and the drive mode.

Step ``k`` takes the plant state at ``t_k`` and the bus at ``t_k`` (the capacitor
voltage decides the energy-aware mode) and publishes ``controller/force_command`` and
``controller/drive_mode``. The LQR is designed on the plant model, which it asks of the
``quarter_car`` node. Mode and gains may change live, from the next step on; a change
to or from ``passive`` (a different suspension, the conventional damper) is refused.
"""

from __future__ import annotations

from typing import Any, ClassVar

from suspension_regen.blocks import build_controller
from suspension_regen.config import LIVE_KEYS, SCHEMA, Config, Value
from suspension_regen.errors import ConfigError
from suspension_regen.model.controller import Controller
from suspension_regen.model.kinds import ControllerMode
from suspension_regen.nodes.block_node import BlockNode, Input, require_finite
from suspension_regen.nodes.interfaces import (
    DRIVE_MODE,
    FORCE_COMMAND,
    PLANT_STATE,
    STORAGE_BUS,
    plant_state_of,
)
from suspension_regen.nodes.node_main import run_node

QUARTER_CAR_KEYS = tuple(spec.key for spec in SCHEMA if spec.key.startswith("quarter_car."))


class ActiveControllerNode(BlockNode):
    """The controller block."""

    block = "active_controller"
    live_keys = frozenset(key for key in LIVE_KEYS if key.startswith("active_controller."))
    remote_keys: ClassVar[dict[str, tuple[str, ...]]] = {"quarter_car": QUARTER_CAR_KEYS}
    inputs = (Input(PLANT_STATE), Input(STORAGE_BUS))

    def __init__(self, **node_options: Any) -> None:
        super().__init__(**node_options)
        self.publisher(FORCE_COMMAND)
        self.publisher(DRIVE_MODE)
        self.controller: Controller

    def configure(self, config: Config) -> None:
        self.controller = build_controller(config)
        self.masses = (config["quarter_car.body_mass_kg"], config["quarter_car.wheel_mass_kg"])

    def check_live(self, changes: dict[str, Value], tentative: dict[str, Value]) -> None:
        mode = changes.get("active_controller.mode")
        current = self.values["active_controller.mode"]
        if mode is not None and mode != current and ControllerMode.PASSIVE in (mode, current):
            raise ConfigError(
                f"active_controller.mode: {mode!r} cannot replace {current!r} live; passive is a"
                " different suspension (the conventional damper), start a new run for it"
            )

    def apply_live(self, changes: dict[str, Value], config: Config) -> None:
        self.controller = build_controller(config)

    def on_step(self, step: int, messages: dict[str, Any]) -> None:
        state = plant_state_of(messages[PLANT_STATE.name], *self.masses)
        bus = messages[STORAGE_BUS.name]
        command = self.controller.step(state, bus.capacitor_voltage_v)
        require_finite(command.force_n)
        self.send(FORCE_COMMAND, step, command.force_n)
        self.send(DRIVE_MODE, step, command.drive)


def main(args: list[str] | None = None) -> int:
    """Console entry point ``active_controller``."""
    return run_node(ActiveControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
