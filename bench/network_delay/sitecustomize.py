"""A network's latency for ``bench/bench_network.py`` where the kernel has no ``netem`` qdisc:
with ``SUSPENSION_REGEN_BENCH_DELAY_S`` set, every DDS publication of a process that has this
directory on its path (Python imports ``sitecustomize`` at start-up) leaves that many seconds
later, sent in order from a thread of its own while the publisher goes on at once, as a one-way
delay on the wire would deliver it."""

import os

DELAY_S = float(os.environ.get("SUSPENSION_REGEN_BENCH_DELAY_S", "0") or 0.0)

if DELAY_S > 0.0:
    import contextlib
    import queue
    import threading
    import time

    from rclpy.publisher import Publisher

    _send = Publisher.publish
    _outbox: queue.SimpleQueue = queue.SimpleQueue()

    def _sender() -> None:
        while True:
            due, publisher, message = _outbox.get()
            wait_s = due - time.monotonic()
            if wait_s > 0.0:
                time.sleep(wait_s)
            # a publisher destroyed meanwhile, at the run's end, takes no more messages
            with contextlib.suppress(Exception):
                _send(publisher, message)

    threading.Thread(target=_sender, daemon=True).start()

    def _delayed(self, message) -> None:
        _outbox.put((time.monotonic() + DELAY_S, self, message))

    Publisher.publish = _delayed
