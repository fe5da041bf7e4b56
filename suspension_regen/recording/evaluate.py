"""``suspension-regen evaluate``: a run's metrics from its recording, the same keys as ``simulate``
and ``run``.

The bag's messages go through the same collector as the live run's monitor
(:class:`~suspension_regen.nodes.launcher.RunMonitor`), so a run's own bag evaluates to
exactly the metrics the run printed. The config comes from the bag's
``suspension_regen`` metadata record, or from ``--config`` for a bag recorded by other
tools (``ros2 bag record`` of a live graph); the energy audit from the nodes' final
``/diagnostics`` reports.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from suspension_regen.config import SCHEMA, Config, check_consistency, parse_params_document
from suspension_regen.errors import BagError, ConfigError
from suspension_regen.model.kinds import ControllerMode
from suspension_regen.nodes import interfaces as ifc
from suspension_regen.progress import Progress
from suspension_regen.recording.bag import METADATA_RECORD, bag_file

MCAP_MAGIC = b"\x89MCAP0\r\n"


def mcap_file(path: Path) -> Path:
    """The MCAP file of a bag directory (or the file itself), checked to be a whole MCAP file."""
    path = bag_file(path)
    size = path.stat().st_size
    if size == 0:
        raise BagError(f"{path}: the file is empty")
    with open(path, "rb") as handle:
        head = handle.read(len(MCAP_MAGIC))
        handle.seek(max(0, size - len(MCAP_MAGIC)))
        tail = handle.read(len(MCAP_MAGIC))
    if head != MCAP_MAGIC:
        raise BagError(f"{path}: not an MCAP file (it does not start with the MCAP magic)")
    if tail != MCAP_MAGIC:
        raise BagError(
            f"{path}: the MCAP file is truncated (no footer; the recorder did not finish)"
        )
    return path


def _config_of(run_info: dict[str, str] | None, config_path: Path | None, where: Path) -> Config:
    from suspension_regen.config import resolve

    if config_path is not None:
        return resolve(config_path)
    if run_info is None or "config" not in run_info:
        raise BagError(
            f"{where}: the bag carries no run config (metadata record {METADATA_RECORD!r}); pass"
            " --config FILE"
        )
    values = {spec.key: spec.default for spec in SCHEMA}
    values.update(
        parse_params_document(yaml.safe_load(run_info["config"]), f"{where} (recorded config)")
    )
    check_consistency(values)
    return Config(values=values, source=f"{where} (recorded config)")


def corrupt(path: Path, error: Exception) -> BagError:
    """The one-line refusal of a bag whose bytes broke a reader (flipped or cut-off data)."""
    detail = (str(error).splitlines() or [""])[0][:120]
    return BagError(
        f"{path}: the bag cannot be read, it is corrupt ({error.__class__.__name__}: {detail})"
    )


def evaluate_bag(
    path: Path, config_path: Path | None = None, keep_trace: bool = False
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Metrics and (``keep_trace``, for plots) the signals of a recorded run, the bag streamed:
    its size does not matter, unless the signals are kept.

    The energy flow (harvested, actuation and net energy, powers, forces) comes from the
    published signals; the audit and the figures only the blocks' ledgers hold (mechanical
    input, peak current, counters, final capacitor voltage) need the nodes' final
    ``/diagnostics`` reports. A bag without them (recorded by another tool without
    ``/diagnostics``) has ``energy_audit`` saying why those are missing.

    Raises:
        BagError: missing, empty, truncated or non-MCAP file, or a bag without the topics the
        metrics need.
    """
    try:
        return _evaluate_bag(path, config_path, keep_trace)
    except (BagError, ConfigError):
        raise
    except Exception as error:  # noqa: BLE001 - corrupt bytes break the readers in any way
        raise corrupt(path, error) from None


def _evaluate_bag(
    path: Path, config_path: Path | None, keep_trace: bool
) -> tuple[dict[str, Any], dict[str, Any]]:
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message

    from suspension_regen.errors import GraphFault
    from suspension_regen.nodes.launcher import RunMonitor

    file = mcap_file(path)
    with open(file, "rb") as handle:
        reader = make_reader(handle)
        run_info = next(
            (
                dict(record.metadata)
                for record in reader.iter_metadata()
                if record.name == METADATA_RECORD
            ),
            None,
        )
        config = _config_of(run_info, config_path, path)
        summary = reader.get_summary()
        topics = (
            {channel.topic for channel in summary.channels.values()}
            if summary is not None
            else set()
        )
        namespace = (run_info or {}).get("namespace") or _namespace_of(topics, path)
        monitor = RunMonitor(None, config, namespace, keep_trace=keep_trace)
        needed = {monitor.absolute(topic.name) for topic in monitor.watched}
        missing = sorted(needed - topics)
        if missing:
            raise BagError(f"{path}: the bag lacks topics the metrics need: {', '.join(missing)}")
        needed |= {ifc.DIAGNOSTICS.name} & topics
        by_name = {monitor.absolute(topic.name): topic.name for topic in monitor.watched}
        with Progress(config["sim.duration_s"], "evaluate") as progress:
            for _, channel, message in reader.iter_messages(topics=sorted(needed)):
                if channel.topic == ifc.DIAGNOSTICS.name:
                    diagnostics = deserialize_message(message.data, ifc.DIAGNOSTICS.type)
                    monitor.feed_diagnostics(diagnostics)
                else:
                    monitor.feed(by_name[channel.topic], message.data)
                    progress.update(message.log_time * 1e-9)
    short = [
        topic.name
        for topic in monitor.watched
        if monitor.counts[topic.name] < monitor.expected(topic)
    ]
    if short:
        raise BagError(
            f"{path}: the recording stops short on {', '.join(short)} (a run cut off, or another"
            " run's bag)"
        )
    try:
        metrics = monitor.metrics()
    except (GraphFault, KeyError) as error:
        raise BagError(f"{path}: the recording is incomplete: {error}") from None
    if config["active_controller.mode"] != ControllerMode.PASSIVE and not monitor.has_ledgers():
        metrics["energy_audit"] = (
            "unavailable: the bag lacks the nodes' final /diagnostics reports (their energy"
            " ledgers)"
        )
    return metrics, monitor.trace()


def config_of_bag(path: Path, config_path: Path | None = None) -> Config:
    """The config a bag was recorded with (or ``config_path``'s)."""
    from mcap.reader import make_reader

    try:
        with open(mcap_file(path), "rb") as handle:
            run_info = next(
                (
                    dict(record.metadata)
                    for record in make_reader(handle).iter_metadata()
                    if record.name == METADATA_RECORD
                ),
                None,
            )
    except BagError:
        raise
    except Exception as error:  # noqa: BLE001 - corrupt bytes break the readers in any way
        raise corrupt(path, error) from None
    return _config_of(run_info, config_path, path)


COMPARED = (
    "rms_body_accel_mps2",
    "rms_wheel_accel_mps2",
    "rms_suspension_travel_m",
    "rms_dynamic_tire_load_n",
)
ENERGY_KEYS = ("harvested_energy_j", "actuation_energy_j", "net_energy_j")


def compare(metrics: dict[str, Any], baseline: dict[str, Any]) -> dict[str, Any]:
    """Inhibition ratios ``1 - run / baseline`` (percent) of the RMS responses, and energy deltas
    ``run - baseline``.
    """
    ratios = {
        key: 100.0 * (1.0 - metrics[key] / baseline[key]) for key in COMPARED if baseline.get(key)
    }
    deltas = {
        key: metrics.get(key, 0.0) - baseline.get(key, 0.0)
        for key in ENERGY_KEYS
        if key in metrics or key in baseline
    }
    return {"inhibition_ratio_pct": ratios, "energy_delta_j": deltas}


def _namespace_of(topics: set[str], where: Path) -> str:
    suffix = "/" + ifc.ROAD_PROFILE.name
    found = sorted(topic[: -len(suffix)] for topic in topics if topic.endswith(suffix))
    if not found:
        raise BagError(f"{where}: the bag has no {ifc.ROAD_PROFILE.name} topic under any namespace")
    return found[0]


__all__ = ["compare", "config_of_bag", "evaluate_bag", "mcap_file"]
