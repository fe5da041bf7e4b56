"""The full car's blocks composed in a compiled loop, in the graph's exchange order, as
``model.chain`` composes one corner's.

Each step: the four roads' samples one step ahead, the plant's corners observed
(``full_car.full_car_observe``), each corner's energy chain (``chain.corner_chain_step``; on a
shared bus ``chain.corner_linkage_step`` and one bus for the four), and the plant advanced under
the four forces (``full_car.full_car_advance``: each phase exact, the changes of phase located
inside the step). These are the steps the graph's ``full_car`` node takes through ``FullCar``.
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
    corner_chain_step,
    corner_linkage_step,
)
from suspension_regen.model.compiled import kernel
from suspension_regen.model.full_car import (
    CORNER_COUNT,
    FullCarKernelState,
    full_car_advance,
    full_car_observe,
)
from suspension_regen.model.rectifier_supercap import rectifier_supercap_step
from suspension_regen.model.road import road_step

RAN, DIVERGED = range(2)
"""How :func:`run_full_car_steps` ended: every step taken; the state of the step it returned
at is no longer finite."""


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
) -> tuple[int, int]:
    """Steps ``start`` to ``stop`` of a block (rows of ``tables``, each corner's, and of
    ``body_accel``) from the roads' ``samples``; returns where it ended and how (:data:`RAN`,
    :data:`DIVERGED`)."""
    heights = np.zeros(CORNER_COUNT)
    next_heights = np.zeros(CORNER_COUNT)
    for index in range(start, stop):
        for corner in range(CORNER_COUNT):
            road_step(roads[corner][0], roads[corner][1], upcoming[corner])
            heights[corner] = samples[corner, 2]
            next_heights[corner] = upcoming[corner, 2]
        full_car_observe(plant, heights, states, body_accel[index])
        charge_c = square_a2s = 0.0
        for corner in range(CORNER_COUNT):
            forces[corner] = 0.0
            if not with_chain[corner]:
                continue
            energy = tables[corner, index, PLANT_WIDTH:]
            if shared:
                forces[corner] = corner_linkage_step(
                    chains[corner], states[corner], harvest, energy, period, records[corner]
                )
                charge_c += harvest[9]
                square_a2s += harvest[10]
            else:
                forces[corner] = corner_chain_step(
                    chains[corner], states[corner], harvest, bus, energy, period, records[corner]
                )
        if shared:
            rectifier_supercap_step(shared_bus[0], shared_bus[1], charge_c, square_a2s, bus)
            for corner in range(CORNER_COUNT):
                if with_chain[corner]:
                    row = tables[corner, index]
                    row[PLANT_WIDTH + 17] = bus[0]
                    row[PLANT_WIDTH + 18] = bus[1]
                    row[PLANT_WIDTH + 19] = bus[2]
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
                return index, DIVERGED
        samples[:] = upcoming
    return stop, RAN


__all__ = ["DIVERGED", "RAN", "run_full_car_steps"]
