"""The blocks of one corner composed in a compiled loop, with the node graph's exchange semantics.

Each step, in the order the graph's messages flow within it (see ``suspension_regen.simulation``):
the road's sample now and one step ahead, the plant's state with this step's road height, the
controller's command from that state and the capacitor voltage after the previous step, the
linkage-generator's response to the state, the command and the bus as it stood, the bus taking
the linkage's charge, and the plant advancing under the linkage's force. Every block is its own
compiled step (``road_step``, ``plant_observe`` / ``plant_advance``, ``controller_step``,
``linkage_generator_step``, ``rectifier_supercap_step``), the same ones the nodes call; this loop
only hands their outputs on, and writes one row per step of the run's trace.
"""

from __future__ import annotations

import math

import numpy as np

from suspension_regen.model.arrays import FloatArray
from suspension_regen.model.compiled import kernel
from suspension_regen.model.controller import (
    K_FORCE_LIMIT,
    command_law,
    controller_step,
    corrected_command,
)
from suspension_regen.model.linkage_generator import OUTPUT_SLOTS, linkage_generator_step
from suspension_regen.model.quarter_car import (
    S_HELD_FORCE,
    PlantArrays,
    corrected_state,
    plant_advance,
    plant_observe,
    plant_predict,
    prediction_probe_n,
)
from suspension_regen.model.rectifier_supercap import rectifier_supercap_step, thevenin
from suspension_regen.model.road import RoadArrays, road_step

PLANT_WIDTH = 15
"""Trace columns of the road and plant: the road sample (4), the plant state (9), the actuator's
force and work."""
ENERGY_WIDTH = 20
"""Trace columns of the energy chain (``simulation.EnergyRow``)."""
(
    ROAD_PROFILE_BLOCK,
    QUARTER_CAR_BLOCK,
    ACTIVE_CONTROLLER_BLOCK,
    LINKAGE_GENERATOR_BLOCK,
    RECTIFIER_SUPERCAP_BLOCK,
) = range(5)
"""Where a step was, for the message of a block that fails."""
ChainArrays = tuple[FloatArray, ...]
"""A corner's energy chain as the compiled steps take it, nine arrays in order: the controller's
state and parameters, the linkage-generator's state and parameters, its machine's phase currents,
electrical tally and parameters, the bus's state and parameters (``blocks.chain_arrays``)."""
(
    AT_STEP,
    AT_BLOCK,
    MECHANICAL_INPUT_J,
    DIVERGED,
) = range(4)
"""Slots of the loop's own record: the step and block it is in, the work the suspension did on the
linkage (the energy audit's input), and whether a step's state was no longer finite."""
(
    X_STARTED,
    X_FORCE,
    X_FORCE_BEFORE,
    X_COMMAND,
    X_DRIVE,
    X_BUS_V,
    X_BUS_OHM,
    X_CAPACITOR_V,
    X_LAW_FORCE,
) = range(9)
X_PREDICTION, X_SENSITIVITY, X_SEEN, X_GRADIENT = 9, 18, 27, 36
EXCHANGE_SLOTS = 40
"""Slots of what the pipelined exchange carries from one step to the next, as the nodes' messages
of the step before do: whether the blocks have stepped once, the linkage's last two forces, the
controller's command and drive, the bus as it stood, the law's force behind the command, the
plant's prediction and its sensitivity (``QuarterCarState``'s 9 fields each), the state the
linkage and the controller last stepped from, and the law's gradient (4)."""


@kernel
def corner_linkage_generator_step(
    chain: ChainArrays,
    state: FloatArray,
    source_v: float,
    source_ohm: float,
    command: float,
    drive: float,
    harvest: FloatArray,
) -> None:
    """A corner's linkage-generator stepped from the plant's ``state`` (``QuarterCarState``'s
    fields), the bus's Thevenin source and the controller's command, its output into
    ``harvest``."""
    linkage_s, linkage_p, currents, tally, generator_p = chain[2:7]
    linkage_generator_step(
        linkage_s,
        linkage_p,
        currents,
        tally,
        generator_p,
        state[6],
        state[0] - state[1],
        state[4] - state[5],
        source_v,
        source_ohm,
        command,
        drive,
        harvest,
    )


@kernel
def corner_linkage_step(
    chain: ChainArrays,
    state: FloatArray,
    harvest: FloatArray,
    energy: FloatArray,
    period: float,
    record: FloatArray,
) -> float:
    """One corner's controller and linkage-generator in one step, from the plant's observed
    ``state`` and the bus as it stood after the previous step: the linkage's output in
    ``harvest``, the step's energy columns but the bus's into ``energy``; returns the linkage's
    force on the plant."""
    controller_s, controller_k = chain[0], chain[1]
    storage_s, storage_q = chain[7], chain[8]
    record[AT_BLOCK] = ACTIVE_CONTROLLER_BLOCK
    command, drive = controller_step(
        controller_s, controller_k, state[0], state[1], state[6], state[7], storage_s[0]
    )
    record[AT_BLOCK] = LINKAGE_GENERATOR_BLOCK
    source_v, source_ohm = thevenin(storage_s, storage_q)
    corner_linkage_generator_step(chain, state, source_v, source_ohm, command, drive, harvest)
    energy[0], energy[1] = command, drive
    linkage_energy_columns(harvest, period, energy)
    return float(harvest[0])


@kernel
def linkage_energy_columns(harvest: FloatArray, period: float, energy: FloatArray) -> None:
    """The linkage-generator's columns of a step's energy row (``simulation.EnergyRow``, after
    the command and the drive, before the bus's) from its step's output ``harvest``."""
    energy[2:11] = harvest[:9]
    energy[11], energy[12], energy[13] = harvest[14], harvest[15], harvest[16]
    energy[14] = harvest[11]
    energy[15] = harvest[12] / period
    energy[16] = harvest[13] / period


@kernel
def corner_chain_step(
    chain: ChainArrays,
    state: FloatArray,
    harvest: FloatArray,
    bus: FloatArray,
    energy: FloatArray,
    period: float,
    record: FloatArray,
) -> float:
    """One corner's energy chain in one step (:func:`corner_linkage_step`, then the bus taking
    the linkage's charge); writes the step's energy columns into ``energy`` and returns the
    linkage's force on the plant. The one composition of a corner's chain, for a quarter car's
    loop and a vehicle's."""
    force = corner_linkage_step(chain, state, harvest, energy, period, record)
    corner_bus_step(chain, harvest, bus, energy, record)
    return force


@kernel
def corner_bus_step(
    chain: ChainArrays, harvest: FloatArray, bus: FloatArray, energy: FloatArray, record: FloatArray
) -> None:
    """A corner's own bus taking the charge its linkage delivered (``harvest``), the bus's
    columns of the step's energy row into ``energy``."""
    record[AT_BLOCK] = RECTIFIER_SUPERCAP_BLOCK
    rectifier_supercap_step(chain[7], chain[8], harvest[9], harvest[10], bus)
    energy[17], energy[18], energy[19] = bus[0], bus[1], bus[2]


@kernel
def begin_step(
    record: FloatArray,
    step: int,
    road_s: FloatArray,
    road_a: RoadArrays,
    upcoming: FloatArray,
    plant_s: FloatArray,
    plant_a: PlantArrays,
    sample: FloatArray,
    state: FloatArray,
) -> None:
    """Begin a step of either exchange: the road's sample at the step's end into ``upcoming``,
    and the plant's state at its start into ``state``."""
    record[AT_STEP] = step
    record[AT_BLOCK] = ROAD_PROFILE_BLOCK
    road_step(road_s, road_a, upcoming)
    record[AT_BLOCK] = QUARTER_CAR_BLOCK
    plant_observe(plant_s, plant_a, sample[2], state)


@kernel
def end_step(
    row: FloatArray,
    sample: FloatArray,
    state: FloatArray,
    force: float,
    work: float,
    upcoming: FloatArray,
    with_chain: bool,
    record: FloatArray,
) -> bool:
    """End a step of either exchange: fill the plant's part of its ``row``, move the road on to
    ``upcoming``, book the plant's work; returns whether the step stayed finite (if not,
    ``record[DIVERGED]`` is set)."""
    row[:4] = sample
    row[4:13] = state
    row[13], row[14] = force, work
    sample[:] = upcoming
    finite = math.isfinite(work + state[2] + state[1])
    if with_chain:
        record[MECHANICAL_INPUT_J] -= work
        total = 0.0
        for column in range(PLANT_WIDTH, PLANT_WIDTH + ENERGY_WIDTH):
            total += row[column]
        finite = finite and math.isfinite(total)
    if not finite:
        record[DIVERGED] = 1.0
    return finite


@kernel
def run_steps(
    steps: int,
    sample: FloatArray,
    road_s: FloatArray,
    road_a: RoadArrays,
    plant_s: FloatArray,
    plant_a: PlantArrays,
    with_chain: bool,
    chain: ChainArrays,
    record: FloatArray,
    first_step: int,
    table: FloatArray,
) -> int:
    """Run ``steps`` steps from the road sample ``sample`` (updated to the next one), one row of
    ``table`` per step; returns the steps done, which is fewer when a step's state was no longer
    finite (``record[DIVERGED]`` is then set, and that step's row is the next one)."""
    upcoming = np.zeros(4)
    state = np.zeros(9)
    harvest = np.zeros(OUTPUT_SLOTS)
    bus = np.zeros(8)
    period = road_a[0][1]
    for index in range(steps):
        begin_step(
            record, first_step + index, road_s, road_a, upcoming, plant_s, plant_a, sample, state
        )
        row = table[index]
        force = 0.0
        if with_chain:
            force = corner_chain_step(
                chain,
                state,
                harvest,
                bus,
                row[PLANT_WIDTH:],
                period,
                record,
            )
        record[AT_BLOCK] = QUARTER_CAR_BLOCK
        work = plant_advance(plant_s, plant_a, sample[2], upcoming[2], force)
        if not end_step(row, sample, state, force, work, upcoming, with_chain, record):
            return index
    return steps


@kernel
def corner_linkage_step_pipelined(
    chain: ChainArrays,
    carried: FloatArray,
    seen: FloatArray,
    harvest: FloatArray,
    energy: FloatArray,
    period: float,
    record: FloatArray,
) -> float:
    """One corner's linkage-generator and controller in a step of the pipelined exchange, from
    ``seen``, the plant's state at the step's start as the plant's prediction of the step before
    gives it, corrected with the forces over that step (at the first step, the plant at rest):
    the linkage applies the controller's command of the step before moved along its law's
    gradient by the state's change since (:func:`controller.corrected_command`) and takes the
    bus as it stood a step earlier; the controller then steps from ``seen`` and sends its law.
    ``carried`` is the corner's row of what the exchange carries (slots ``X_``); the linkage's
    output goes into ``harvest`` and the step's energy columns but the bus's into ``energy``;
    returns the linkage's force on the plant. The one composition of a pipelined corner, for a
    quarter car's loop and a full car's."""
    controller_s, controller_k = chain[0], chain[1]
    storage_s, storage_q = chain[7], chain[8]
    last_seen = carried[X_SEEN:X_GRADIENT]
    gradient = carried[X_GRADIENT:EXCHANGE_SLOTS]
    change = np.zeros(4)
    bus_v, bus_ohm, capacitor_v = carried[X_BUS_V], carried[X_BUS_OHM], carried[X_CAPACITOR_V]
    carried[X_BUS_V], carried[X_BUS_OHM] = thevenin(storage_s, storage_q)
    carried[X_CAPACITOR_V] = storage_s[0]
    if carried[X_STARTED] == 0.0:  # the first step: the bus as it starts
        bus_v, bus_ohm = carried[X_BUS_V], carried[X_BUS_OHM]
        capacitor_v = carried[X_CAPACITOR_V]
    relative = seen[0] - seen[1]
    change[0], change[1] = seen[0] - last_seen[0], seen[1] - last_seen[1]
    change[2], change[3] = seen[6] - last_seen[6], seen[7] - last_seen[7]
    record[AT_BLOCK] = LINKAGE_GENERATOR_BLOCK
    drive = carried[X_DRIVE]
    command = corrected_command(
        controller_k[K_FORCE_LIMIT], carried[X_LAW_FORCE], drive, gradient, change, relative
    )
    corner_linkage_generator_step(chain, seen, bus_v, bus_ohm, command, drive, harvest)
    force = float(harvest[0])
    linkage_energy_columns(harvest, period, energy)
    record[AT_BLOCK] = ACTIVE_CONTROLLER_BLOCK
    carried[X_COMMAND], carried[X_DRIVE] = controller_step(
        controller_s, controller_k, seen[0], seen[1], seen[6], seen[7], capacitor_v
    )
    carried[X_LAW_FORCE] = command_law(
        controller_s, controller_k, seen[0], seen[1], seen[6], seen[7], gradient
    )
    last_seen[:] = seen
    energy[0], energy[1] = carried[X_COMMAND], carried[X_DRIVE]
    return force


@kernel
def run_steps_pipelined(
    steps: int,
    sample: FloatArray,
    road_s: FloatArray,
    road_a: RoadArrays,
    plant_s: FloatArray,
    plant_a: PlantArrays,
    chain: ChainArrays,
    record: FloatArray,
    first_step: int,
    table: FloatArray,
    carried: FloatArray,
) -> int:
    """:func:`run_steps` with the pipelined exchange (``sim.exchange: pipelined``): each block
    steps from the others' outputs of the step before, as the graph's nodes then do, with
    ``carried`` (slots ``X_``) holding those outputs from one call to the next.

    - The plant advances under the linkage's force of the step before (as in sequential), and
      predicts its next state under the force it holds, with that prediction's change per newton
      (:func:`quarter_car.plant_predict`).
    - The linkage corrects the prediction of the step before with its own last two forces
      (exact wherever the plant kept one phase over the step), so it steps from the state the
      sequential exchange hands it; it applies the controller's command of the step before moved
      along its law's gradient by the state's change since
      (:func:`controller.corrected_command`), and sees the bus as it stood a step earlier.
    - The controller steps from the same corrected state and sends the law behind its command
      (:func:`controller.command_law`): a digital controller's one-sample delay, with the
      linear part of the law carried over it. A row's command and drive are the controller's
      of that step, as its messages carry them.
    - At the first step the linkage and the controller have heard nothing yet: they step from
      the plant at rest (``quarter_car.AT_REST``, as it starts) and the bus as it starts, the
      linkage with no command (drive off), as the nodes' first step does.
    """
    upcoming = np.zeros(4)
    state = np.zeros(9)
    seen = np.zeros(9)
    harvest = np.zeros(OUTPUT_SLOTS)
    bus = np.zeros(8)
    period = road_a[0][1]
    prediction = carried[X_PREDICTION:X_SENSITIVITY]
    sensitivity = carried[X_SENSITIVITY:X_SEEN]
    for index in range(steps):
        begin_step(
            record, first_step + index, road_s, road_a, upcoming, plant_s, plant_a, sample, state
        )
        row = table[index]
        energy = row[PLANT_WIDTH:]
        if carried[X_STARTED] != 0.0:
            corrected_state(
                prediction, sensitivity, carried[X_FORCE] - carried[X_FORCE_BEFORE], seen
            )
        else:
            seen[:] = 0.0
        force = corner_linkage_step_pipelined(chain, carried, seen, harvest, energy, period, record)
        corner_bus_step(chain, harvest, bus, energy, record)
        record[AT_BLOCK] = QUARTER_CAR_BLOCK
        probe = prediction_probe_n(carried[X_FORCE], carried[X_FORCE_BEFORE])
        plant_predict(
            plant_s,
            plant_a,
            sample[2],
            upcoming[2],
            plant_s[S_HELD_FORCE],
            probe,
            prediction,
            sensitivity,
        )
        carried[X_FORCE_BEFORE], carried[X_FORCE] = carried[X_FORCE], force
        carried[X_STARTED] = 1.0
        work = plant_advance(plant_s, plant_a, sample[2], upcoming[2], force)
        if not end_step(row, sample, state, force, work, upcoming, True, record):
            return index
    return steps
