"""A vehicle's whole-car figures from its monitors: the body's ride from ``/vehicle/body``
(``BodyWatch``), the shared bus's audit, and which node stands in for a corner's plant and bus.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from suspension_regen.blocks import step_count
from suspension_regen.config import Config
from suspension_regen.graph.monitor import RunMonitor
from suspension_regen.graph.processes import VEHICLE_MONITOR_NAMESPACE
from suspension_regen.graph.step_values import PENDING_STEPS
from suspension_regen.model.energy import (
    RECTIFIER_SUPERCAP_TERMS,
    linkage_generator_term_names,
    shared_bus_audit,
)
from suspension_regen.nodes import cdr
from suspension_regen.nodes import interfaces as ifc


class BodyWatch:
    """Takes (and records) a full car's ``/vehicle/body/accel`` into its ride metrics."""

    def __init__(self, node: Any, body: Any, config: Config, recorder: Any) -> None:
        from suspension_regen.metrics import BodyRide

        self.ride = BodyRide(body, float(config["sim.rate_hz"]))
        self.steps = step_count(config)
        self.count = 0
        self.rate_hz = float(config["sim.rate_hz"])
        self.gaps: list[str] = []
        self._pending: list[tuple[float, float, float]] = []
        self.recorder = recorder
        self.taken_by: list[RunMonitor] = []
        """The corners' monitors, whose word to their roads counts this watch's steps."""
        if recorder is not None:
            recorder.add_topic(ifc.BODY_ACCEL.name, ifc.BODY_ACCEL.type)
        if node is not None:
            node.create_subscription(
                ifc.BODY_ACCEL.type, ifc.BODY_ACCEL.name, self.receive, ifc.STEP_QOS, raw=True
            )

    def receive(self, data: bytes) -> None:
        step = ifc.step_of_bytes(data, self.rate_hz)
        if step != self.count:
            self.gaps.append(f"{ifc.BODY_ACCEL.name}: step {step} after {self.count - 1}")
        self.count += 1
        if self.recorder is not None:
            self.recorder.write(ifc.BODY_ACCEL.name, data, cdr.stamp_ns(data))
        self._pending.append(ifc.body_accel_of(data))
        if len(self._pending) >= PENDING_STEPS:
            self.flush()
        if self.count % ifc.TAKEN_EVERY_STEPS == 0:
            for monitor in self.taken_by:
                monitor.say_taken()

    def flush(self) -> None:
        if self._pending:
            self.ride.add(np.array(self._pending))
            self._pending.clear()

    def complete(self) -> bool:
        return self.count >= self.steps


def shared_bus_metrics(monitors: list[RunMonitor]) -> dict[str, float]:
    """A shared bus's whole-vehicle audit from the corners' final reports (``{}`` until every
    corner's nodes have reported their ledgers)."""
    if not all(monitor.has_ledgers() for monitor in monitors):
        return {}
    chains = [m for m in monitors if m.config.has_energy_chain]
    if not chains:
        return {}
    linkages = [monitor.reports["linkage_generator"].numbers for monitor in chains]
    plants = [monitor.reports["quarter_car"].numbers for monitor in chains]
    storage = chains[0].reports["rectifier_supercap"].numbers
    audit = shared_bus_audit(
        [plant["mechanical_input_j"] for plant in plants],
        [{key: linkage[key] for key in linkage_generator_term_names()} for linkage in linkages],
        [plant["end_stop_j"] for plant in plants],
        {key: storage[key] for key in RECTIFIER_SUPERCAP_TERMS},
        chains[0].steps,
        sum(int(linkage["engaged_steps"]) for linkage in linkages),
        sum(int(linkage["end_stop_steps"]) for linkage in linkages),
        max(linkage["peak_dc_current_a"] for linkage in linkages),
        storage["final_capacitor_voltage_v"],
    )
    return {"vehicle.energy_balance_error": audit.relative_error}


def vehicle_stand_ins(body: bool, shared_bus: bool) -> dict[str, str]:
    """The corners' nodes that a vehicle's own nodes under ``/vehicle`` replace, with the full
    name of each replacement: a body's ``full_car`` for the plants, a shared bus's one
    ``rectifier_supercap`` for the buses (``RunMonitor``'s ``stand_ins``)."""
    stand_ins = {}
    if body:
        stand_ins["quarter_car"] = f"{VEHICLE_MONITOR_NAMESPACE}/full_car"
    if shared_bus:
        stand_ins["rectifier_supercap"] = f"{VEHICLE_MONITOR_NAMESPACE}/rectifier_supercap"
    return stand_ins
