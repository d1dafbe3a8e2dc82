"""Parameters are declared once: every field has its help and, where it is bounded, its range."""

import re
from dataclasses import fields

import pytest

from hyperdvrp.algorithms import ALGORITHMS, algorithm_class, parameter_specs
from hyperdvrp.algorithms._param_validation import Interval

CLASSES = [algorithm_class(n).parameters_class for n in ALGORITHMS if algorithm_class(n).parameters_class]


@pytest.mark.parametrize("name", ALGORITHMS)
def test_every_parameter_says_what_it_does(name):
    for spec in parameter_specs(name):
        assert spec.description, f"{name}.{spec.name} has no help"


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_every_range_takes_its_default_and_refuses_a_value_just_outside(cls):
    for f in fields(cls):
        interval = f.metadata.get("range")
        if interval is None:
            continue
        assert f.default in interval
        outside = interval.left - 1 if interval.left is not None else interval.right + 1
        with pytest.raises(ValueError, match="^" + re.escape(f"{f.name} must be {interval}")):
            cls(**{f.name: type(f.default)(outside)})


@pytest.mark.parametrize(
    ("interval", "text", "inside", "outside"),
    [
        (Interval(1), "at least 1", [1, 10**9], [0]),
        (Interval(0), "non-negative", [0, 0.5], [-1e-12]),
        (Interval(0, None, "neither"), "positive", [1e-12], [0]),
        (Interval(0, 1), "in [0, 1]", [0, 1], [1.0001]),
        (Interval(0, 1, "left"), "in [0, 1)", [0, 0.999], [1]),
    ],
)
def test_interval(interval, text, inside, outside):
    assert str(interval) == text
    assert all(v in interval for v in inside)
    assert not any(v in interval for v in outside)
