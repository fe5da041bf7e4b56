"""Benchmark: the recorder's bag writer against rosbags' MCAP writer, on the graph's own messages.

Records a single-process lockstep run of the default config at 1 kHz, reads its
serialized messages back, and writes them again, in the same process run, with this
package's ``BagWriter`` (its own MCAP writer) and with ``rosbags.rosbag2.Writer`` (version 9, MCAP).
Prints
messages and megabytes per second of each, their ratio, and the rate at which the
lockstep graph itself produces messages at 1 kHz (the recorder must never be what
holds a run back).

    .venv/bin/python bench/bench_recorder.py [--duration S] [--repeat N]
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

from mcap.reader import make_reader

from suspension_regen.config import resolve
from suspension_regen.graph.run import run_graph
from suspension_regen.recording.bag import BagWriter, full_definition, type_hash

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import arguments, best_of


def main() -> None:
    args = arguments(__doc__ or "", 10.0, 3)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    scratch = Path(tempfile.mkdtemp(prefix="bench-recorder-"))
    try:
        run = run_graph(
            resolve(None, ["sim.rate_hz=1000.0"], args.duration),
            single_process=True,
            record=scratch / "source",
        )
        with open(next((scratch / "source").glob("*.mcap")), "rb") as handle:
            reader = make_reader(handle)
            summary = reader.get_summary()
            assert summary is not None
            types = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
            qos = {c.topic: c.metadata["offered_qos_profiles"] for c in summary.channels.values()}
            messages = [
                (channel.topic, message.log_time, message.data)
                for _, channel, message in reader.iter_messages(log_time_order=True)
            ]
        total_bytes = sum(len(data) for _, _, data in messages)

        def ours() -> None:
            target = scratch / "ours"
            shutil.rmtree(target, ignore_errors=True)
            writer = BagWriter(target)
            for topic, name in types.items():
                writer.add_raw_topic(
                    topic, name, full_definition(name).encode(), qos[topic], type_hash(name)
                )
            for topic, stamp_ns, data in messages:
                writer.write(topic, data, stamp_ns)
            writer.close()

        def theirs() -> None:
            from rosbags.rosbag2 import StoragePlugin, Writer

            target = scratch / "rosbags"
            shutil.rmtree(target, ignore_errors=True)
            with Writer(target, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
                connections = {
                    topic: writer.add_connection(
                        topic, name, msgdef=full_definition(name), rihs01=type_hash(name)
                    )
                    for topic, name in types.items()
                }
                for topic, stamp_ns, data in messages:
                    writer.write(connections[topic], stamp_ns, data)

        ours_s, _ = best_of(args.repeat, ours)
        theirs_s, _ = best_of(args.repeat, theirs)
        count = len(messages)
        graph_rate = count / run.wall_s
        print(
            f"{count} messages, {total_bytes / 1e6:.2f} MB from a {args.duration:g} s run at 1 kHz;"
            f" best of {args.repeat}"
        )
        print(
            f"  suspension_regen BagWriter   {count / ours_s:10.0f} msg/s "
            f" {total_bytes / ours_s / 1e6:7.1f} MB/s"
        )
        print(
            f"  rosbags Writer (MCAP, v9)    {count / theirs_s:10.0f} msg/s "
            f" {total_bytes / theirs_s / 1e6:7.1f} MB/s"
        )
        print(f"  ours / rosbags               {theirs_s / ours_s:10.2f} x  (target: at least 1 x)")
        print(
            f"  the lockstep graph produced  {graph_rate:10.0f} msg/s (single process); the writer"
            f" is {count / ours_s / graph_rate:.0f} x faster"
        )
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
