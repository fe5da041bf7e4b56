"""``quarter_car`` node: the 2-DOF plant.

Step ``k`` takes the road at ``t_k`` and the linkage's force over step ``k - 1``,
advances the plant from ``t_k-1`` to ``t_k`` under that force (the road ramping
between the two heights), and reports the state at ``t_k`` (``quarter_car/state``,
``quarter_car/body_imu``). Its last step, at ``t_N``, only closes the run. Whether
the conventional damper is fitted (``passive``) it asks of the controller's mode.

Under ``sim.exchange: pipelined`` step ``k`` also takes the road at ``t_k+1`` and reports
what the state at ``t_k+1`` would be under the force it holds, with that prediction's
change per newton of the force (``quarter_car/predicted_state``,
``quarter_car/state_per_newton``): what the controller and the linkage step from a step
later.
"""

from __future__ import annotations

import functools
from typing import Any, ClassVar

from suspension_regen.blocks import END_STOP_KEYS, build_quarter_car, quarter_car_parameters
from suspension_regen.config import Config
from suspension_regen.model.quarter_car import GRAVITY_MPS2, QuarterCar, prediction_probe_n
from suspension_regen.nodes.block_node import BlockNode, Input, require_finite
from suspension_regen.nodes.interfaces import (
    BODY_IMU,
    LINKAGE_FORCE,
    PLANT_PREDICTION,
    PLANT_SENSITIVITY,
    PLANT_STATE,
    ROAD_PROFILE,
    plant_joints,
)
from suspension_regen.nodes.node_main import run_node


class QuarterCarNode(BlockNode):
    """The plant block."""

    block = "quarter_car"
    remote_keys: ClassVar[dict[str, tuple[str, ...]]] = {
        "active_controller": ("active_controller.mode",),
        "linkage_generator": END_STOP_KEYS,
    }
    inputs = (Input(ROAD_PROFILE), Input(LINKAGE_FORCE, lag=1, first_step=1))
    pipelined_inputs = (Input(ROAD_PROFILE, ahead=1), Input(LINKAGE_FORCE, lag=1, first_step=1))
    steps_past_the_run = 1

    def __init__(self, **node_options: Any) -> None:
        super().__init__(**node_options)
        self.publisher(PLANT_STATE)
        self.publisher(BODY_IMU)
        if self.pipelined:
            self.publisher(PLANT_PREDICTION)
            self.publisher(PLANT_SENSITIVITY)
        self.plant: QuarterCar | None = None
        self.mechanical_input_j = 0.0
        self._height_m = 0.0
        self._force_n = 0.0
        self._force_before_n = 0.0

    def configure(self, config: Config) -> None:
        self.params = quarter_car_parameters(config)
        self._new_plant = functools.partial(build_quarter_car, config)

    def on_step(self, step: int, messages: dict[str, Any]) -> None:
        road = messages[ROAD_PROFILE.name]
        next_height = None
        if self.pipelined and step < self.run_steps:
            road, (_, next_height) = road
        _, height = road
        if self.plant is None:
            self.plant = self._new_plant(height)
        else:
            self._force_before_n, self._force_n = self._force_n, messages[LINKAGE_FORCE.name]
            self.mechanical_input_j -= self.plant.advance(self._height_m, height, self._force_n)
        road_rate = (height - self._height_m) / self.period_s if step > 0 else 0.0
        self._height_m = height
        if step >= self.run_steps:
            return
        state = self.plant.observe(height)
        require_finite(*state)
        p = self.params
        joints = plant_joints(state, road_rate, p.body_mass_kg, p.wheel_mass_kg, self._force_n)
        self.send(PLANT_STATE, step, joints)
        self.send(BODY_IMU, step, state.body_accel_mps2 + GRAVITY_MPS2)
        if next_height is not None:
            probe = prediction_probe_n(self._force_n, self._force_before_n)
            prediction, sensitivity = self.plant.predict(height, next_height, probe)
            next_rate = (next_height - height) / self.period_s
            masses = (p.body_mass_kg, p.wheel_mass_kg)
            self.send(
                PLANT_PREDICTION,
                step,
                plant_joints(prediction, next_rate, *masses, self._force_n),
            )
            self.send(PLANT_SENSITIVITY, step, plant_joints(sensitivity, 0.0, *masses, 1.0))

    def ledger_values(self) -> dict[str, float | int]:
        plant = self.plant
        return {
            "mechanical_input_j": self.mechanical_input_j,
            "air_time_s": 0.0 if plant is None else plant.air_time_s,
            "end_stop_time_s": 0.0 if plant is None else plant.end_stop_time_s,
            "end_stop_j": 0.0 if plant is None else plant.end_stop_j,
        }


def main(args: list[str] | None = None) -> int:
    """Console entry point ``quarter_car``."""
    return run_node(QuarterCarNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
