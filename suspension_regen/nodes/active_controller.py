"""``active_controller`` node: the force the suspension should make this step, and the drive mode.

Step ``k`` takes the plant state at ``t_k`` and the bus at ``t_k`` (the capacitor
voltage decides the energy-aware mode) and publishes ``controller/force_command`` and
``controller/drive_mode``. The LQR is designed on the plant model, which it asks of the
``quarter_car`` node. Mode and gains may change live, from the next step on; a change
to or from ``passive`` (a different suspension, the conventional damper) is refused.

Under ``sim.exchange: pipelined`` step ``k`` takes the plant's prediction stamped ``t_k-1``,
corrected with the linkage's force over the step from ``t_k-1`` (the state at ``t_k``), and
the bus at ``t_k-1``; it also publishes the law behind its command
(``controller/command_law``), which the linkage applies a step later. Its first step, having
heard nothing of the plant, steps from the plant at rest, as it starts.
"""

from __future__ import annotations

from typing import Any, ClassVar

from suspension_regen.blocks import build_controller
from suspension_regen.config import LIVE_KEYS, SCHEMA, Config, Value
from suspension_regen.errors import ConfigError
from suspension_regen.model.controller import Controller
from suspension_regen.model.kinds import ControllerMode
from suspension_regen.model.quarter_car import AT_REST
from suspension_regen.nodes.block_node import BlockNode, Input, require_finite
from suspension_regen.nodes.coupled_corners import CoupledCorners
from suspension_regen.nodes.interfaces import (
    COMMAND_LAW,
    DRIVE_MODE,
    FORCE_COMMAND,
    LINKAGE_FORCE,
    PLANT_PREDICTION,
    PLANT_SENSITIVITY,
    PLANT_STATE,
    STORAGE_BUS,
    command_law_joints,
    corrected_plant_state,
    plant_state_of,
)
from suspension_regen.nodes.node_main import run_node

QUARTER_CAR_KEYS = tuple(spec.key for spec in SCHEMA if spec.key.startswith("quarter_car."))


class ActiveControllerNode(BlockNode):
    """The controller block."""

    block = "active_controller"
    _coupled: CoupledCorners | None = None
    """On a full car, pipelined: the other corners' forces it corrects its state with (set as
    its inputs are chosen, in ``BlockNode.__init__``)."""
    live_keys = frozenset(key for key in LIVE_KEYS if key.startswith("active_controller."))
    remote_keys: ClassVar[dict[str, tuple[str, ...]]] = {"quarter_car": QUARTER_CAR_KEYS}
    inputs = (Input(PLANT_STATE), Input(STORAGE_BUS))
    pipelined_inputs = (
        *(
            Input(topic, lag=1, first_step=1)
            for topic in (PLANT_PREDICTION, PLANT_SENSITIVITY, LINKAGE_FORCE)
        ),
        Input(STORAGE_BUS, lag=1, first_step=1, early=True),
    )

    def __init__(self, **node_options: Any) -> None:
        super().__init__(**node_options)
        self.publisher(FORCE_COMMAND)
        self.publisher(DRIVE_MODE)
        if self.pipelined:
            self.publisher(COMMAND_LAW)
        self.controller: Controller
        self._force_before_n = 0.0
        """The linkage's force over the step before the last one it heard of (pipelined)."""

    def exchange_inputs(self) -> tuple[Input, ...]:
        inputs = super().exchange_inputs()
        if not self.full_car:
            return inputs
        self._coupled = CoupledCorners(self.get_namespace(), inputs, own_force_heard=True)
        return self._coupled.inputs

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
        if not self.pipelined:
            state = plant_state_of(messages[PLANT_STATE.name], *self.masses)
        elif step == 0:
            state = AT_REST
        elif self._coupled is not None:
            state = self._coupled.state(messages, 0.0, *self.masses)
        else:
            force = messages[LINKAGE_FORCE.name]
            state = corrected_plant_state(
                messages[PLANT_PREDICTION.name],
                messages[PLANT_SENSITIVITY.name],
                force - self._force_before_n,
                *self.masses,
            )
            self._force_before_n = force
        bus = messages[STORAGE_BUS.name]
        command = self.controller.step(state, bus.capacitor_voltage_v)
        require_finite(command.force_n)
        self.send(FORCE_COMMAND, step, command.force_n)
        self.send(DRIVE_MODE, step, command.drive)
        if self.pipelined:
            law_force, gradient = self.controller.law(state)
            self.send(COMMAND_LAW, step, command_law_joints(law_force, gradient))


def main(args: list[str] | None = None) -> int:
    """Console entry point ``active_controller``."""
    return run_node(ActiveControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
