"""The values of one corner's step topics as they come, in order, into the run's metrics (and,
if asked, its trace): what the run monitor and ``evaluate`` make of the messages of a run.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from suspension_regen.blocks import step_count
from suspension_regen.config import Config
from suspension_regen.metrics import MetricsAccumulator
from suspension_regen.model.energy import EnergyAudit
from suspension_regen.model.kinds import Drive
from suspension_regen.model.quarter_car import QuarterCarState
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.trace_columns import ENERGY_COLUMNS

PUBLISHED_ENERGY_COLUMNS = frozenset(
    {"commanded_force_n", "drive_mode", "linkage_force_n", "bus_power_w", "bus_voltage_v"}
    | {"bus_current_a"}
    | set(ifc.LinkageState._fields)
)
"""The energy chain's trace columns that its topics carry (the rest only ``simulate`` records)."""


PENDING_STEPS = 256
"""Steps of values the monitor queues before it hands them to the metrics as arrays (few enough
that a batch takes a fraction of a step's period)."""


_HAND_ON: dict[str, Callable[[MetricsAccumulator, list[np.ndarray]], None]] = {
    "road": lambda metrics, columns: metrics.add_road_arrays(*columns),
    "plant": lambda metrics, columns: metrics.add_plant(*columns),
    "power": lambda metrics, columns: metrics.add_energy(bus_power_w=columns[0]),
    "voltage": lambda metrics, columns: metrics.add_energy(bus_voltage_v=columns[0]),
    "command": lambda metrics, columns: metrics.add_energy(commanded_force_n=columns[0]),
    "force": lambda metrics, columns: metrics.add_energy(linkage_force_n=columns[0]),
}
"""How the values queued under each name reach the metrics."""


class _Pending:
    """The values of one kind queued for the metrics, in place (no object a step for the
    collector to walk); the first batch of each kind is cut shorter than the rest, so that the
    kinds' batches reach the metrics at different steps, never all in one."""

    __slots__ = ("count", "limit", "rows")

    def __init__(self, first_limit: int) -> None:
        self.rows: np.ndarray | None = None
        self.count = 0
        self.limit = first_limit


class StepValues:
    """One corner's step values taken into its metrics, kind by kind in batches, and (with
    ``keep_trace``) every step's signals kept for plots."""

    def __init__(self, config: Config, keep_trace: bool) -> None:
        self.config = config
        self.rate_hz = config["sim.rate_hz"]
        self.steps = step_count(config)
        self.columns: dict[str, np.ndarray] = {}
        self.keep_trace = keep_trace
        self.accumulator = MetricsAccumulator(config)
        self.energy_chain = config.has_energy_chain
        self._pending = {
            name: _Pending(PENDING_STEPS - index * PENDING_STEPS // len(_HAND_ON))
            for index, name in enumerate(_HAND_ON)
        }
        self._road_previous: tuple[float, float] | None = None
        self.masses = (config["quarter_car.body_mass_kg"], config["quarter_car.wheel_mass_kg"])
        handlers: dict[ifc.Topic, Callable[[int, Any], None]] = {
            ifc.ROAD_PROFILE: self._road,
            ifc.PLANT_STATE: self._plant,
            ifc.FORCE_COMMAND: self._command,
            ifc.DRIVE_MODE: self._drive,
            ifc.LINKAGE_STATE: self._linkage,
            ifc.LINKAGE_FORCE: self._force,
            ifc.ENERGY_POWER: self._power,
            ifc.STORAGE_BUS: self._bus,
            ifc.STORAGE_STATE: self._storage,
        }
        self.topics = tuple(handlers)
        """The topics whose values the metrics and the trace take."""
        self.taken = {topic.name: handler for topic, handler in handlers.items()}

    def take(self, name: str, step: int, values: Any) -> None:
        """Step ``step``'s values of topic ``name`` (one of :attr:`topics`)."""
        self.taken[name](step, values)

    def metrics(
        self, audit: EnergyAudit | None, air_time_s: float | None, end_stop_time_s: float | None
    ) -> dict[str, Any]:
        """The same metrics as ``simulate`` computes, from the values taken."""
        self.flush_all()
        return self.accumulator.metrics(audit, air_time_s, end_stop_time_s)

    def _queue(self, name: str, values: tuple[float, ...]) -> None:
        pending = self._pending[name]
        if pending.rows is None:
            pending.rows = np.empty((PENDING_STEPS, len(values)))
        pending.rows[pending.count] = values
        pending.count += 1
        if pending.count >= pending.limit:
            self._flush(name)

    def _flush(self, name: str) -> None:
        """Hand the values queued under ``name`` to the metrics as arrays."""
        pending = self._pending[name]
        if not pending.count or pending.rows is None:
            return
        rows = pending.rows[: pending.count]
        columns = [np.ascontiguousarray(rows[:, column]) for column in range(rows.shape[1])]
        pending.count, pending.limit = 0, PENDING_STEPS
        _HAND_ON[name](self.accumulator, columns)

    def flush_all(self) -> None:
        """Flush what is still queued (the metrics are complete once every message is in)."""
        for name in self._pending:
            self._flush(name)

    def _column(self, name: str, per_instant: bool = False) -> np.ndarray:
        """The values under trace name ``name`` (NaN where no message gave one)."""
        column = self.columns.get(name)
        if column is None:
            column = self.columns[name] = np.full(self.steps + per_instant, np.nan)
        return column

    def _put(self, step: int, values: Mapping[str, float], per_instant: bool = False) -> None:
        """Store one message's values under their trace names."""
        for name, value in values.items():
            self._column(name, per_instant)[step] = value

    def _road(self, step: int, values: tuple[float, float]) -> None:
        distance_m, height_m = values
        previous = self._road_previous
        if previous is not None and step <= self.steps:
            speed_mps = (distance_m - previous[0]) * self.rate_hz
            self._queue("road", (previous[0], previous[1], speed_mps))
        self._road_previous = (distance_m, height_m)
        if self.keep_trace:
            self._put(step, {"distance_m": distance_m, "height_m": height_m}, True)

    def _plant(self, step: int, joints: ifc.PlantJoints) -> None:
        state = ifc.plant_state_of(joints, *self.masses)
        self._queue(
            "plant",
            (
                state.body_velocity_mps,
                state.wheel_velocity_mps,
                state.suspension_travel_m,
                state.tire_deflection_m,
                state.dynamic_tire_load_n,
            ),
        )
        if self.keep_trace:
            self._put(step, state._asdict())

    def _energy_signal(self, step: int, queued: str, column: str, value: float) -> None:
        """One of the energy chain's signals: into the metrics (and the trace, if kept)."""
        if self.energy_chain:
            self._queue(queued, (value,))
        if self.keep_trace:
            self._put(step, {column: value})

    def _command(self, step: int, force_n: float) -> None:
        self._energy_signal(step, "command", "commanded_force_n", force_n)

    def _drive(self, step: int, drive: str) -> None:
        if self.keep_trace:
            self._put(step, {"drive_mode": Drive(drive).code})

    def _linkage(self, step: int, state: ifc.LinkageState) -> None:
        if self.keep_trace:
            self._put(step, state._asdict())

    def _force(self, step: int, force_n: float) -> None:
        self._energy_signal(step, "force", "linkage_force_n", force_n)

    def _power(self, step: int, power: ifc.EnergyPower) -> None:
        self._energy_signal(step, "power", "bus_power_w", power.bus_power_w)

    def _bus(self, step: int, bus: ifc.StorageBus) -> None:
        if self.keep_trace:
            self._put(step, {"capacitor_voltage_v": bus.capacitor_voltage_v}, True)

    def _storage(self, step: int, state: ifc.StorageState) -> None:
        voltage_v, current_a = state.voltage_v, state.current_a
        if self.energy_chain:
            self._queue("voltage", (voltage_v,))
        if self.keep_trace:
            self._put(step, {"bus_voltage_v": voltage_v, "bus_current_a": current_a})

    def trace(self) -> dict[str, np.ndarray]:
        """The run's signals in ``simulate``'s column names, one row per step (with
        ``keep_trace``; empty otherwise).
        """
        if not self.keep_trace:
            return {}
        n, column = self.steps, self._column
        period = 1.0 / self.rate_hz
        distance = column("distance_m", per_instant=True)
        trace = {
            "time_s": np.arange(n) * period,
            "distance_m": distance[:n],
            "height_m": column("height_m", per_instant=True)[:n],
            "speed_mps": np.diff(distance) / period,
            **{name: column(name) for name in QuarterCarState._fields},
            "actuator_force_n": column("linkage_force_n"),
        }
        if self.config.has_energy_chain:
            published = (name for name in ENERGY_COLUMNS if name in PUBLISHED_ENERGY_COLUMNS)
            trace.update({name: column(name) for name in published})
            trace["capacitor_voltage_v"] = column("capacitor_voltage_v", per_instant=True)[1:]
        return trace
