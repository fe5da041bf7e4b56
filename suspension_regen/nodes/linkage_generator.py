"""``linkage_generator`` node: linkage, gear, clutch, machine and its bridge or inverter.

Step ``k`` takes the plant state at ``t_k``, the controller's command and drive mode
for the step and the bus at ``t_k``, and publishes the force on the suspension over
the step (``linkage/force``), the charge it delivered to the bus
(``linkage/dc_output``), its joints (``linkage/state``) and the power harvested and
spent (``energy/power``). In ``passive`` (no linkage fitted) it publishes zeros.

Under ``sim.exchange: pipelined`` step ``k`` takes everything stamped ``t_k-1``: the plant's
prediction, corrected with its own last two forces (the state at ``t_k``), the controller's
command moved along the law's gradient to that state (``controller/command_law``), and the bus
at ``t_k-1``. Its first step, having heard nothing of the plant, steps from the plant at
rest, as it starts, with no command (drive off).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from suspension_regen.blocks import build_linkage_generator
from suspension_regen.config import Config
from suspension_regen.model.controller import corrected_command
from suspension_regen.model.energy import linkage_generator_terms
from suspension_regen.model.kinds import Drive, TorsionModel
from suspension_regen.model.linkage_generator import LinkageGenerator
from suspension_regen.model.quarter_car import AT_REST, QuarterCarState
from suspension_regen.nodes.block_node import BlockNode, Input, require_finite
from suspension_regen.nodes.coupled_corners import CoupledCorners
from suspension_regen.nodes.interfaces import (
    COMMAND_LAW,
    DC_OUTPUT,
    DRIVE_MODE,
    ENERGY_POWER,
    FORCE_COMMAND,
    LINKAGE_FORCE,
    LINKAGE_STATE,
    PLANT_PREDICTION,
    PLANT_SENSITIVITY,
    PLANT_STATE,
    STORAGE_BUS,
    DcOutput,
    EnergyPower,
    LinkageState,
    command_law_of,
    corrected_plant_state,
    plant_state_of,
)
from suspension_regen.nodes.node_main import run_node


class LinkageGeneratorNode(BlockNode):
    """The linkage-generator block."""

    block = "linkage_generator"
    _coupled: CoupledCorners | None = None
    """On a full car, pipelined: the other corners' forces it corrects its state with (set as
    its inputs are chosen, in ``BlockNode.__init__``)."""
    remote_keys: ClassVar[dict[str, tuple[str, ...]]] = {
        "quarter_car": ("quarter_car.body_mass_kg", "quarter_car.wheel_mass_kg"),
        "active_controller": ("active_controller.mode", "active_controller.force_limit_n"),
    }
    inputs = (Input(PLANT_STATE), Input(FORCE_COMMAND), Input(DRIVE_MODE), Input(STORAGE_BUS))
    pipelined_inputs = (
        *(
            Input(topic, lag=1, first_step=1)
            for topic in (
                PLANT_PREDICTION,
                PLANT_SENSITIVITY,
                FORCE_COMMAND,
                DRIVE_MODE,
                COMMAND_LAW,
            )
        ),
        Input(STORAGE_BUS, lag=1, first_step=1, early=True),
    )

    def __init__(self, **node_options: Any) -> None:
        super().__init__(**node_options)
        for topic in (LINKAGE_FORCE, DC_OUTPUT, LINKAGE_STATE, ENERGY_POWER):
            self.publisher(topic)
        self.linkage_generator: LinkageGenerator | None = None
        self._forces_n = (0.0, 0.0)
        """Its forces over the last two steps, the later second (pipelined)."""
        self._last_state = AT_REST
        """The state it last stepped from (pipelined)."""

    def exchange_inputs(self) -> tuple[Input, ...]:
        inputs = super().exchange_inputs()
        if not self.full_car:
            return inputs
        self._coupled = CoupledCorners(self.get_namespace(), inputs, own_force_heard=False)
        return self._coupled.inputs

    def configure(self, config: Config) -> None:
        self.masses = (config["quarter_car.body_mass_kg"], config["quarter_car.wheel_mass_kg"])
        self.linkage_generator = None
        if config.has_energy_chain:
            self.linkage_generator = build_linkage_generator(config)
        self._compliant = config["linkage_generator.torsion_model"] != TorsionModel.RIGID
        self.force_limit_n = float(config["active_controller.force_limit_n"])

    def on_step(self, step: int, messages: dict[str, Any]) -> None:
        force = 0.0
        dc = DcOutput(0.0, 0.0, 0.0)
        linkage = LinkageState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        if self.linkage_generator is not None:
            if not self.pipelined:
                state = plant_state_of(messages[PLANT_STATE.name], *self.masses)
                command, drive = messages[FORCE_COMMAND.name], messages[DRIVE_MODE.name]
            elif step == 0:
                state, command, drive = AT_REST, 0.0, Drive.OFF
            else:
                state = self._corrected_state(messages)
                command, drive = self._command_at(state, messages), messages[DRIVE_MODE.name]
            self._last_state = state
            if drive != Drive.OFF and self._compliant:
                self.warn(
                    "the inverter drive needs a rigid linkage (torsion_model rigid); running as a"
                    " diode bridge"
                )
                drive = Drive.OFF
            bus = messages[STORAGE_BUS.name]
            harvest = self.linkage_generator.step(
                state.suspension_travel_m,
                state.body_velocity_mps - state.wheel_velocity_mps,
                state.body_accel_mps2 - state.wheel_accel_mps2,
                bus.thevenin_voltage_v,
                bus.thevenin_resistance_ohm,
                command,
                drive,
            )
            require_finite(*harvest[:7], *harvest[9:14], *harvest[14])
            force = harvest.force_n
            dc = DcOutput(harvest.dc_charge_c, harvest.dc_square_a2s, harvest.dc_energy_j)
            linkage = LinkageState(
                harvest.disc_angle_rad,
                harvest.rotor_angle_rad,
                harvest.disc_speed_rad_s,
                harvest.rotor_speed_rad_s,
                harvest.disc_torque_n_m,
                harvest.electromagnetic_torque_n_m,
            )
        self._forces_n = (self._forces_n[1], force)
        self.send(LINKAGE_FORCE, step, force)
        self.send(DC_OUTPUT, step, dc)
        self.send(LINKAGE_STATE, step, linkage)
        net = dc.dc_energy_j / self.period_s
        self.send(ENERGY_POWER, step, EnergyPower(max(net, 0.0), max(-net, 0.0), net))

    def _corrected_state(self, messages: dict[str, Any]) -> QuarterCarState:
        """The plant's state at ``t_k``: its prediction stamped ``t_k-1`` corrected with the
        linkage's own last two forces (on a full car, with every corner's)."""
        before, last = self._forces_n
        if self._coupled is not None:
            return self._coupled.state(messages, last, *self.masses)
        return corrected_plant_state(
            messages[PLANT_PREDICTION.name],
            messages[PLANT_SENSITIVITY.name],
            last - before,
            *self.masses,
        )

    def _command_at(self, state: QuarterCarState, messages: dict[str, Any]) -> float:
        """The controller's command of the step before, for ``state``: moved along its law's
        gradient by the state's change since the one both stepped from
        (``model.controller.corrected_command``)."""
        law_force, gradient = command_law_of(messages[COMMAND_LAW.name])
        last = self._last_state
        change = np.array(
            [
                state.body_velocity_mps - last.body_velocity_mps,
                state.wheel_velocity_mps - last.wheel_velocity_mps,
                state.suspension_travel_m - last.suspension_travel_m,
                state.tire_deflection_m - last.tire_deflection_m,
            ]
        )
        return float(
            corrected_command(
                self.force_limit_n,
                law_force,
                Drive(messages[DRIVE_MODE.name]).code,
                np.array(gradient),
                change,
                state.body_velocity_mps - state.wheel_velocity_mps,
            )
        )

    def ledger_values(self) -> dict[str, float | int]:
        if self.linkage_generator is None:
            return {}
        ledger = self.linkage_generator.ledger
        values: dict[str, float | int] = dict(linkage_generator_terms(ledger))
        values.update(
            engaged_steps=ledger.engaged_steps,
            end_stop_steps=ledger.end_stop_steps,
            peak_dc_current_a=ledger.peak_dc_current_a,
            force_square_n2_s=ledger.force_square_n2_s,
            dc_energy_j=ledger.electrical.dc_energy_j,
            dc_drawn_j=ledger.electrical.dc_drawn_j,
        )
        return values

    def health_values(self) -> dict[str, str]:
        return {
            "fitted": (
                "no (passive)"
                if self.config is not None and self.linkage_generator is None
                else "yes"
            )
        }


def main(args: list[str] | None = None) -> int:
    """Console entry point ``linkage_generator``."""
    return run_node(LinkageGeneratorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
