"""The generator of dynamic days, the CVRPLIB converter and the Kilby-format writer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers import CVRPLIB
from hyperdvrp.core import (
    GenerateError,
    Instance,
    InstanceFormatError,
    LocatedError,
    UnknownInstanceError,
    generate_day,
    known_at_start,
    load_instance,
    read_instance,
    static_to_day,
    write_instance,
)

FIELDS = ("coords", "demand", "service", "available")


def same_day(a: Instance, b: Instance) -> bool:
    return (
        a.name == b.name
        and a.capacity == b.capacity
        and a.day_length == b.day_length
        and all(np.array_equal(getattr(a, f), getattr(b, f)) for f in FIELDS)
    )


def mean_nearest_neighbour(instance: Instance) -> float:
    xy = instance.coords[1:]
    d = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    np.fill_diagonal(d, np.inf)
    return float(d.min(axis=1).mean())


def test_same_seed_gives_the_same_day_and_the_same_bytes(tmp_path: Path) -> None:
    a, b = generate_day(300, layout="mixed", seed=7), generate_day(300, layout="mixed", seed=7)
    assert same_day(a, b)
    write_instance(a, tmp_path / "a.vrp")
    write_instance(b, tmp_path / "b.vrp")
    assert (tmp_path / "a.vrp").read_bytes() == (tmp_path / "b.vrp").read_bytes()
    write_instance(generate_day(300, layout="mixed", seed=8), tmp_path / "c.vrp")
    assert (tmp_path / "c.vrp").read_bytes() != (tmp_path / "a.vrp").read_bytes()


@pytest.mark.parametrize("layout", ["uniform", "clustered", "mixed"])
def test_a_written_day_reads_back_equal(tmp_path: Path, layout: str) -> None:
    day = generate_day(200, layout=layout, seed=3)
    back = read_instance(write_instance(day, tmp_path / "day.vrp"))
    assert same_day(day, back)


def test_a_benchmark_written_reads_back_equal(tmp_path: Path) -> None:
    c50 = load_instance("c50")
    assert same_day(c50, read_instance(write_instance(c50, tmp_path / "c50.vrp")))


def test_non_integral_values_are_written_exactly(tmp_path: Path) -> None:
    day = Instance(
        name="odd",
        capacity=10.5,
        day_length=100.25,
        coords=[[0.1, 0.2], [1 / 3, 2 / 3], [5.0, 5.0]],
        demand=[0, 1e-3, 0],
        service=[0, 0.7, 2],
        available=[0, 33.3, 0],
    )
    assert same_day(day, read_instance(write_instance(day, tmp_path / "odd.vrp")))


def test_clustered_days_are_denser_than_uniform_ones() -> None:
    for seed in (1, 2):
        uniform = mean_nearest_neighbour(generate_day(400, layout="uniform", seed=seed))
        mixed = mean_nearest_neighbour(generate_day(400, layout="mixed", seed=seed))
        clustered = mean_nearest_neighbour(generate_day(400, layout="clustered", seed=seed))
        assert clustered < mixed < uniform
        assert clustered < 0.75 * uniform


@pytest.mark.parametrize("dynamism", [0.0, 0.25, 0.5, 0.9, 1.0])
def test_the_dynamism_is_the_share_revealed_during_the_day(dynamism: float) -> None:
    day = generate_day(401, seed=5, dynamism=dynamism)
    revealed = ~known_at_start(day, cutoff=0.5)[1:]
    assert revealed.sum() == round(dynamism * 401)
    a = day.available[1:]
    assert (a > 0).all() and (a < day.day_length).all() and (a == np.round(a)).all()


def test_the_capacity_and_the_day_are_relative_to_the_requests() -> None:
    day = generate_day(500, seed=2, capacity=7.5, day_length=6.0)
    assert day.capacity == round(7.5 * day.demand[1:].mean())
    radius = np.hypot(*(day.coords[1:] - day.coords[0]).T).max()
    assert day.day_length == np.floor(6.0 * radius)
    assert np.all(day.service[1:] == round(0.226 * radius)) and day.service[0] == 0
    assert day.demand[1:].min() >= 1 and day.demand[1:].max() <= 40


def test_the_defaults_reproduce_the_benchmarks_tightness() -> None:
    """The benchmarks: about 10 requests a vehicle, T = floor(8 R), half the requests revealed during the day."""
    day = generate_day(1000, seed=0)
    assert 9 <= day.capacity / day.demand[1:].mean() <= 11
    radius = np.hypot(*(day.coords[1:] - day.coords[0]).T).max()
    assert day.day_length == np.floor(8 * radius)
    assert day.n_requests == 1000 and (~known_at_start(day)[1:]).sum() == 500


def test_the_default_depot_and_demands_draw_the_days_they_drew_before_there_were_others() -> None:
    """Stored runs are found by day key: a day without a depot or demands named must not move."""
    day = generate_day(4, layout="mixed", seed=11)
    assert day.coords.tolist() == [[500, 500], [128, 797], [499, 590], [602, 712], [28, 485]]
    assert day.demand.tolist() == [0, 6, 17, 38, 22] and day.available.tolist() == [0, 1437, 1806, 2182, 2878]
    assert (day.capacity, day.day_length, day.service[1]) == (208, 3808, 108)


def test_the_depot_is_central_eccentric_or_random() -> None:
    central, eccentric, random = (generate_day(300, seed=5, depot=d) for d in ("central", "eccentric", "random"))
    assert central.coords[0].tolist() == [500, 500] and eccentric.coords[0].tolist() == [0, 0]
    depot = random.coords[0]
    assert depot.tolist() not in ([500, 500], [0, 0]) and ((depot >= 0) & (depot <= 1000)).all()
    assert np.array_equal(central.coords[1:], eccentric.coords[1:])  # the same customers, drawn first
    # the day and the service time follow the distance to the farthest customer: longer from a corner
    assert eccentric.day_length > 1.5 * central.day_length and eccentric.service[1] > 1.5 * central.service[1]
    assert eccentric.name == "uniform-n300-s5-eccentric" and central.name == "uniform-n300-s5"


def test_the_demand_distributions_are_uchoa_et_al_s() -> None:
    unit = generate_day(400, seed=1, demands="unit", capacity=7)
    assert (unit.demand[1:] == 1).all() and unit.capacity == 7  # the capacity counts stops
    sl = generate_day(2000, seed=1, demands="small-large", capacity=5).demand[1:]
    small = sl <= 10
    assert ((sl >= 1) & (sl <= 10) | (sl >= 50) & (sl <= 100)).all() and 0.65 <= small.mean() <= 0.97
    q = generate_day(2000, layout="clustered", seed=2, demands="quadrant")
    xy, d = q.coords[1:], q.demand[1:]
    even = (xy[:, 0] >= 500) == (xy[:, 1] >= 500)
    assert (d[even] >= 51).all() and (d[even] <= 100).all() and (d[~even] >= 1).all() and (d[~even] <= 50).all()


def test_the_capacity_is_never_below_the_largest_demand() -> None:
    day = generate_day(200, seed=3, demands="small-large", capacity=1)  # 1 mean demand holds no large one
    assert day.capacity == day.demand.max() > round(day.demand[1:].mean())


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"n": 10, "depot": "north"}, "unknown depot 'north'; the depots are central, eccentric, random"),
        ({"n": 10, "demands": "2-9"}, "unknown demand distribution '2-9'; the demand distributions are 1-40, unit"),
        ({"n": 0}, "number of requests"),
        ({"n": 10**9}, "visit limit"),
        ({"n": 10, "layout": "grid"}, "unknown layout"),
        ({"n": 10, "capacity": 0}, "capacity"),
        ({"n": 10, "day_length": -1}, "day length"),
        ({"n": 10, "day_length": float("nan")}, "day length"),
        ({"n": 10, "dynamism": 1.5}, "dynamism"),
        ({"n": 10, "seed": -1}, "seed"),
        ({"n": 10, "day_length": 1e-3}, "day would last"),
    ],
)
def test_bad_parameters_are_one_line_errors(kwargs: dict, words: str) -> None:
    from hyperdvrp.core import HyperdvrpError

    n = kwargs.pop("n")
    with pytest.raises(HyperdvrpError) as err:
        generate_day(n, **kwargs)
    assert words in str(err.value) and "\n" not in str(err.value)



def test_a_cvrplib_instance_becomes_a_dynamic_day(tmp_path: Path) -> None:
    src = tmp_path / "toy.vrp"
    src.write_text(CVRPLIB)
    day = static_to_day(src, seed=4, dynamism=0.6)
    assert day.name == "toy-n6-k2" and day.n_requests == 5 and day.capacity == 30
    assert day.coords[0].tolist() == [50, 50] and day.coords[1].tolist() == [10, 20]
    assert day.demand.tolist() == [0, 12, 7, 9, 14, 3]
    radius = np.hypot(*(day.coords[1:] - day.coords[0]).T).max()
    assert day.day_length == np.floor(8 * radius)
    assert (~known_at_start(day)[1:]).sum() == 3
    assert same_day(day, static_to_day(src, seed=4, dynamism=0.6))
    back = read_instance(write_instance(day, tmp_path / "toyD.vrp"))
    assert same_day(day, back)


def test_a_cvrplib_file_keeps_its_service_times_and_its_route_limit(tmp_path: Path) -> None:
    src = tmp_path / "svc.vrp"
    src.write_text(CVRPLIB.replace("CAPACITY : 30", "CAPACITY : 30\nDISTANCE : 400\nSERVICE_TIME : 10"))
    day = static_to_day(src)
    assert day.day_length == 400 and day.service.tolist() == [0, 10, 10, 10, 10, 10]
    assert static_to_day(src, day_length=10).day_length == np.floor(10 * np.hypot(40, 30))


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (CVRPLIB.replace("TYPE : CVRP", "TYPE : TSP"), "not CVRP"),
        (CVRPLIB.replace("DEPOT_SECTION\n1\n", "DEPOT_SECTION\n1\n2\n"), "2 depots"),
        ("hello\nworld\n", "not a CVRPLIB instance"),
        (CVRPLIB.replace("3 7\n", "3 -7\n"), "negative"),
        (CVRPLIB.replace("CAPACITY : 30", "CAPACITY : 0"), "CAPACITY"),
    ],
)
def test_a_bad_cvrplib_file_is_a_one_line_error(tmp_path: Path, text: str, words: str) -> None:
    src = tmp_path / "bad.vrp"
    src.write_text(text)
    with pytest.raises(LocatedError) as err:
        static_to_day(src)
    assert words in str(err.value) and str(src) in str(err.value) and "\n" not in str(err.value)


def test_a_kilby_file_or_no_file_is_refused(tmp_path: Path) -> None:
    write_instance(load_instance("c50"), tmp_path / "c50D.vrp")
    with pytest.raises(InstanceFormatError, match="already a dynamic day"):
        static_to_day(tmp_path / "c50D.vrp")
    with pytest.raises(UnknownInstanceError, match="no such file"):
        static_to_day(tmp_path / "missing.vrp")


def test_bad_converter_parameters(tmp_path: Path) -> None:
    src = tmp_path / "toy.vrp"
    src.write_text(CVRPLIB)
    with pytest.raises(GenerateError, match="dynamism"):
        static_to_day(src, dynamism=-0.1)
