"""A sweep's results: one CSV row per task, written as tasks finish, and a summary per grid point.

``results.csv`` is appended to one whole line at a time and flushed, so a sweep killed at any
moment leaves a readable file holding every task that finished (a last line cut short by the
kill is dropped when the sweep resumes). ``summary.csv`` is rewritten whole at the end of a sweep.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from suspension_regen.errors import ConfigError
from suspension_regen.studies.spec import SEED_KEY

RESULTS = "results.csv"
SUMMARY = "summary.csv"
LEAD_COLUMNS = ("task", "status", "error")
OK, FAILED = "ok", "failed"
RUN_FACTS = frozenset({"seed", "rate_hz", "steps", "duration_s"})
"""Metrics that restate the task's config; the summary leaves them out."""


def header(swept_keys: Sequence[str], metric_names: Sequence[str]) -> list[str]:
    """The columns of ``results.csv``."""
    keys = [key for key in swept_keys if key != SEED_KEY]
    return [*LEAD_COLUMNS, *keys, SEED_KEY, *metric_names]


def _line(columns: Sequence[str], row: Mapping[str, Any]) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(
        ["" if row.get(name) is None else row[name] for name in columns]
    )
    return buffer.getvalue()


class ResultsFile:
    """``results.csv`` of a sweep, open for appending whole rows."""

    def __init__(self, path: Path, columns: Sequence[str]) -> None:
        self.path = path
        self.columns = list(columns)
        self._handle = open(path, "a", newline="")  # noqa: SIM115 (kept open across rows)
        if self._handle.tell() == 0:
            self._write(",".join(self.columns) + "\n")

    def _write(self, text: str) -> None:
        self._handle.write(text)
        self._handle.flush()

    def add(self, row: Mapping[str, Any]) -> None:
        """Append one task's row and flush it to the file (a killed process loses nothing
        flushed)."""
        self._write(_line(self.columns, row))

    def close(self) -> None:
        self._handle.close()


def read_results(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    """The columns and rows of a results file; a last line cut short (no newline) is dropped from
    the file, so that appending goes on from the last whole row.

    Raises:
        ConfigError: the file is not a sweep's results.
    """
    with open(path, "rb+") as handle:
        data = handle.read()
        whole = data.rfind(b"\n") + 1
        if whole < len(data):
            handle.truncate(whole)
    try:
        text = data[:whole].decode()
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a sweep's results.csv (not text)") from None
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or tuple(rows[0][: len(LEAD_COLUMNS)]) != LEAD_COLUMNS:
        raise ConfigError(
            f"{path}: not a sweep's results.csv; its first columns must be task,status,error"
        )
    columns = rows[0]
    return columns, [
        dict(zip(columns, row, strict=False)) for row in rows[1:] if len(row) == len(columns)
    ]


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _interval(values: np.ndarray) -> tuple[float, float, float]:
    """Mean and the 95 % confidence interval of the mean (Student's t; a single value: itself)."""
    mean = float(np.mean(values))
    if values.size < 2:
        return mean, mean, mean
    from scipy import stats

    half = float(
        stats.t.ppf(0.975, values.size - 1) * np.std(values, ddof=1) / math.sqrt(values.size)
    )
    return mean, mean - half, mean + half


def summarize(
    columns: Sequence[str], rows: Iterable[Mapping[str, str]], swept_keys: Sequence[str]
) -> tuple[list[str], list[list[Any]]]:
    """One row per grid point: its swept values, its tasks and failures, and each numeric
    metric's mean and 95 % interval over the point's seeds."""
    keys = [key for key in swept_keys if key != SEED_KEY]
    metrics = list(columns[len(LEAD_COLUMNS) + len(keys) + 1 :])
    groups: dict[tuple[str, ...], list[Mapping[str, str]]] = {}
    for row in rows:
        groups.setdefault(tuple(row.get(key, "") for key in keys), []).append(row)
    numeric = [
        name
        for name in metrics
        if name not in RUN_FACTS
        and any(
            _number(row.get(name, "")) is not None for group in groups.values() for row in group
        )
    ]
    out_columns = [*keys, "tasks", "failed"]
    for name in numeric:
        out_columns += [f"{name}.mean", f"{name}.ci95_low", f"{name}.ci95_high"]
    table = []
    for point, group in groups.items():
        done = [row for row in group if row.get("status") == OK]
        line: list[Any] = [*point, len(group), len(group) - len(done)]
        for name in numeric:
            values = np.array([v for row in done if (v := _number(row.get(name, ""))) is not None])
            line += list(_interval(values)) if values.size else ["", "", ""]
        table.append(line)
    return out_columns, table


def write_summary(directory: Path, columns: Sequence[str], table: Sequence[Sequence[Any]]) -> None:
    """``summary.csv``, written whole (a new file replacing the old one at once)."""
    target = directory / SUMMARY
    staging = directory / f".{SUMMARY}.partial"
    with open(staging, "w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(columns)
        writer.writerows(table)
    os.replace(staging, target)
