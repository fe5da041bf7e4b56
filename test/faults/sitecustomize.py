"""Fault injection for the divergence tests: with ``SUSPENSION_REGEN_TEST_FAULT`` set to a
block, that block's step gives non-finite numbers from its 40th step on, in every process that
has this directory on its path (Python imports ``sitecustomize`` at start-up).

The fault is in the block's compiled step itself, so that the nodes (which call it through the
block's wrapper) and ``simulate`` (whose compiled loop calls it directly) both meet it. The loop
and the corner's chain step it calls are compiled again in such a process, without the cache, so
that they link the faulty step."""

import os

BLOCK = os.environ.get("SUSPENSION_REGEN_TEST_FAULT")
FIRST_BAD_STEP = 40

if BLOCK == "rectifier_supercap":
    import numpy as np
    from numba import njit

    from suspension_regen.model import rectifier_supercap as storage

    COUNTER = storage.B_STORED_CHANGE_J + 1
    """A slot after the bus's own, counting its steps."""
    working_step = storage.rectifier_supercap_step

    @njit
    def faulty_step(s, q, charge_c, square_a2s, out):
        working_step(s, q, charge_c, square_a2s, out)
        s[COUNTER] += 1.0
        if s[COUNTER] > FIRST_BAD_STEP:
            out[0] = np.nan

    storage.rectifier_supercap_step = faulty_step
    working_init = storage.RectifierSupercap.__init__

    def init_with_counter(self, *args, **kwargs):
        working_init(self, *args, **kwargs)
        self.state = np.append(self.state, 0.0)
        self.ledger.state = self.state

    setattr(storage.RectifierSupercap, "__init__", init_with_counter)  # noqa: B010 (mypy: no method assignment)

    from suspension_regen.model import chain

    for name in ("corner_bus_step", "corner_chain_step", "run_steps"):  # callees first
        vars(chain)[name] = njit(vars(chain)[name].py_func)

if BLOCK == "sweep_worker":
    from pathlib import Path

    from suspension_regen.studies import sweep

    MARKER = Path(os.environ["SUSPENSION_REGEN_TEST_FAULT_MARKER"])
    working_task = sweep.run_task

    def dying_task(values):
        """The first task any worker runs kills that worker mid-task; the rest run as usual."""
        from distributed import get_worker

        try:
            get_worker()
        except ValueError:  # not in a worker: the command's own metric probe
            return working_task(values)
        if not MARKER.exists():
            MARKER.touch()
            os._exit(3)
        return working_task(values)

    sweep.run_task = dying_task

if BLOCK == "slow_shutdown":
    import time
    from pathlib import Path

    from suspension_regen.recording import bag

    MARKER = Path(os.environ["SUSPENSION_REGEN_TEST_FAULT_MARKER"])
    working_close = bag.BagWriter.close

    def slow_close(self):
        """The run's shutdown holds for 0.5 s as it closes the bag, after marking that it began, so
        that a test can signal it in the middle of stopping."""
        MARKER.touch()
        time.sleep(0.5)
        working_close(self)

    setattr(bag.BagWriter, "close", slow_close)  # noqa: B010 (mypy: no method assignment)
