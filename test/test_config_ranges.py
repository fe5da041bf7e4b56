"""Every config inside the schema's ranges either runs to finite results or is refused, in one
line, before the run; a run whose state stops being finite ends in one line naming the step and
the block, exit 1, nothing written.
"""

import math

import numpy as np
from conftest import faulty_run
from hypothesis import event, given, settings
from hypothesis import strategies as st

from suspension_regen.config import SCHEMA, resolve, with_values
from suspension_regen.errors import ConfigError
from suspension_regen.simulation import simulate

FIXED = {"sim.duration_s", "road_profile.recorded_bag"}
DRAWN = [
    spec
    for spec in SCHEMA
    if spec.key not in FIXED and not spec.is_list and (spec.kind is not str or spec.choices)
]


def value_of(spec):
    if spec.choices is not None:
        return st.sampled_from(spec.choices)
    if spec.kind is bool:
        return st.booleans()
    if spec.kind is int:
        low = int(spec.minimum if spec.minimum is not None else -1000)
        return st.integers(low, int(min(spec.maximum if spec.maximum is not None else 1e6, 1e6)))
    return st.floats(
        spec.minimum if spec.minimum is not None else -1e6,
        spec.maximum if spec.maximum is not None else 1e6,
        exclude_min=spec.minimum_exclusive,
        allow_nan=False,
    )


@st.composite
def changed_keys(draw):
    chosen = draw(
        st.lists(st.sampled_from(DRAWN), min_size=1, max_size=5, unique_by=lambda s: s.key)
    )
    return {spec.key: draw(value_of(spec)) for spec in chosen}


BASE = resolve(None, [], 0.5)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(changed_keys())
def test_a_config_inside_the_ranges_runs_finite_or_is_refused_before_the_run(values):
    try:
        config = with_values(BASE, values)
    except ConfigError as error:
        event("refused")
        assert "\n" not in str(error) and str(error).split(":", 1)[0] in {s.key for s in SCHEMA}
        return
    event("ran")
    result = simulate(config)
    for name, column in result.trace.items():
        assert np.all(np.isfinite(column)), (name, values)
    for name, value in result.metrics.items():
        assert not (isinstance(value, float) and math.isinf(value)), (name, values)


def test_a_simulation_whose_state_stops_being_finite_names_the_step_and_block(tmp_path):
    done = faulty_run(
        "rectifier_supercap", "simulate", "--duration", "0.5", "--out", "out", cwd=tmp_path
    )
    assert done.returncode == 1, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert "step 40: the rectifier_supercap block" in lines[0], lines[0]
    assert not (tmp_path / "out").exists() and done.stdout == ""
