"""The full car's blocks composed in a compiled loop, in the graph's exchange order, as
``model.chain`` composes one corner's.

Each step: the four roads' samples one step ahead, the plant's corners observed
(``full_car.full_car_observe``), each corner's energy chain (``chain.corner_chain_step``; on a
shared bus ``chain.corner_linkage_step`` and one bus for the four), and the plant advanced under
the four forces (``full_car.full_car_advance``: each phase exact, the changes of phase located
inside the step). These are the steps the graph's ``full_car`` node takes through ``FullCar``.
In the pipelined exchange each corner's linkage and controller step instead from the plant's
prediction of the step before, corrected with every corner's change of force
(``chain.corner_linkage_step_pipelined``), and the plant predicts the next step
(``full_car.full_car_predict``).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from suspension_regen.model.arrays import FloatArray
from suspension_regen.model.chain import (
    ENERGY_WIDTH,
    MECHANICAL_INPUT_J,
    PLANT_WIDTH,
    X_FORCE,
    X_FORCE_BEFORE,
    X_PREDICTION,
    X_STARTED,
    corner_bus_step,
    corner_chain_step,
    corner_linkage_step,
    corner_linkage_step_pipelined,
)
from suspension_regen.model.compiled import kernel
from suspension_regen.model.full_car import (
    CORNER_COUNT,
    CORNER_OUTPUTS,
    FullCarKernelState,
    corrected_corner_state,
    full_car_advance,
    full_car_observe,
    full_car_predict,
)
from suspension_regen.model.quarter_car import prediction_probe_n
from suspension_regen.model.rectifier_supercap import rectifier_supercap_step
from suspension_regen.model.road import road_step

RAN, DIVERGED = range(2)
"""How :func:`run_full_car_steps` ended: every step taken; the state of the step it returned
at is no longer finite."""


@kernel
def _begin_step(
    roads: tuple,  # type: ignore[type-arg]
    samples: FloatArray,
    upcoming: FloatArray,
    heights: FloatArray,
    next_heights: FloatArray,
    plant: FullCarKernelState,
    states: FloatArray,
    body_accel: FloatArray,
) -> None:
    """A step's start in either exchange: each road's sample at the step's end into
    ``upcoming``, the heights now and then, the corners' states and the body's accelerations."""
    for corner in range(CORNER_COUNT):
        road_step(roads[corner][0], roads[corner][1], upcoming[corner])
        heights[corner] = samples[corner, 2]
        next_heights[corner] = upcoming[corner, 2]
    full_car_observe(plant, heights, states, body_accel)


@kernel
def _shared_bus_step(
    shared_bus: tuple[FloatArray, FloatArray],
    charge_c: float,
    square_a2s: float,
    bus: FloatArray,
    with_chain: NDArray[np.bool_],
    tables: FloatArray,
    index: int,
) -> None:
    """The one bus of the four corners taking their summed charge, its columns into each
    corner's row."""
    rectifier_supercap_step(shared_bus[0], shared_bus[1], charge_c, square_a2s, bus)
    for corner in range(CORNER_COUNT):
        if with_chain[corner]:
            row = tables[corner, index]
            row[PLANT_WIDTH + 17] = bus[0]
            row[PLANT_WIDTH + 18] = bus[1]
            row[PLANT_WIDTH + 19] = bus[2]


@kernel
def _end_step(
    plant: FullCarKernelState,
    heights: FloatArray,
    next_heights: FloatArray,
    samples: FloatArray,
    upcoming: FloatArray,
    states: FloatArray,
    forces: FloatArray,
    works: FloatArray,
    records: FloatArray,
    tables: FloatArray,
    index: int,
) -> bool:
    """A step's end in either exchange: the plant advanced under the four forces, each corner's
    row of the plant filled and its work booked, the roads moved on; whether it stayed
    finite."""
    full_car_advance(plant, heights, next_heights, forces, works)
    for corner in range(CORNER_COUNT):
        row = tables[corner, index]
        row[:4] = samples[corner]
        row[4:13] = states[corner]
        row[13], row[14] = forces[corner], works[corner]
        records[corner, MECHANICAL_INPUT_J] -= works[corner]
        total = 0.0
        for column in range(PLANT_WIDTH + ENERGY_WIDTH):
            total += row[column]
        if not math.isfinite(total):
            return False
    samples[:] = upcoming
    return True


@kernel
def _seen_state(
    carried: FloatArray, sensitivity: FloatArray, corner: int, seen: FloatArray
) -> None:
    """What a corner's linkage and controller step from in the pipelined exchange: its predicted
    state corrected with every corner's change of force over the step before (at the first
    step, the plant at rest)."""
    own = carried[corner]
    if own[X_STARTED] == 0.0:
        seen[:] = 0.0
        return
    changes = np.zeros(CORNER_COUNT)
    for other in range(CORNER_COUNT):
        changes[other] = carried[other, X_FORCE] - carried[other, X_FORCE_BEFORE]
    corrected_corner_state(
        own[X_PREDICTION : X_PREDICTION + CORNER_OUTPUTS], sensitivity[corner], changes, seen
    )


@kernel
def _carry_prediction(
    plant: FullCarKernelState,
    heights: FloatArray,
    next_heights: FloatArray,
    forces: FloatArray,
    carried: FloatArray,
    sensitivity: FloatArray,
) -> None:
    """The plant's prediction of every corner a step ahead, and their sensitivities, into what
    the pipelined exchange carries to the next step, with the step's forces."""
    probes = np.zeros(CORNER_COUNT)
    for corner in range(CORNER_COUNT):
        probes[corner] = prediction_probe_n(
            carried[corner, X_FORCE], carried[corner, X_FORCE_BEFORE]
        )
    prediction = np.zeros((CORNER_COUNT, CORNER_OUTPUTS))
    full_car_predict(plant, heights, next_heights, probes, prediction, sensitivity)
    for corner in range(CORNER_COUNT):
        own = carried[corner]
        own[X_PREDICTION : X_PREDICTION + CORNER_OUTPUTS] = prediction[corner]
        own[X_FORCE_BEFORE], own[X_FORCE] = own[X_FORCE], forces[corner]
        own[X_STARTED] = 1.0


@kernel
def run_full_car_steps(
    start: int,
    stop: int,
    samples: FloatArray,
    upcoming: FloatArray,
    roads: tuple,  # type: ignore[type-arg]
    plant: FullCarKernelState,
    with_chain: NDArray[np.bool_],
    chains: tuple,  # type: ignore[type-arg]
    shared: bool,
    shared_bus: tuple[FloatArray, FloatArray],
    states: FloatArray,
    forces: FloatArray,
    works: FloatArray,
    harvest: FloatArray,
    bus: FloatArray,
    records: FloatArray,
    tables: FloatArray,
    body_accel: FloatArray,
    period: float,
    pipelined: bool,
    carried: FloatArray,
    sensitivity: FloatArray,
) -> tuple[int, int]:
    """Steps ``start`` to ``stop`` of a block (rows of ``tables``, each corner's, and of
    ``body_accel``) from the roads' ``samples``; returns where it ended and how (:data:`RAN`,
    :data:`DIVERGED`).

    ``pipelined`` (``sim.exchange: pipelined``): each corner's blocks step from the others'
    outputs of the step before, as a quarter car's do (``chain.run_steps_pipelined``).
    ``carried`` holds each corner's row of what the exchange carries (``chain`` slots ``X_``,
    its prediction among them) and ``sensitivity[i, j]`` corner ``i``'s predicted state per
    newton of corner ``j``'s force (``full_car.full_car_predict``): each corner's linkage and
    controller step from its prediction corrected with every corner's change of force, and the
    plant advances under the four forces as in sequential."""
    heights = np.zeros(CORNER_COUNT)
    next_heights = np.zeros(CORNER_COUNT)
    seen = np.zeros(CORNER_OUTPUTS)
    for index in range(start, stop):
        _begin_step(
            roads, samples, upcoming, heights, next_heights, plant, states, body_accel[index]
        )
        charge_c = square_a2s = 0.0
        for corner in range(CORNER_COUNT):
            forces[corner] = 0.0
            if not with_chain[corner]:
                continue
            energy = tables[corner, index, PLANT_WIDTH:]
            chain, record = chains[corner], records[corner]
            if pipelined:
                _seen_state(carried, sensitivity, corner, seen)
                forces[corner] = corner_linkage_step_pipelined(
                    chain, carried[corner], seen, harvest, energy, period, record
                )
                if not shared:
                    corner_bus_step(chain, harvest, bus, energy, record)
            elif shared:
                forces[corner] = corner_linkage_step(
                    chain, states[corner], harvest, energy, period, record
                )
            else:
                forces[corner] = corner_chain_step(
                    chain, states[corner], harvest, bus, energy, period, record
                )
            if shared:
                charge_c += harvest[9]
                square_a2s += harvest[10]
        if shared:
            _shared_bus_step(shared_bus, charge_c, square_a2s, bus, with_chain, tables, index)
        if pipelined:
            _carry_prediction(plant, heights, next_heights, forces, carried, sensitivity)
        if not _end_step(
            plant,
            heights,
            next_heights,
            samples,
            upcoming,
            states,
            forces,
            works,
            records,
            tables,
            index,
        ):
            return index, DIVERGED
    return stop, RAN


__all__ = ["DIVERGED", "RAN", "run_full_car_steps"]
