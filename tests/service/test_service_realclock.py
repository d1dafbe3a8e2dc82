"""The real clock: slices on wall time, planning off the event loop, deadlines kept."""

from __future__ import annotations

import threading
import time

import pytest

from helpers import live_server
from hyperdvrp.core import Schedule, SimulationConfig, load_instance, read_instance, validate
from hyperdvrp.service.client import Replay
from hyperdvrp.service.night import write_day_file
from hyperdvrp.service.storage import ServiceStorage


@pytest.mark.parametrize("planner", ["process", "thread"])
def test_a_real_clock_day_plans_on_time_and_answers_while_it_plans(tmp_path, planner):
    inst = load_instance("c50")
    slices, slice_wall = 5, 1.2
    speed = inst.day_length / slices / slice_wall  # the day lasts 6 s of wall time
    budget = 10**8  # far more than 1.2 s can spend: the deadline stops every slice
    store = tmp_path / "s.sqlite"
    with live_server(store, planner=planner, warmup=planner == "thread") as url:  # as `serve` starts it
        rp = Replay(inst, url, algorithm="2mpso", seed=1, clock="real", speed=speed,
                    settings={"slices": slices, "budget": budget}, patience=30)
        out: dict = {}
        player = threading.Thread(target=lambda: out.setdefault("result", rp.run()), daemon=True)
        player.start()
        while rp.day_id is None:
            time.sleep(0.01)
        latencies = []
        while player.is_alive():
            t0 = time.perf_counter()
            st = rp.client.get(f"/days/{rp.day_id}")
            latencies.append(time.perf_counter() - t0)
            assert st.status_code == 200
            time.sleep(0.05)
        player.join()
        result = out["result"]
        storage = ServiceStorage(store)
        day = storage.days()[0]
        rows = storage.slices(day.id)
        requests = storage.requests(day.id)
        storage.close()
    # every slice planned, none after the next boundary, each cut by its deadline, not its budget
    assert [r.slice for r in rows] == list(range(slices))
    assert not any(r.late for r in rows), [(r.slice, r.late, r.evaluations) for r in rows]
    # a slice whose planner wakes after its deadline (a loaded machine) plans from the warm start alone
    assert all(r.evaluations < budget // slices for r in rows) and any(r.evaluations > 0 for r in rows)
    # the API answered while the optimizer ran: the day spends most of its time planning
    assert len(latencies) > 40 and max(latencies) < 0.5
    # every accepted request is served once, and the schedule is valid for the day as it was posted
    served = sorted(s["request"] for r in result["routes"] for s in r["stops"])
    assert served == sorted(r.id for r in requests if r.accepted)
    file = tmp_path / "day.vrp"
    write_day_file(file, day, [r for r in requests if r.source == "sim"])
    numbered = {r.id: k for k, r in enumerate((r for r in requests if r.source == "sim"), 1)}
    routes = [{**r, "stops": [{**s, "request": numbered[s["request"]]} for s in r["stops"]]}
              for r in result["routes"]]
    assert validate(read_instance(file), Schedule.from_list(routes), SimulationConfig(**result["config"])) == []


WARM_CHECK = """
import numba.core.dispatcher as nd
from hyperdvrp.algorithms import ALGORITHMS, solve
from hyperdvrp.service.planner import warm_up

warm_up()
loaded = []
original = nd.Dispatcher._compile_for_args
def spy(self, *args, **kw):
    loaded.append(self.py_func.__qualname__)
    return original(self, *args, **kw)
nd.Dispatcher._compile_for_args = spy
for name in ALGORITHMS:
    solve("tai75a", name, seed=2, budget=20000)
print(sorted(set(loaded)))
"""


def test_the_warm_up_loads_every_kernel_a_day_calls():
    """After :func:`warm_up`, a whole day of every algorithm calls no kernel for the first time.

    A kernel first called during a real-clock slice loads (tens of milliseconds) after the
    optimizer has checked its deadline; 2MPSO's decode of its best particle did, on every day's
    first slice, until the warm-up planned a day on which the swarm beats the greedy continuation.
    """
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", WARM_CHECK], capture_output=True, text=True, timeout=600, check=True)
    assert out.stdout.strip() == "[]"
