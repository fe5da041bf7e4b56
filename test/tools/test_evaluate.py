"""``evaluate`` of recordings: the metrics the run printed, from our bag or from another
recorder's; bad bags refused in one line."""

import json

import pytest
from conftest import (
    cli,
)
from mcap.reader import make_reader

from suspension_regen.config import resolve
from suspension_regen.nodes.interfaces import STEP_TOPICS
from suspension_regen.recording.bag import METADATA_RECORD, BagWriter, full_definition, type_hash

pytestmark = pytest.mark.graph


def test_evaluate_gives_the_metrics_the_run_printed(recorded):
    bag, printed = recorded
    done = cli("evaluate", str(bag), "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == printed


def test_evaluate_gives_the_metrics_a_pipelined_run_printed(tmp_path):
    """A pipelined run's messages mean what a sequential run's do (its own topics are not
    recorded), so its bag gives back its metrics."""
    from suspension_regen.graph.monitor import RUN_FACTS

    bag = tmp_path / "pipelined"
    done = cli(
        "run", "--duration", "1", "--json", "--record", str(bag), "--set", "sim.exchange=pipelined"
    )
    assert done.returncode == 0, done.stderr
    printed = {k: v for k, v in json.loads(done.stdout).items() if k not in RUN_FACTS}
    evaluated = cli("evaluate", str(bag), "--json")
    assert evaluated.returncode == 0, evaluated.stderr
    assert json.loads(evaluated.stdout) == printed


def _bag_with_one_topic(path):
    writer = BagWriter(path)
    writer.add_topic("/suspension/road/profile", STEP_TOPICS[0].type)
    writer.close()


@pytest.mark.parametrize(
    ("make", "says"),
    [
        (lambda p: None, "no such bag"),
        (lambda p: p.write_bytes(b""), "the file is empty"),
        (lambda p: p.write_text("not a bag at all\n"), "not an MCAP file"),
        (lambda p: p.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 64), "the MCAP file is truncated"),
        (_bag_with_one_topic, "the bag lacks topics the metrics need"),
    ],
)
def test_evaluate_bad_input_is_one_line_exit_2(tmp_path, make, says):
    target = tmp_path / "input.mcap" if make is not _bag_with_one_topic else tmp_path / "thin"
    make(target)
    done = (
        cli("evaluate", str(target), "--config", str(resolve().source))
        if make is _bag_with_one_topic
        else cli("evaluate", str(target))
    )
    assert done.returncode == 2
    assert says in done.stderr and done.stderr.count("\n") == 1


def rewrite_as_another_recorder(source, target, keep_diagnostics):
    """A bag as ``ros2 bag record -a`` of the live graph writes it: zstd chunks (as its zstd_fast
    and zstd_small presets write them; its default is uncompressed, as ours), receive-time stamps,
    extra topics, none of our metadata.
    """
    from mcap.writer import CompressionType, Writer
    from rcl_interfaces.msg import Log
    from rclpy.serialization import serialize_message

    target.mkdir()
    with open(source / "bag_0.mcap", "rb") as handle, open(target / "live_0.mcap", "wb") as out:
        reader = make_reader(handle)
        summary = reader.get_summary()
        assert summary is not None
        writer = Writer(out, chunk_size=64 * 1024, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library="libmcap 1.4.1")
        schemas, channels = {}, {}
        rosout_schema = writer.register_schema(
            "rcl_interfaces/msg/Log", "ros2msg", full_definition("rcl_interfaces/msg/Log").encode()
        )
        rosout = writer.register_channel(
            "/rosout",
            "cdr",
            rosout_schema,
            {"offered_qos_profiles": "", "topic_type_hash": type_hash("rcl_interfaces/msg/Log")},
        )
        for channel in summary.channels.values():
            if channel.topic == "/diagnostics" and not keep_diagnostics:
                continue
            schema = summary.schemas[channel.schema_id]
            if schema.name not in schemas:
                schemas[schema.name] = writer.register_schema(schema.name, "ros2msg", schema.data)
            channels[channel.id] = writer.register_channel(
                channel.topic,
                "cdr",
                schemas[schema.name],
                {"offered_qos_profiles": "", "topic_type_hash": ""},
            )
        received_ns = 1_765_000_000_000_000_000
        for index, (_, channel, message) in enumerate(reader.iter_messages(log_time_order=True)):
            received_ns += 1_000 + (index * 7919) % 50_000
            if channel.id in channels:
                writer.add_message(
                    channels[channel.id], received_ns, message.data, received_ns, index
                )
            if index % 500 == 0:
                writer.add_message(
                    rosout,
                    received_ns,
                    serialize_message(Log(name="other_stack", msg=f"tick {index}")),
                    received_ns,
                    index,
                )
        writer.finish()


@pytest.mark.parametrize("keep_diagnostics", [True, False])
def test_a_bag_from_another_recorder_evaluates_with_its_config(
    recorded, tmp_path, keep_diagnostics
):
    bag, printed = recorded
    with open(bag / "bag_0.mcap", "rb") as handle:
        info = next(
            record
            for record in make_reader(handle).iter_metadata()
            if record.name == METADATA_RECORD
        ).metadata
    rewrite_as_another_recorder(bag, tmp_path / "live", keep_diagnostics)
    (tmp_path / "run.yaml").write_text(info["config"])
    done = cli("evaluate", str(tmp_path / "live"), "--config", str(tmp_path / "run.yaml"), "--json")
    assert done.returncode == 0, done.stderr
    metrics = json.loads(done.stdout)
    if keep_diagnostics:
        assert metrics == printed
    else:
        assert "unavailable" in metrics.pop("energy_audit")
        ledger_only = {
            "mechanical_energy_j",
            "peak_current_a",
            "storage_final_voltage_v",
            "linkage_end_stop_fraction",
            "clutch_engaged_fraction",
            "energy_balance_error",
            "energy_audit_j",
        }
        # the ledgers refine these: without them they are the published steps' figures
        refined = {
            "harvested_energy_j",
            "actuation_energy_j",
            "net_energy_j",
            "mean_harvested_power_w",
            "rms_linkage_force_n",
        }
        kept = ledger_only | refined
        assert metrics.keys() == printed.keys() - ledger_only
        assert {k: v for k, v in metrics.items() if k not in kept} == {
            k: v for k, v in printed.items() if k not in kept
        }
        assert metrics["net_energy_j"] == pytest.approx(printed["net_energy_j"], rel=1e-9)
        assert 0.0 < metrics["harvested_energy_j"] <= printed["harvested_energy_j"]
        assert metrics["actuation_energy_j"] <= printed["actuation_energy_j"]
        assert metrics["rms_linkage_force_n"] == pytest.approx(
            printed["rms_linkage_force_n"], rel=0.05
        )
    without_config = cli("evaluate", str(tmp_path / "live"))
    assert without_config.returncode == 2 and "pass --config FILE" in without_config.stderr
