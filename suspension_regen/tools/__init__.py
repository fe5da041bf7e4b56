"""The tools over recordings, above the graph: ``evaluate`` (a bag's metrics, as the run monitor
computes them), ``replay`` (a bag's topics republished at their pace) and ``recover`` (a bag an
interrupted run left, made whole)."""

__all__ = ["evaluate", "recover", "replay"]
