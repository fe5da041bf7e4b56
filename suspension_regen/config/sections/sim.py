"""The exchange's clock and the run's length: keys every node shares (the ``/**`` section)."""

from __future__ import annotations

from suspension_regen.config.parameter import ParameterSpec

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
)
