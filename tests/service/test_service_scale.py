"""The dispatch service plays a generated 1,000-request day as solve does."""

from __future__ import annotations

import pytest
from test_service import same_result

from helpers import live_server
from hyperdvrp.algorithms import solve
from hyperdvrp.core import generate_day
from hyperdvrp.service.client import replay


@pytest.mark.slow  # 1,000 requests posted and stored one by one: about 15 s
def test_a_1000_request_day_replayed_on_the_manual_clock_equals_solve(tmp_path):
    algorithm, budget = "memso", 400
    city = generate_day(1_000, layout="clustered", seed=5)
    offline = solve(city, algorithm, seed=2, budget=budget).to_dict()
    with live_server(tmp_path / "s.sqlite") as url:
        online = replay(city, url, algorithm=algorithm, seed=2, settings={"budget": budget})
    same_result(online, offline)
    assert sum(len(r["stops"]) for r in online["routes"]) + len(online["rejected"]) == 1_000
