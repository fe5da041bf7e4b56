"""The exchange's clock and the run's length: keys every node shares (the ``/**`` section)."""

from __future__ import annotations

from suspension_regen.config.parameter import ParameterSpec
from suspension_regen.model.kinds import Exchange

SECTION: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "sim.rate_hz",
        1000.0,
        "Hz",
        "Fixed exchange rate: every block steps and every topic publishes once per period.",
        50.0,
        64000.0,
    ),
    ParameterSpec(
        "sim.duration_s", 60.0, "s", "Simulated time of a run.", 0.0, 1.0e6, minimum_exclusive=True
    ),
    ParameterSpec(
        "sim.exchange",
        Exchange.SEQUENTIAL.value,
        "",
        "How the blocks exchange within a step: `sequential` (in the order the messages flow,"
        " three hops in series) or `pipelined` (every block from the others' outputs of the step"
        " before: one hop a step; the plant's prediction and the controller's gradient carry the"
        " coupling).",
        choices=tuple(Exchange),
    ),
)
