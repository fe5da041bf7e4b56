"""Offline runner: the model blocks composed with the node graph's exchange semantics.

Every block steps once per exchange period ``1 / sim.rate_hz`` and hands on one
value per signal per step, in the order the graph's messages flow within a step:

1. the road reports its sample at ``t_k`` and, one step ahead, at ``t_k+1`` (the
   road ahead of the tyre is known; the plant ramps between the two);
2. the quarter car reports its state at ``t_k`` (with that road height);
3. the controller turns that state into the actuator force for the step;
4. the quarter car holds the force over the period and advances to ``t_k+1``.

The plant starts at rest in static equilibrium on the first road sample.
"""

from __future__ import annotations

from array import array
from dataclasses import dataclass
from typing import Any

import numpy as np

from suspension_regen.blocks import build_road, period_s, quarter_car_parameters, step_count
from suspension_regen.config import Config
from suspension_regen.metrics import compute_metrics
from suspension_regen.model.controller import make_controller
from suspension_regen.model.quarter_car import QuarterCar, QuarterCarState
from suspension_regen.model.road import RoadSample

TRACE_COLUMNS: tuple[str, ...] = RoadSample._fields + QuarterCarState._fields + ("actuator_force_n", "actuator_work_j")


@dataclass(frozen=True)
class RunResult:
    """Time series of every signal, one row per exchange step, and the run's metrics."""

    config: Config
    trace: dict[str, np.ndarray]
    metrics: dict[str, Any]


def simulate(config: Config) -> RunResult:
    """Run the blocks for ``sim.duration_s`` and compute the metrics."""
    road = build_road(config)
    controller = make_controller(config["active_controller.mode"])
    first = road.step()
    plant = QuarterCar(quarter_car_parameters(config), period_s(config), first.height_m)
    values = array("d")
    sample = first
    for _ in range(step_count(config)):
        upcoming = road.step()
        state = plant.observe(sample.height_m)
        force = controller.step(state)
        work = plant.advance(sample.height_m, upcoming.height_m, force)
        values.extend(sample)
        values.extend(state)
        values.append(force)
        values.append(work)
        sample = upcoming
    table = np.frombuffer(values, dtype=float).reshape(-1, len(TRACE_COLUMNS))
    trace = {name: table[:, column] for column, name in enumerate(TRACE_COLUMNS)}
    return RunResult(config=config, trace=trace, metrics=compute_metrics(trace, config))
