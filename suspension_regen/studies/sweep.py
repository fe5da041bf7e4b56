"""``suspension-regen sweep``: every task of a spec, one ``simulate`` each, on a Dask cluster.

By default the command starts a ``LocalCluster`` of worker processes (one thread each, as many
as the machine has cores, no dashboard, on 127.0.0.1) and closes it at the end; ``--scheduler
ADDRESS`` (or Dask's own ``scheduler-address`` setting, for example ``DASK_SCHEDULER_ADDRESS``)
uses a running cluster instead. A task that fails (a config the validation refuses, a run that
diverges) is a row with its error; a worker that dies has its task run again by the scheduler.
"""

from __future__ import annotations

import contextlib
import os
import signal
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from suspension_regen.errors import ConfigError
from suspension_regen.metrics import flat_metrics
from suspension_regen.model.kinds import CORNERS
from suspension_regen.studies.results import (
    FAILED,
    OK,
    RESULTS,
    ResultsFile,
    header,
    read_results,
    summarize,
    write_summary,
)
from suspension_regen.studies.spec import SEED_KEY, SweepSpec, Task, drive_values
from suspension_regen.studies.vehicles import VEHICLE_KEY

WORKER_DEATHS_ALLOWED = 3
"""How many times a task may lose its worker before it is recorded as failed."""
MAX_BATCH = 8
BATCHES_PER_WORKER = 8


def run_task(values: Mapping[str, Any]) -> dict[str, Any]:
    """One task: ``simulate`` of the config (of a vehicle's drive, ``simulate --vehicle``), its
    metrics as flat columns, or its error."""
    from suspension_regen.config import Config, check_consistency
    from suspension_regen.simulation import simulate

    if VEHICLE_KEY in values:
        return _run_vehicle_task(values)
    try:
        check_consistency(values)
        result = simulate(Config(values=dict(values), source="sweep"), keep_trace=False)
    except Exception as error:  # noqa: BLE001 (any failure of one task is that task's result)
        return {"status": FAILED, "error": f"{error.__class__.__name__}: {error}"}
    return {"status": OK, "error": "", **flat_metrics(result.metrics)}


def _run_vehicle_task(values: Mapping[str, Any]) -> dict[str, Any]:
    """One drive of a whole car (``studies.vehicles.vehicle_task_values``): ``simulate --vehicle``
    of it, the vehicle's metrics (each corner's, the car's totals, the body's ride), or its
    error."""
    from suspension_regen.vehicle import (
        VehicleFile,
        build_vehicle,
        override_text,
        simulate_vehicle,
    )

    try:
        vehicle = build_vehicle(
            VehicleFile(**values[VEHICLE_KEY]),
            [override_text(key, value) for key, value in values["set"].items()],
        )
        result = simulate_vehicle(vehicle)
    except Exception as error:  # noqa: BLE001 (any failure of one task is that task's result)
        return {"status": FAILED, "error": f"{error.__class__.__name__}: {error}"}
    return {"status": OK, "error": "", **flat_metrics(result.metrics)}


def run_tasks(batch: list[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Several tasks in one Dask task (:func:`run_task` each), so that the scheduler's cost is
    paid once for them."""
    return [run_task(values) for values in batch]


def batches(tasks: list[Task], workers: int) -> list[list[Task]]:
    """``tasks`` in consecutive batches: at most ``MAX_BATCH`` each, and at least
    ``BATCHES_PER_WORKER`` batches per worker while there are enough tasks, so that the workers
    stay evenly loaded to the end."""
    size = max(1, min(MAX_BATCH, len(tasks) // (BATCHES_PER_WORKER * max(workers, 1))))
    return [tasks[start : start + size] for start in range(0, len(tasks), size)]


def metric_names(spec: SweepSpec) -> list[str]:
    """Every metric column a task can have: those of a short regen drive and a passive one."""
    names: dict[str, None] = {}
    for mode in ("regen", "passive"):
        short = {"active_controller.mode": mode, "sim.duration_s": 0.01}
        if spec.vehicle is not None:
            short.update({f"{corner}.active_controller.mode": mode for corner in CORNERS})
        values = drive_values(spec.base_values, spec.vehicle, short)
        names.update(
            dict.fromkeys(key for key in run_task(values) if key not in ("status", "error"))
        )
    return list(names)


def row_of(task: Task, outcome: Mapping[str, Any]) -> dict[str, Any]:
    """The results row of a task."""
    return {"task": task.task_id, **dict(task.point), SEED_KEY: task.seed, **outcome}


DASK_SETTINGS = {
    "distributed.scheduler.allowed-failures": WORKER_DEATHS_ALLOWED,
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
}
"""Dask settings of a sweep: tasks that lose their worker are retried; local workers keep
glibc's own memory thresholds (Dask sets ``MALLOC_TRIM_THRESHOLD_``, which also fixes the
threshold above which every allocation is a fresh ``mmap``: each drive's megabyte-sized
buffers then page in anew, 13 % of a drive's time here)."""


def local_cluster(workers: int | None = None) -> Any:
    """A local cluster of ``workers`` processes (default: one per core), one thread each, on
    127.0.0.1 with no dashboard."""
    import dask
    from distributed import LocalCluster

    with dask.config.set(DASK_SETTINGS):
        return LocalCluster(
            n_workers=workers or len(os.sched_getaffinity(0)),
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=50,
        )


def open_client(workers: int | None, scheduler: str | None) -> tuple[Any, Any]:
    """A Dask client on ``scheduler``, on Dask's configured scheduler address, or on a local
    cluster of worker processes started here; and that cluster (``None`` if not ours)."""
    import dask
    from distributed import Client

    dask.config.set(DASK_SETTINGS)
    address = scheduler or dask.config.get("scheduler-address", None)
    if address:
        return Client(address), None
    cluster = local_cluster(workers)
    return Client(cluster), cluster


@contextmanager
def connected(workers: int | None, scheduler: str | None) -> Iterator[Any]:
    """:func:`open_client` for the block, closed after it. Interrupted (Ctrl-C, SIGTERM), a
    local cluster's worker processes are killed first: closing it gracefully waits for the drives
    they are running, seconds past the 2 s in which an interrupted command must end."""
    client, cluster = open_client(workers, scheduler)
    interrupted = False
    try:
        yield client
    except KeyboardInterrupt:
        interrupted = True
        if cluster is not None:
            for nanny in cluster.workers.values():
                pid = getattr(nanny, "pid", None)
                if pid is not None:
                    with contextlib.suppress(ProcessLookupError):
                        os.kill(pid, signal.SIGKILL)
        with contextlib.suppress(Exception):
            client.close(timeout=1)
            if cluster is not None:
                cluster.close(timeout=1)
        raise
    finally:
        if not interrupted:
            client.close()
            if cluster is not None:
                cluster.close()


def worker_count(client: Any) -> int:
    """Workers the client's cluster has now."""
    return max(1, len(client.scheduler_info(n_workers=-1).get("workers", {})))


def prepare_directory(out: Path, resume: bool, columns: list[str]) -> set[str]:
    """Check ``out`` (new, or a sweep's to resume) and return the tasks already in its results.

    Raises:
        ConfigError: ``out`` holds something else, or its results have other columns.
    """
    results = out / RESULTS
    if resume and results.is_file():
        found, rows = read_results(results)
        if found != columns:
            raise ConfigError(
                f"{results}: its columns are not this spec's; resume it with the spec that made it"
            )
        return {row["task"] for row in rows}
    if out.exists() and not (out.is_dir() and not any(out.iterdir())):
        hint = "" if resume else " (or pass --resume to continue the sweep it holds)"
        raise ConfigError(
            f"{out} already exists and holds no sweep results; choose a new directory{hint}"
        )
    return set()


def run_sweep(
    spec: SweepSpec,
    out: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    on_progress: Callable[[int, int, int], None] | None = None,
) -> tuple[int, int, int]:
    """Run every task of ``spec`` not yet in ``out``'s results; returns the tasks done in this
    run, of which failed, and how many were skipped as already done.

    ``on_progress(done, failed, total)`` is called as tasks finish.
    """
    tasks = spec.tasks()
    columns = header(spec.swept_keys, metric_names(spec))
    finished = prepare_directory(out, resume, columns)
    pending = [task for task in tasks if task.task_id not in finished]
    out.mkdir(parents=True, exist_ok=True)
    results = ResultsFile(out / RESULTS, columns)
    done = failed = 0
    try:
        if pending:
            from distributed import as_completed

            with connected(workers, scheduler) as client:
                groups = batches(pending, worker_count(client))
                submitted = client.map(
                    run_tasks,
                    [[dict(task.values) for task in group] for group in groups],
                    key=[f"tasks-{group[0].task_id}-{len(group)}" for group in groups],
                    pure=False,
                )
                group_of = {
                    future.key: group for future, group in zip(submitted, groups, strict=True)
                }
                for future in as_completed(submitted):
                    group = group_of[future.key]
                    try:
                        outcomes = future.result()
                    except Exception as error:  # noqa: BLE001 (a batch whose workers kept dying)
                        lost = {"status": FAILED, "error": f"{error.__class__.__name__}: {error}"}
                        outcomes = [lost] * len(group)
                    for task, outcome in zip(group, outcomes, strict=True):
                        results.add(row_of(task, outcome))
                        done += 1
                        failed += outcome["status"] == FAILED
                        if on_progress is not None:
                            on_progress(done, failed, len(pending))
    finally:
        results.close()
    found, rows = read_results(out / RESULTS)
    write_summary(out, *summarize(found, rows, spec.swept_keys))
    return done, failed, len(tasks) - len(pending)


def progress_bar() -> tuple[Callable[[int, int, int], None], Callable[[], None]]:
    """A tqdm bar on a terminal (tasks done, failed, rate, time left) and its closer; nothing
    elsewhere."""
    import sys

    if not sys.stderr.isatty():
        return (lambda done, failed, total: None), (lambda: None)
    from tqdm import tqdm

    bars: list[Any] = []

    def update(done: int, failed: int, total: int) -> None:
        if not bars:
            bars.append(tqdm(total=total, unit="task", desc="sweep", file=sys.stderr))
        bars[0].n = done
        bars[0].set_postfix(failed=failed, refresh=False)
        bars[0].refresh()

    def close() -> None:
        for bar in bars:
            bar.close()

    return update, close
