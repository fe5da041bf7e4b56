"""``road_profile`` node: the road under the tyre, and the graph's clock.

Publishes ``road/profile`` and ``/clock`` for every instant ``t_0 .. t_N`` (a vehicle's
corners other than ``front_left`` leave the clock to it: ``publish_clock: false``). Step ``k``
waits for the bus as it stood at ``t_k - lead_steps`` (``storage/bus``): the road,
which needs nothing from the car, may run that many steps ahead of the rest of the
graph and no further (``lead_steps: 0`` is a strict lockstep). The first step waits for
the start (at once with ``autostart``, else the launcher's call of ``~/start``). Started by the
launcher in processes of their own, the road also stays within ``monitor_window_steps`` of what
the run monitor reports it has taken (``run_monitor/taken_steps``, every
:data:`TAKEN_EVERY_STEPS`): the monitor and the recorder share the launcher's process, and one
that falls behind the graph by more than the writers keep (``HISTORY_DEPTH``) would lose
messages. With
``realtime`` the graph moves in strict lockstep and each step also waits for its
wall-clock time; a step whose bus input comes after that time is counted late and
reported on ``/diagnostics``, never dropped.
"""

from __future__ import annotations

import math
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus
from rcl_interfaces.msg import ParameterDescriptor
from std_msgs.msg import UInt64
from std_srvs.srv import Trigger

from suspension_regen.blocks import KMH_TO_MPS, build_road
from suspension_regen.config import LIVE_KEYS, Config, Value
from suspension_regen.errors import ConfigError
from suspension_regen.model import iso8608
from suspension_regen.model.kinds import RoadProfile
from suspension_regen.model.road import RandomRoad
from suspension_regen.nodes.block_node import BlockNode, Input, require_finite
from suspension_regen.nodes.interfaces import (
    CLOCK,
    ROAD_PROFILE,
    STORAGE_BUS,
    TAKEN_QOS,
    TAKEN_TOPIC,
)
from suspension_regen.nodes.node_main import run_node


class LatencyHistogram:
    """How late steps were taken, in logarithmic bins of 2 %: quantiles in flat memory.

    A step's latency is how long after its wall-clock time (``t_k`` from the first step) the
    road could take it; zero when it was on time.
    """

    FIRST_S = 1e-6
    RATIO = 1.02

    def __init__(self) -> None:
        self.counts: dict[int, int] = {}
        self.on_time = 0
        self.total = 0

    def add(self, latency_s: float) -> None:
        self.total += 1
        if latency_s < self.FIRST_S:
            self.on_time += 1
            return
        index = int(math.log(latency_s / self.FIRST_S) / math.log(self.RATIO))
        self.counts[index] = self.counts.get(index, 0) + 1

    def quantile_s(self, fraction: float) -> float:
        """The latency that ``fraction`` of the steps did not exceed (a bin's upper edge)."""
        needed = math.ceil(fraction * self.total)
        if needed <= self.on_time:
            return 0.0
        seen = self.on_time
        for index in sorted(self.counts):
            seen += self.counts[index]
            if seen >= needed:
                return float(self.FIRST_S * self.RATIO ** (index + 1))
        return math.inf


class RoadProfileNode(BlockNode):
    """The road block and the clock."""

    block = "road_profile"
    live_keys = frozenset(key for key in LIVE_KEYS if key.startswith("road_profile."))
    inputs = (Input(STORAGE_BUS),)
    steps_past_the_run = 1

    def __init__(self, **node_options: Any) -> None:
        super().__init__(**node_options)
        self.declare_parameter(
            "autostart",
            True,
            ParameterDescriptor(
                description="Start stepping as soon as the bus reports (else wait for ~/start)",
                read_only=True,
            ),
        )
        self.declare_parameter(
            "realtime",
            False,
            ParameterDescriptor(description="Pace the steps to the wall clock", read_only=True),
        )
        self.declare_parameter(
            "lead_steps",
            8,
            ParameterDescriptor(
                description="Steps the road may run ahead of the bus in lockstep (0: strict)",
                read_only=True,
            ),
        )
        self.declare_parameter(
            "publish_clock",
            True,
            ParameterDescriptor(
                description="Publish /clock (a vehicle's other corners leave it to front_left)",
                read_only=True,
            ),
        )
        self.declare_parameter(
            "monitor_window_steps",
            0,
            ParameterDescriptor(
                description=(
                    "Steps the road may run ahead of what the run monitor reports taken"
                    " (0: no monitor to wait for)"
                ),
                read_only=True,
            ),
        )
        self.monitor_window_steps = max(0, int(self.get_parameter("monitor_window_steps").value))
        self.taken_steps = 0
        if self.monitor_window_steps:
            self.create_subscription(UInt64, TAKEN_TOPIC, self._on_taken, TAKEN_QOS)
        self.publishes_clock = bool(self.get_parameter("publish_clock").value)
        self.started = bool(self.get_parameter("autostart").value)
        self.realtime = bool(self.get_parameter("realtime").value)
        self.lead_steps = (
            0 if self.realtime else max(0, int(self.get_parameter("lead_steps").value))
        )
        self.late_steps = 0
        self.worst_lateness_s = 0.0
        self.latency = LatencyHistogram()
        self._wall_start: float | None = None
        self._pacer: Any = None
        self.road: Any = None
        self.publisher(ROAD_PROFILE)
        if self.publishes_clock:
            self.publisher(CLOCK)
        self.create_service(Trigger, "~/start", self._on_start)

    def _on_start(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.started = True
        response.success, response.message = True, "started"
        self._try_steps()
        return response

    def configure(self, config: Config) -> None:
        self.road = build_road(config)

    def check_live(self, changes: dict[str, Value], tentative: dict[str, Value]) -> None:
        profile = tentative["road_profile.profile"]
        if tentative["road_profile.wheel"]:
            raise ConfigError(
                f"{', '.join(changes)}: a vehicle's two-track road is laid before the run; it"
                " takes no live grade or speed changes"
            )
        if profile != RoadProfile.ISO8608:
            raise ConfigError(
                f"{', '.join(changes)}: live grade and speed changes apply to an iso8608 road; this"
                f" road is {profile!r}"
            )

    def apply_live(self, changes: dict[str, Value], config: Config) -> None:
        if isinstance(self.road, RandomRoad):
            self.road.retune(
                iso8608.grade(config["road_profile.grade"]).nominal_m3,
                config["road_profile.speed_kmh"] * KMH_TO_MPS,
            )

    def lag_of(self, item: Input) -> int:
        return self.lead_steps

    def _on_taken(self, message: UInt64) -> None:
        if message.data > self.taken_steps:
            self.taken_steps = message.data
            self._try_steps()

    def may_step(self, step: int) -> bool:
        if not self.started:
            return False
        if self.monitor_window_steps and step >= self.taken_steps + self.monitor_window_steps:
            return False
        if not self.realtime:
            return True
        now = time.monotonic()
        if self._wall_start is None:
            self._wall_start = now
            self._pacer = self.create_timer(self.period_s, self._paced)
        due = self._wall_start + step * self.period_s
        if now < due:
            return False
        lateness = now - due
        if step > 0:
            self.latency.add(max(lateness, 0.0))
        if step > 0 and lateness > self.period_s:
            self.late_steps += 1
            self.worst_lateness_s = max(self.worst_lateness_s, lateness)
            if self.late_steps == 1 or self.late_steps % 100 == 0:
                self.report(
                    DiagnosticStatus.WARN,
                    f"step {step} late by {1000 * lateness:.1f} ms (bus input after its wall time);"
                    f" {self.late_steps} late so far",
                )
        return True

    def _paced(self) -> None:
        """The pacing timer's tick, one a period from the first step's wall time on: the step
        now due, if its input is there. (One periodic timer for the run: a one-shot timer a step,
        created and destroyed by the thousand, stalls the events executor for tens of ms.)"""
        if self.next_step > self.last_step and self._pacer is not None:
            self._pacer.cancel()
            return
        self._try_steps()

    def on_step(self, step: int, messages: dict[str, Any]) -> None:
        sample = self.road.step()
        require_finite(*sample)
        self.send(ROAD_PROFILE, step, (sample.distance_m, sample.height_m))
        if self.publishes_clock:
            self.send(CLOCK, step, None)

    def health_values(self) -> dict[str, str]:
        return {
            "realtime": str(self.realtime),
            "late_steps": str(self.late_steps),
            "paced_steps": str(self.latency.total),
            "worst_lateness_ms": repr(1000 * self.worst_lateness_s),
            "step_latency_p99_ms": repr(1000 * self.latency.quantile_s(0.99)),
        }


def main(args: list[str] | None = None) -> int:
    """Console entry point ``road_profile``."""
    return run_node(RoadProfileNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
