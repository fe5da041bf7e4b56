"""``suspension-regen evaluate``: a run's metrics from its recording, the same keys as ``simulate``
and ``run``.

The bag's messages go through the same collector as the live run's monitor
(:class:`~suspension_regen.graph.monitor.RunMonitor`), so a run's own bag evaluates to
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
    return _recorded_config(yaml.safe_load(run_info["config"]), where)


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


def _recorded_config(document: Any, where: Path) -> Config:
    values = {spec.key: spec.default for spec in SCHEMA}
    values.update(parse_params_document(document, f"{where} (recorded config)"))
    check_consistency(values)
    return Config(values=values, source=f"{where} (recorded config)")


def _corners_of(
    run_info: dict[str, str] | None, config_path: Path | None, topics: set[str], where: Path
) -> dict[str, tuple[str, Config]]:
    """The recorded corners, ``{name: (namespace, config)}``: one for a corner's bag (named by its
    namespace), four for a vehicle's."""
    if run_info is not None and "vehicle" in run_info:
        if config_path is not None:
            raise ConfigError(
                "--config: a vehicle's bag carries each corner's own config; evaluate it without"
            )
        corners = yaml.safe_load(run_info["vehicle"])
        return {
            name: (corner["namespace"], _recorded_config(corner["config"], where))
            for name, corner in corners.items()
        }
    config = _config_of(run_info, config_path, where)
    namespace = (run_info or {}).get("namespace") or _namespace_of(topics, where)
    return {namespace: (namespace, config)}


def _body_watch(run_info: dict[str, str] | None, config: Config) -> Any:
    """What takes a full car's body accelerations from its bag (``None`` without a body)."""
    if run_info is None or "body" not in run_info:
        return None
    from suspension_regen.graph.vehicle_audit import BodyWatch
    from suspension_regen.model.full_car import BodyParameters

    return BodyWatch(None, BodyParameters(**yaml.safe_load(run_info["body"])), config, None)


def _evaluate_bag(
    path: Path, config_path: Path | None, keep_trace: bool
) -> tuple[dict[str, Any], dict[str, Any]]:
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message

    from suspension_regen.graph.monitor import RunMonitor
    from suspension_regen.graph.vehicle_audit import shared_bus_metrics, vehicle_stand_ins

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
        summary = reader.get_summary()
        topics = (
            {channel.topic for channel in summary.channels.values()}
            if summary is not None
            else set()
        )
        corners = _corners_of(run_info, config_path, topics, path)
        vehicle = len(corners) > 1
        if vehicle and keep_trace:
            raise ConfigError(
                "--plots: plots are drawn of one corner's bag; a vehicle's bag gives its metrics"
            )
        info = run_info or {}
        shared_bus = info.get("storage_bus") == "shared"
        stand_ins = vehicle_stand_ins("body" in info, shared_bus)
        monitors = {
            name: RunMonitor(None, config, namespace, keep_trace=keep_trace, stand_ins=stand_ins)
            for name, (namespace, config) in corners.items()
        }
        routes = {
            monitor.absolute(topic.name): (monitor, topic.name)
            for monitor in monitors.values()
            for topic in monitor.watched
        }
        body = _body_watch(run_info, next(iter(corners.values()))[1])
        wanted = set(routes) | ({ifc.BODY_ACCEL.name} if body is not None else set())
        missing = sorted(wanted - topics)
        if missing:
            raise BagError(f"{path}: the bag lacks topics the metrics need: {', '.join(missing)}")
        needed = wanted | ({ifc.DIAGNOSTICS.name} & topics)
        duration_s = max(config["sim.duration_s"] for _, config in corners.values())
        with Progress(duration_s, "evaluate") as progress:
            for _, channel, message in reader.iter_messages(topics=sorted(needed)):
                if channel.topic == ifc.DIAGNOSTICS.name:
                    diagnostics = deserialize_message(message.data, ifc.DIAGNOSTICS.type)
                    for monitor in monitors.values():
                        monitor.feed_diagnostics(diagnostics)
                elif body is not None and channel.topic == ifc.BODY_ACCEL.name:
                    body.receive(message.data)
                else:
                    monitor, name = routes[channel.topic]
                    monitor.feed_bytes(name, message.data)
                    progress.update(message.log_time * 1e-9)
    results = {name: _corner_metrics(path, monitor) for name, monitor in monitors.items()}
    if vehicle:
        from suspension_regen.vehicle import vehicle_metrics

        metrics = vehicle_metrics(results)
        if body is not None:
            if not body.complete() or body.gaps:
                raise BagError(
                    f"{path}: the recording stops short on {ifc.BODY_ACCEL.name} (a run cut off)"
                )
            body.flush()
            metrics.update(body.ride.metrics())
        if shared_bus:
            metrics.update(shared_bus_metrics(list(monitors.values())))
        return metrics, {}
    (monitor,) = monitors.values()
    return next(iter(results.values())), monitor.trace()


def _corner_metrics(path: Path, monitor: Any) -> dict[str, Any]:
    """One corner's metrics from what its monitor took of the bag."""
    from suspension_regen.config import NODE_NAMES
    from suspension_regen.errors import GraphFault
    from suspension_regen.graph.monitor import AUDITED_NODES

    short = [
        monitor.absolute(topic.name)
        for topic in monitor.watched
        if monitor.counts[topic.name] < monitor.expected(topic)
    ]
    if short:
        raise BagError(
            f"{path}: the recording stops short on {', '.join(short)} (a run cut off, or another"
            " run's bag)"
        )
    if all(name in monitor.reports for name in AUDITED_NODES):
        # a block that never reported while the audited ones did was an outside node
        monitor.outside = frozenset(name for name in NODE_NAMES if name not in monitor.reports)
    try:
        metrics: dict[str, Any] = monitor.metrics()
    except (GraphFault, KeyError) as error:
        raise BagError(f"{path}: the recording is incomplete: {error}") from None
    if monitor.config.has_energy_chain and not monitor.has_ledgers():
        metrics["energy_audit"] = (
            "unavailable: the bag lacks the nodes' final /diagnostics reports (their energy"
            " ledgers)"
        )
    return metrics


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
    ``run - baseline``; a vehicle's per corner and in total (``front_left.rms_body_accel_mps2``).
    """
    ratios = {
        key: 100.0 * (1.0 - metrics[key] / baseline[key])
        for key in metrics
        if key.rsplit(".", 1)[-1] in COMPARED and baseline.get(key)
    }
    deltas = {
        key: metrics.get(key, 0.0) - baseline.get(key, 0.0)
        for key in {**baseline, **metrics}
        if key.rsplit(".", 1)[-1] in ENERGY_KEYS
    }
    return {"inhibition_ratio_pct": ratios, "energy_delta_j": deltas}


def _namespace_of(topics: set[str], where: Path) -> str:
    suffix = "/" + ifc.ROAD_PROFILE.name
    found = sorted(topic[: -len(suffix)] for topic in topics if topic.endswith(suffix))
    if not found:
        raise BagError(f"{where}: the bag has no {ifc.ROAD_PROFILE.name} topic under any namespace")
    return found[0]


__all__ = ["compare", "config_of_bag", "evaluate_bag", "mcap_file"]
