"""A key's declaration checks its values: every default passes its own check, and every key
refuses a wrong type, a value beyond its bounds or outside its choices, naming itself."""

import re

import pytest

from suspension_regen.config import SCHEMA, check_value
from suspension_regen.errors import ConfigError


def test_every_default_passes_its_own_check():
    for spec in SCHEMA:
        assert check_value(spec, spec.default) == spec.default


def _bad_values(spec):
    """A wrong-typed value for every key, and one beyond each bound or outside the choices."""
    kind = spec.kind
    wrong = "text" if kind is not str else 1.5
    yield ([wrong] if spec.is_list else wrong), "has the wrong type"
    if spec.choices is not None:
        yield (
            (["no_such_choice"] if spec.is_list else "no_such_choice"),
            "is not allowed; expected one of",
        )
    for bound, step in ((spec.maximum, 1.0), (spec.minimum, -1.0)):
        if bound is not None:
            value = kind(bound + step * max(1.0, abs(bound)))
            yield ([value] if spec.is_list else value), "is out of range"


@pytest.mark.parametrize("spec", SCHEMA, ids=lambda spec: spec.key)
def test_every_key_refuses_bad_values_by_name(spec):
    for value, says in _bad_values(spec):
        with pytest.raises(ConfigError, match=re.escape(spec.key)) as caught:
            check_value(spec, value)
        assert says in str(caught.value)
