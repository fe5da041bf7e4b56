"""The road a bag recorded: its ``road/profile`` samples (distance, height, time stamp), read
for a run that replays it (``road_profile.profile=recorded``)."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

from suspension_regen.errors import BagError
from suspension_regen.recording.bag import bag_file


def read_recorded_road(where: Path) -> tuple[list[float], list[float], list[int]]:
    """The distances (m), heights (m) and log times (ns) of the first ``road/profile`` topic of the
    bag at ``where`` (a directory or an ``.mcap`` file), in time order.

    Raises:
        BagError: no bag there, or one that cannot be read.
    """
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    file = bag_file(where)
    distances: list[float] = []
    heights: list[float] = []
    stamps: list[int] = []
    try:
        # the schema parser prints its complaint about a damaged schema; the error below says it
        with open(file, "rb") as handle, contextlib.redirect_stderr(io.StringIO()):
            reader = make_reader(handle, decoder_factories=[DecoderFactory()])
            summary = reader.get_summary()
            topics = (
                [c.topic for c in summary.channels.values() if c.topic.endswith("/road/profile")]
                if summary is not None
                else []
            )
            for _, _, message, decoded in reader.iter_decoded_messages(
                topics=topics[:1], log_time_order=True
            ):
                distances.append(decoded.point.x)
                heights.append(decoded.point.z)
                stamps.append(message.log_time)
    except Exception as error:  # noqa: BLE001 - any reader failure means the bag is unusable
        raise BagError(
            f"{str(where)!r} cannot be read ({error.__class__.__name__}: {error})"
        ) from None
    return distances, heights, stamps
