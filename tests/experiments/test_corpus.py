"""The corpus: days rebuilt from their keys, the same every time, real days the simulator runs."""

import collections

import numpy as np
import pytest

from hyperdvrp.algorithms import default_config, make_algorithm
from hyperdvrp.core import BENCHMARKS, load_instance
from hyperdvrp.experiments._corpus import CorpusError, corpus, corpus_of, default_corpus, load_day, parse_day
from hyperdvrp.experiments._runner import RunSpec, execute_run
from hyperdvrp.experiments._store import config_hash


def test_default_corpus_has_every_source_family_and_cutoff():
    days = default_corpus()
    assert len(days) == 315 == len({d.key for d in days})
    families = collections.Counter(d.family for d in days)
    assert families == {"benchmark": 21, "variant": 252, "generated": 42}
    sources = collections.Counter(d.source for d in days)
    assert all(sources[b] == 13 for b in BENCHMARKS)  # the benchmark and its 12 variants
    assert {s for s in sources if s.startswith("gen-")} == {"gen-uniform", "gen-clustered", "gen-mixed"}
    assert {d.cutoff for d in days if d.family == "variant"} == {0.5, 0.6, 0.7, 0.8, 0.9}
    # a prefix of the corpus (a run stopped early) already has variants and generated days
    assert {d.family for d in days[:60]} == {"benchmark", "variant", "generated"}


def test_the_city_days_add_to_the_corpus_without_renaming_a_day():
    """Stored runs are found by day key: the 309 days before the city days keep theirs."""
    before = [d.key for d in default_corpus(city=0)]
    now = [d.key for d in default_corpus()]
    assert len(before) == 309 and now[:309] == before
    city = [load_day(k) for k in now[309:]]
    assert sorted(i.n_requests for i in city) == [500, 500, 500, 1000, 1000, 1000]
    assert {parse_day(k).layout for k in now[309:]} == {"uniform", "clustered", "mixed"}


def test_the_city_corpus_is_the_default_one_and_30_more_days_of_a_citys_size():
    """Its first 315 days are the default corpus's, so a store of those runs only the 30 more."""
    default, city = [d.key for d in default_corpus()], [d.key for d in corpus("city")]
    assert len(city) == 345 == len(set(city)) and city[:315] == default
    more = [load_day(k) for k in city[315:]]
    assert collections.Counter(i.n_requests for i in more) == {500: 15, 1000: 15}
    assert collections.Counter(parse_day(k).layout for k in city[315:]) == {"uniform": 10, "clustered": 10, "mixed": 10}
    assert {parse_day(k).source for k in city[315:]} == {"gen-uniform", "gen-clustered", "gen-mixed"}


def test_the_wide_corpus_is_the_city_one_and_six_days_of_33_more_sources():
    """Every layout, depot and demand distribution but the defaults; day j of each source before day j + 1."""
    city, wide = [d.key for d in corpus("city")], corpus("wide")
    assert len(wide) == 543 == len({d.key for d in wide}) and [d.key for d in wide[:345]] == city
    more = wide[345:]
    sources = collections.Counter(d.source for d in more)
    assert len(sources) == 33 and set(sources.values()) == {6} and not set(sources) & {d.source for d in wide[:345]}
    assert {d.source for d in more[:33]} == set(sources)  # a run stopped early has every source
    assert "gen-mixed-eccentric-quadrant" in sources and "gen-uniform-central-unit" in sources
    built = [load_day(d.key) for d in more]
    assert collections.Counter(i.n_requests for i in built) == {100: 66, 150: 66, 200: 66}
    assert len({tuple(i.coords[1:].ravel()) for i in built}) == 198  # no two days share their customers
    day = load_day("day:gen:mixed:n=150:seed=1001:dynamism=0.7:capacity=5:depot=eccentric:demands=quadrant")
    assert day.coords[0].tolist() == [0, 0] and day.demand[1:].min() >= 1 and day.demand[1:].max() <= 100
    assert corpus_of([d.key for d in wide]) == "wide" and corpus_of([more[0].key]) is None


def test_the_cli_offers_every_corpus():
    from hyperdvrp.cli import build_parser
    from hyperdvrp.experiments._corpus import CORPORA

    run = build_parser()._subparsers._group_actions[0].choices["experiment"]._subparsers._group_actions[0]
    corpus_option = next(a for a in run.choices["run"]._actions if a.dest == "corpus")
    assert tuple(corpus_option.choices) == tuple(CORPORA)


def test_a_set_of_days_is_named_by_the_corpus_it_is_and_not_by_one_it_is_part_of():
    city = [d.key for d in corpus("city")]
    assert corpus_of(reversed(city)) == "city"
    assert corpus_of(city[:315]) == "default"
    assert corpus_of(["c50", city[10]]) is None  # a page made of two days is reproduced by naming them
    assert corpus_of(city[:-1]) is None
    assert corpus_of(["c50", "day:gen:uniform:n=10:seed=1"]) is None
    with pytest.raises(CorpusError, match="no corpus is called 'town'; the corpora are default, city, wide"):
        corpus("town")


def test_variant_keeps_locations_and_resamples_times():
    base = load_instance("c100")
    key = "day:variant:c100:seed=2:cutoff=0.7:capacity=0.75"
    day = load_day(key)
    assert np.array_equal(day.coords, base.coords) and np.array_equal(day.demand, base.demand)
    assert not np.array_equal(day.available, base.available)
    assert day.available[0] == 0 and day.available.max() <= day.day_length
    assert day.capacity == pytest.approx(150.0)
    load_day.cache_clear()
    again = load_day(key)
    assert np.array_equal(again.available, day.available)  # rebuilt from the key alone
    other = load_day("day:variant:c100:seed=3:cutoff=0.7:capacity=0.75")
    assert not np.array_equal(other.available, day.available)


def test_capacity_never_below_the_largest_demand():
    f71 = load_instance("f71")
    day = load_day("day:variant:f71:seed=1:cutoff=0.5:capacity=0.01")
    assert day.capacity == f71.demand.max()


def test_every_generated_day_builds_with_its_key():
    days = [d for d in default_corpus() if d.family == "generated"]
    assert {d.layout for d in days} == {"uniform", "clustered", "mixed"}
    built = [load_day(d.key) for d in days]
    assert {i.n_requests for i in built} == {100, 150, 200, 300, 500, 1000}  # up to a city's day
    first = built[0]
    assert first.name == days[0].key
    a = first.available[1:]
    share = float(np.mean((a > 0) & (a <= 0.5 * first.day_length)))  # revealed during the day
    assert share == pytest.approx(0.3, abs=0.01)  # day 0 has dynamism 0.3


@pytest.mark.parametrize(
    "key",
    [
        "c51",
        "day:variant:c999:seed=1:cutoff=0.5:capacity=1",
        "day:variant:c50:seed=x:cutoff=0.5:capacity=1",
        "day:gen:spiral:n=10:seed=1",
        "day:gen:uniform:n=10",
        "day:gen:uniform:n=10:seed",
        "day:gen:uniform:n=10:seed=1:depot=north",
        "day:gen:uniform:n=10:seed=1:demands=2-9",
    ],
)
def test_bad_keys_are_one_sentence(key):
    with pytest.raises(CorpusError) as exc:
        parse_day(key)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    ("key", "words"),
    [
        ("day:gen:uniform:n=10:seed=1:depots=random", "a gen day has no field 'depots'; its fields are n, seed,"),
        ("day:variant:c50:seed=1:cutoff=0.5:capacity=1:n=3", "a variant day has no field 'n'; its fields are seed,"),
    ],
)
def test_a_field_a_day_does_not_have_is_refused_not_ignored(key, words):
    with pytest.raises(CorpusError, match=words):
        parse_day(key)


def test_runner_runs_a_day_key_with_its_cutoff():
    day = parse_day("day:variant:c50:seed=1:cutoff=0.9:capacity=1")
    config = default_config("greedy", cutoff=day.cutoff)
    params = make_algorithm("greedy").params()
    spec = RunSpec(day.key, "greedy", 1, config, params, config_hash(config.to_dict(), params))
    record = execute_run(spec)
    assert record.instance == day.key and record.simulation["cutoff"] == 0.9
    served = sum(len(r["stops"]) for r in record.routes)
    assert served + len(record.rejected) == 50
