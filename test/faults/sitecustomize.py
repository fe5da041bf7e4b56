"""Fault injection for the divergence tests: with ``SUSPENSION_REGEN_TEST_FAULT`` set to a
block, that block's step gives non-finite numbers from its 40th step on, in every process that
has this directory on its path (Python imports ``sitecustomize`` at start-up)."""

import os

BLOCK = os.environ.get("SUSPENSION_REGEN_TEST_FAULT")
FIRST_BAD_STEP = 40


def _break(owner, method, replace):
    original = getattr(owner, method)
    calls = [0]

    def broken(self, *args, **kwargs):
        result = original(self, *args, **kwargs)
        calls[0] += 1
        return replace(result) if calls[0] > FIRST_BAD_STEP else result

    setattr(owner, method, broken)


if BLOCK == "rectifier_supercap":
    from suspension_regen.model import storage

    _break(
        storage.Storage,
        "step",
        lambda result: result._replace(capacitor_voltage_v=float("nan")),
    )
