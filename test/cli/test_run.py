"""``run``'s bad input refused in one line, before any node starts (the graph's own behaviour is
``test/graph`` and ``test/nodes``)."""

import pytest
from conftest import cli


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--namespace", "9corner"], "'9corner' is not a ROS namespace"),
        (["--namespace", "/a//b"], "'/a//b' is not a ROS namespace"),
        (["--set", "road_profile.grade=Q"], "road_profile.grade: 'Q' is not allowed"),
        (["--duration", "0"], "'0' must be a positive, finite number of seconds"),
        (
            [
                "--set",
                "active_controller.mode=active_lqr",
                "--set",
                "linkage_generator.clutch=dual",
            ],
            "needs linkage_generator.clutch 'locked'",
        ),
    ],
)
def test_run_bad_input_is_one_line_exit_2_before_any_node_starts(args, says):
    done = cli("run", *args)
    assert done.returncode == 2
    assert says in done.stderr and len(done.stderr.strip().splitlines()) == 1
