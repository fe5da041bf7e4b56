"""``full_car`` node: a vehicle's body and its four corners' plants (``model.full_car``).

In a vehicle run with a body it takes the place of the corners' ``quarter_car`` nodes: step ``k``
takes every corner's road at ``t_k`` and linkage force over step ``k - 1``, advances the full car
from ``t_k-1`` to ``t_k`` under the four forces, and reports each corner's state at ``t_k`` on
that corner's ``quarter_car/state`` and ``quarter_car/body_imu``, as a corner's own plant would,
and the body's accelerations on ``/vehicle/body/accel``. So each corner's controller and energy
chain run unchanged. Its final report carries each corner's plant ledger under the corner's
name (``front_left.end_stop_j``).

The body and the corners' plant keys come from the vehicle description the launcher writes
(``vehicle_file``): the body's parameters and each corner's resolved config.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rcl_interfaces.msg import ParameterDescriptor

from suspension_regen.blocks import end_stops, quarter_car_parameters
from suspension_regen.config import SCHEMA, Config, check_consistency, parse_params_document
from suspension_regen.model.full_car import BodyParameters, FullCar
from suspension_regen.model.kinds import CORNERS
from suspension_regen.model.quarter_car import GRAVITY_MPS2, QuarterCarState, prediction_probe_n
from suspension_regen.nodes.block_node import BlockNode, Input, require_finite
from suspension_regen.nodes.interfaces import (
    BODY_ACCEL,
    BODY_IMU,
    LINKAGE_FORCE,
    PLANT_CORNER_SENSITIVITY,
    PLANT_PREDICTION,
    PLANT_STATE,
    ROAD_PROFILE,
    corner_topic,
    plant_joints,
)
from suspension_regen.nodes.node_main import run_node

NODE_NAME = "full_car"


def write_vehicle_file(
    path: Path, body: BodyParameters, corners: dict[str, dict[str, Any]]
) -> None:
    """The description a ``full_car`` node reads: the body and each corner's params mapping."""
    document = {"body": dataclasses.asdict(body), "corners": corners}
    path.write_text(yaml.safe_dump(document, sort_keys=False))


def read_vehicle_file(path: Path) -> tuple[BodyParameters, list[Config]]:
    """The body and the corners' configs (``kinds.CORNERS`` order) of a vehicle description."""
    document = yaml.safe_load(path.read_text())
    configs = []
    for name in CORNERS:
        values = {spec.key: spec.default for spec in SCHEMA}
        values.update(parse_params_document(document["corners"][name], f"{path} ({name})"))
        check_consistency(values)
        configs.append(Config(values=values, source=f"{path} ({name})"))
    return BodyParameters(**document["body"]), configs


class RoutedBus:
    """The corners' in-process buses seen as one: a full name ``/CORNER/TOPIC`` goes to that
    corner's bus as ``TOPIC`` (a single-process vehicle's full car reads and writes four), and
    any other name to ``own``'s as it is (a corner's node of a full car that also reads the other
    corners' forces, pipelined)."""

    def __init__(self, buses: dict[str, Any], own: str | None = None) -> None:
        self.buses = buses
        self.own = own

    def _route(self, topic_name: str) -> tuple[Any, str]:
        corner, _, name = topic_name.lstrip("/").partition("/")
        if self.own is not None and (
            not topic_name.startswith("/") or f"/{corner}" not in self.buses
        ):
            return self.buses[self.own], topic_name
        return self.buses[f"/{corner}"], name

    def subscribe(self, topic_name: str, reader: Any) -> None:
        bus, name = self._route(topic_name)
        bus.subscribe(name, reader)

    def publish(self, topic_name: str, message: Any) -> None:
        if topic_name.startswith("/vehicle/"):
            return
        bus, name = self._route(topic_name)
        bus.publish(name, message)

    def drain(self) -> None:
        if self.own is not None:
            self.buses[self.own].drain()
            return
        for bus in self.buses.values():
            bus.drain()


class FullCarNode(BlockNode):
    """The full car's plant for the four corners of a vehicle."""

    block = NODE_NAME
    inputs = (
        *(Input(corner_topic(corner, ROAD_PROFILE)) for corner in CORNERS),
        *(Input(corner_topic(corner, LINKAGE_FORCE), lag=1, first_step=1) for corner in CORNERS),
    )
    pipelined_inputs = (
        *(Input(corner_topic(corner, ROAD_PROFILE), ahead=1) for corner in CORNERS),
        *(Input(corner_topic(corner, LINKAGE_FORCE), lag=1, first_step=1) for corner in CORNERS),
    )
    steps_past_the_run = 1

    def __init__(self, **node_options: Any) -> None:
        super().__init__(**node_options)
        self.declare_parameter(
            "vehicle_file",
            "",
            ParameterDescriptor(
                description="The vehicle description the launcher wrote (body, corners)",
                read_only=True,
            ),
        )
        self.roads = [corner_topic(corner, ROAD_PROFILE).name for corner in CORNERS]
        self.forces = [corner_topic(corner, LINKAGE_FORCE).name for corner in CORNERS]
        self.states = [corner_topic(corner, PLANT_STATE) for corner in CORNERS]
        self.imus = [corner_topic(corner, BODY_IMU) for corner in CORNERS]
        self.predictions = [corner_topic(corner, PLANT_PREDICTION) for corner in CORNERS]
        self.sensitivities = [corner_topic(corner, PLANT_CORNER_SENSITIVITY) for corner in CORNERS]
        published = [*self.states, *self.imus, BODY_ACCEL]
        if self.pipelined:
            published += [*self.predictions, *self.sensitivities]
        for topic in published:
            self.publisher(topic)
        self.plant: FullCar | None = None
        self.mechanical_input_j = np.zeros(len(CORNERS))
        self._heights_m = np.zeros(len(CORNERS))
        self._forces_n = np.zeros(len(CORNERS))
        self._forces_before_n = np.zeros(len(CORNERS))

    def configure(self, config: Config) -> None:
        self.body, self.corner_configs = read_vehicle_file(
            Path(str(self.get_parameter("vehicle_file").value))
        )
        self.params = [quarter_car_parameters(corner) for corner in self.corner_configs]

    def on_step(self, step: int, messages: dict[str, Any]) -> None:
        roads = [messages[name] for name in self.roads]
        next_heights = None
        if self.pipelined and step < self.run_steps:
            next_heights = np.array([ahead[1] for _, ahead in roads])
            roads = [now for now, _ in roads]
        heights = np.array([road[1] for road in roads])
        if self.plant is None:
            self.plant = FullCar(
                self.body,
                self.params,
                [end_stops(config) for config in self.corner_configs],
                self.period_s,
                heights,
            )
        else:
            self._forces_before_n = self._forces_n
            self._forces_n = np.array([messages[name] for name in self.forces])
            self.mechanical_input_j -= self.plant.advance(self._heights_m, heights, self._forces_n)
        road_rates = (heights - self._heights_m) / self.period_s if step > 0 else heights * 0.0
        self._heights_m = heights
        if step >= self.run_steps:
            return
        observed = self.plant.observe(heights)
        require_finite(*observed.ravel().tolist(), *self.plant.body_accel.tolist())
        for corner, params in enumerate(self.params):
            state = QuarterCarState(*observed[corner].tolist())
            joints = plant_joints(
                state,
                float(road_rates[corner]),
                params.body_mass_kg,
                params.wheel_mass_kg,
                float(self._forces_n[corner]),
            )
            self.send(self.states[corner], step, joints)
            self.send(self.imus[corner], step, state.body_accel_mps2 + GRAVITY_MPS2)
        self.send(BODY_ACCEL, step, tuple(self.plant.body_accel.tolist()))
        if next_heights is not None:
            self._send_prediction(step, heights, next_heights)

    def _send_prediction(self, step: int, heights: np.ndarray, next_heights: np.ndarray) -> None:
        """Each corner's state at ``t_k+1`` under the forces held now, and its change per newton
        of each corner's force over the step (pipelined; ``model.full_car.full_car_predict``)."""
        assert self.plant is not None
        probes = np.array(
            [
                prediction_probe_n(float(held), float(before))
                for held, before in zip(self._forces_n, self._forces_before_n, strict=True)
            ]
        )
        prediction, sensitivity = self.plant.predict(heights, next_heights, probes)
        require_finite(*prediction.ravel().tolist(), *sensitivity.ravel().tolist())
        next_rates = (next_heights - heights) / self.period_s
        for corner, params in enumerate(self.params):
            masses = (params.body_mass_kg, params.wheel_mass_kg)
            state = QuarterCarState(*prediction[corner].tolist())
            force = float(self._forces_n[corner])
            self.send(
                self.predictions[corner],
                step,
                plant_joints(state, float(next_rates[corner]), *masses, force),
            )
            per_corner = tuple(
                plant_joints(
                    QuarterCarState(*sensitivity[corner, other].tolist()),
                    0.0,
                    *masses,
                    1.0 if other == corner else 0.0,
                )
                for other in range(len(CORNERS))
            )
            self.send(self.sensitivities[corner], step, per_corner)

    def ledger_values(self) -> dict[str, float | int]:
        values: dict[str, float | int] = {}
        plant = self.plant
        for index, corner in enumerate(CORNERS):
            ledger = {
                "mechanical_input_j": self.mechanical_input_j[index],
                "air_time_s": 0.0 if plant is None else plant.air_time_s[index],
                "end_stop_time_s": 0.0 if plant is None else plant.end_stop_time_s[index],
                "end_stop_j": 0.0 if plant is None else plant.end_stop_j[index],
            }
            values.update({f"{corner}.{key}": float(value) for key, value in ledger.items()})
        return values


def main(args: list[str] | None = None) -> int:
    """Console entry point ``full_car``."""
    return run_node(FullCarNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
