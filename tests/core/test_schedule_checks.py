import math

import pytest

from hyperdvrp.core import Route, Schedule, Stop
from hyperdvrp.core._schedule_checks import finite_violations


def _schedule(**route_changes) -> Schedule:
    stop = route_changes.pop("stop", Stop(3, 10.0, 12.0))
    route = dict(depart=1.0, return_time=50.0, load=5.0, distance=20.0, stops=(stop,))
    route.update(route_changes)
    return Schedule((Route(**route),))


def test_a_sound_schedule_has_no_finite_violations():
    assert finite_violations(_schedule()) == []
    assert finite_violations(Schedule()) == []


@pytest.mark.parametrize(
    "changes,expected",
    [
        ({"return_time": math.nan}, "route 0: its return time is NaN"),
        ({"distance": math.inf}, "route 0: its distance is infinite"),
        ({"load": -1.0}, "route 0: its load is negative (-1)"),
        ({"depart": -0.5}, "route 0: its departure is negative (-0.5)"),
        ({"stop": Stop(3, math.nan, 12.0)}, "route 0, request 3: its arrival is NaN"),
        ({"stop": Stop(3, 10.0, -math.inf)}, "route 0, request 3: its service start is infinite"),
        ({"stop": Stop(2.5, 10.0, 12.0)}, "route 0, stop 0: the request id is not an integer"),
        ({"distance": "12"}, "route 0: its distance is not a number (str)"),
        ({"load": True}, "route 0: its load is not a number (bool)"),
    ],
)
def test_each_unusable_number_is_one_violation(changes, expected):
    assert finite_violations(_schedule(**changes)) == [expected]


def test_rejections_are_checked_when_the_schedule_has_them():
    class WithRejections:
        routes = ()
        rejected = [{"request": 4, "time": math.nan}, {"request": "x", "time": 3.0}]

    assert finite_violations(WithRejections()) == [
        "rejection 0: its time is NaN", "rejection 1: the request id is not an integer",
    ]


def test_whatever_is_missing_is_reported_not_raised():
    """finite_violations is duck-typed: a schedule without routes or rejections has nothing to check; a
    missing number is not a number (NoneType), a missing id not an integer, missing stops none."""
    from types import SimpleNamespace as Obj

    assert finite_violations(Obj()) == []
    bare = Obj(routes=[Obj(), Obj(depart=0.0, return_time=1.0, load=0.0, distance=0.0, stops=[Obj()])],
               rejected=[Obj()])
    assert finite_violations(bare) == [
        "route 0: its departure is not a number (NoneType)",
        "route 0: its return time is not a number (NoneType)",
        "route 0: its load is not a number (NoneType)",
        "route 0: its distance is not a number (NoneType)",
        "route 1, stop 0: the request id is not an integer",
        "route 1, stop 0: its arrival is not a number (NoneType)",
        "route 1, stop 0: its service start is not a number (NoneType)",
        "rejection 0: the request id is not an integer",
        "rejection 0: its time is not a number (NoneType)",
    ]
