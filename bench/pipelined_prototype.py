"""Prototype for issue 26 item 1: how far a pipelined exchange, with the linkage's force carried
one step on by its sensitivities, lands from today's sequential exchange.

The blocks are stepped from Python (as ``simulation.step_blocks`` does) in two ways:

- ``sequential``: today's order within a step; the plant holds the force the linkage-generator
  computed from the plant's state at ``t_k``.
- ``pipelined``: what each node would know if every node took only inputs stamped one step
  earlier. The controller commands step ``k`` from the state at ``t_k-1`` (a digital
  controller's one-sample delay), and the linkage-generator takes the bus as it stood one step
  earlier. The plant does not wait for the linkage's step ``k``: it takes the linkage's force of
  step ``k - 1`` with that force's sensitivities to the strut's travel, rate and acceleration and
  to the commanded force (found here by finite differences on a copy of the linkage's state). It
  carries the force to its own state at ``t_k`` and to the step's command (which the controller
  published a step earlier), and solves the acceleration term against its own acceleration,
  which is affine in the force. That is stable however large the reflected inertia. The
  linkage's step ``k`` then runs on the plant's state at ``t_k`` as today, and its force is
  what the next step carries on.

The audit's residual is not closed in the prototype: the work of the carried force against the
linkage's own booking is reported instead. Each drive prints the sequential metrics and the
pipelined ones' relative difference, with all three delays and with each alone (``command``,
``bus``, ``force``), so that each delay's share of the difference shows, and the carried force
without its command term (``force, state only``).

    .venv/bin/python bench/pipelined_prototype.py [--duration S] [--set KEY=VALUE ...]
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

from suspension_regen.blocks import (
    build_controller,
    build_linkage_generator,
    build_quarter_car,
    build_rectifier_supercap,
    build_road,
    step_count,
)
from suspension_regen.config import resolve

DRIVES: tuple[tuple[str, list[str]], ...] = (
    ("Table 3, grade B at 40 km/h", []),
    (
        "grade D at 50 km/h, regen, dual",
        [
            "road_profile.grade=D",
            "road_profile.speed_kmh=50",
            "active_controller.mode=regen",
            "linkage_generator.clutch=dual",
        ],
    ),
    (
        "grade E at 80 km/h, semi-skyhook",
        [
            "road_profile.grade=E",
            "road_profile.speed_kmh=80",
            "active_controller.mode=semi_skyhook",
        ],
    ),
)
STEP_V, STEP_A, STEP_X, STEP_U = 1e-4, 1e-2, 1e-6, 1e-2


def _snapshot(linkage: Any) -> list[np.ndarray]:
    return [linkage.state, linkage.generator.current_state, linkage.ledger.electrical.values]


def _sensitivities(linkage: Any, inputs: tuple[Any, ...]) -> tuple[float, ...]:
    """dF/dx, dF/dv, dF/da and dF/du (the commanded force) of the linkage's step from
    ``inputs``, its state left as it was."""
    arrays = _snapshot(linkage)
    saved = [array.copy() for array in arrays]

    def force_from(given: tuple[Any, ...]) -> float:
        force = linkage.step(*given).force_n
        for array, kept in zip(arrays, saved, strict=True):
            array[:] = kept
        return force

    base = force_from(inputs)
    slopes = []
    for slot, delta in ((0, STEP_X), (1, STEP_V), (2, STEP_A), (5, STEP_U)):
        moved = list(inputs)
        moved[slot] += delta
        slopes.append((force_from(tuple(moved)) - base) / delta)
    return tuple(slopes)


def drive(
    overrides: list[str],
    duration_s: float,
    pipelined: bool,
    parts: frozenset[str] = frozenset({"command", "bus", "force"}),
    carried: frozenset[str] = frozenset({"command"}),
) -> dict[str, float]:
    config = resolve(None, overrides, duration_s)
    road = build_road(config)
    sample = road.step()
    plant = build_quarter_car(config, sample.height_m)
    controller = build_controller(config)
    linkage = build_linkage_generator(config)
    storage = build_rectifier_supercap(config)
    mb, mw = config["quarter_car.body_mass_kg"], config["quarter_car.wheel_mass_kg"]
    strut = 1.0 / mb + 1.0 / mw
    sums = {"body": 0.0, "tire": 0.0, "harvested": 0.0, "spent": 0.0, "mismatch": 0.0}
    held = 0.0
    last: tuple[float, tuple[float, ...], tuple[float, ...]] | None = None
    previous_state = None
    bus_before = storage.thevenin()
    steps = step_count(config)
    for _ in range(steps):
        upcoming = road.step()
        state = plant.observe(sample.height_m)
        sums["body"] += state.body_accel_mps2**2
        sums["tire"] += state.dynamic_tire_load_n**2
        now = (
            state.suspension_travel_m,
            state.body_velocity_mps - state.wheel_velocity_mps,
            state.body_accel_mps2 - state.wheel_accel_mps2,
        )
        delayed = pipelined and previous_state is not None and "command" in parts
        command_from = previous_state if delayed and previous_state is not None else state
        command = controller.step(command_from, storage.capacitor_voltage_v)
        bus = bus_before if pipelined and "bus" in parts else storage.thevenin()
        inputs = (*now, *bus, command.force_n, command.drive)
        if pipelined and last is not None and "force" in parts:
            force_then, (x0, v0, a0, u0), (sx, sv, sa, su) = last
            if "command" not in carried:
                su = 0.0
            # F = F0 + sx dx + sv dv + sa (a(F) - a0) + su du, a(F) = a_held + strut (F - held)
            free = (
                su * (command.force_n - u0)
                + force_then
                + sx * (now[0] - x0)
                + sv * (now[1] - v0)
                + sa * (now[2] - strut * held - a0)
            )
            force = free / (1.0 - sa * strut)
        else:
            force = None
        if pipelined:
            slopes = _sensitivities(linkage, inputs)
        bus_before = storage.thevenin()
        harvest = linkage.step(*inputs)
        storage.step(harvest.dc_charge_c, harvest.dc_square_a2s)
        sums["harvested"] += max(harvest.dc_energy_j, 0.0)
        sums["spent"] += max(-harvest.dc_energy_j, 0.0)
        if force is None:
            force = harvest.force_n
        if pipelined:
            last = (harvest.force_n, (*now, command.force_n), slopes)
        travel = now[1] / config["sim.rate_hz"]
        sums["mismatch"] += (force - harvest.force_n) * travel
        plant.advance(sample.height_m, upcoming.height_m, force)
        held = force
        previous_state = state
        sample = upcoming
    return {
        "rms_body_accel_mps2": math.sqrt(sums["body"] / steps),
        "rms_dynamic_tire_load_n": math.sqrt(sums["tire"] / steps),
        "harvested_energy_j": sums["harvested"],
        "actuation_energy_j": sums["spent"],
        "net_energy_j": sums["harvested"] - sums["spent"],
        "force_work_mismatch_j": sums["mismatch"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    drives = DRIVES if not args.set else (("given", args.set),)
    for name, overrides in drives:
        sequential = drive(overrides, args.duration, pipelined=False)
        ways = {
            "all": (frozenset({"command", "bus", "force"}), frozenset({"command"})),
            "command": (frozenset({"command"}), frozenset({"command"})),
            "bus": (frozenset({"bus"}), frozenset({"command"})),
            "force": (frozenset({"force"}), frozenset({"command"})),
            "force, state only": (frozenset({"force"}), frozenset()),
        }
        results = {
            way: drive(overrides, args.duration, True, parts, carried)
            for way, (parts, carried) in ways.items()
        }
        print(f"\n{name} ({args.duration:g} s): pipelined against sequential, all delays and each")
        for key, value in sequential.items():
            changes = "  ".join(
                f"{way} {(result[key] - value) / abs(value) if value else math.nan:+7.2%}"
                for way, result in results.items()
            )
            print(f"  {key:<26} {value:11.5g}  {changes}")


if __name__ == "__main__":
    main()
