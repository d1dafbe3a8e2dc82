"""Load on the dispatch service: 2,000 requests from 20 concurrent clients during a real-clock c150 day.

    nice python benchmarks/service_load.py                  # the issue's figures (2MPSO, 10^6, ~4 min)
    python benchmarks/service_load.py --minutes 0.5 --budget 20000 --requests 300   # a quick look

Starts ``hyperdvrp serve`` as its own process on 127.0.0.1 with a fresh
store, creates a c150 day (2MPSO, real clock, the day lasting ``--minutes``
of wall time) with c150's morning requests, then 20 clients post
``--requests`` requests between t = 0 and the cut-off, each at its own
time: c150's later requests at their availability times and, to make up
the number, requests near c150's customers (jittered by a few units) at
uniform times.  Each client posts as soon as the day's clock reaches its
request's time.  At the end it prints:

* p50 / p99 / max latency of the posts (client side, HTTP included; goal p99 < 50 ms);
* the slices that finished after the next slice boundary (goal 0);
* the requests lost: accepted in an answer but not served in the result (must be 0).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import numpy as np

from hyperdvrp.algorithms import default_config
from hyperdvrp.core import instance_request, known_at_start, load_instance

SRC = str(Path(__file__).resolve().parents[1] / "src")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def as_json(q) -> dict:
    return {"id": q.id, "x": q.x, "y": q.y, "demand": q.demand, "service": q.service}


def workload(n: int, seed: int) -> tuple[list[dict], list[tuple[float, dict]]]:
    """c150's morning requests, and ``n`` later ones with the time each is posted at."""
    inst = load_instance("c150")
    cfg = default_config("2mpso")
    morning = known_at_start(inst, cfg.cutoff)
    first = [as_json(instance_request(inst, r)) for r in range(1, inst.n_requests + 1) if morning[r]]
    later = [(float(inst.available[r]), as_json(instance_request(inst, r)))
             for r in range(1, inst.n_requests + 1) if not morning[r]]
    rng = np.random.default_rng(seed)
    cut = cfg.cutoff * inst.day_length
    next_id = 1000
    while len(later) < n:
        base = int(rng.integers(1, inst.n_requests + 1))
        x, y = inst.coords[base] + rng.uniform(-3, 3, size=2)
        later.append((float(rng.uniform(0, cut)), {"id": next_id, "x": float(x), "y": float(y),
                                                   "demand": float(rng.integers(1, 6)),
                                                   "service": float(inst.service[base])}))
        next_id += 1
    return first, sorted(later, key=lambda p: p[0])[:n]


async def client(c: httpx.AsyncClient, day: str, jobs: list[tuple[float, dict]], t0: float, speed: float,
                 latencies: list[float], accepted: set[int], errors: list[str]) -> None:
    """One order system: posts its requests at their times, on its own connection."""
    async with c:
        await c.get(f"/days/{day}")  # connect before the first timed post
        for at, body in jobs:
            wait = t0 + at / speed - time.monotonic()
            if wait > 0:
                await asyncio.sleep(wait)
            start = time.perf_counter()
            r = await c.post(f"/days/{day}/requests", json=body)
            latencies.append(time.perf_counter() - start)
            if os.environ.get("LOAD_DEBUG") and latencies[-1] > 0.2:
                print(f"slow post {latencies[-1]*1000:.0f} ms at day time {(start - t0) * speed:.1f} "
                      f"(wall {time.monotonic() - t0:.2f} s)", flush=True)
            if r.status_code != 200:
                errors.append(f"{r.status_code} {r.text[:100]}")
                continue
            for a in r.json()["admissions"]:
                if a["status"] == "accepted":
                    accepted.add(a["request"])


async def run(args: argparse.Namespace) -> int:
    inst = load_instance("c150")
    speed = inst.day_length / (args.minutes * 60)
    store = Path(tempfile.mkdtemp()) / "load.sqlite"
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    server = subprocess.Popen([sys.executable, "-m", "hyperdvrp", "serve", "--store", str(store),
                               "--port", str(port)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        async with httpx.AsyncClient(base_url=base, timeout=600) as c:
            for _ in range(600):
                try:
                    if (await c.get("/days")).status_code == 200:
                        break
                except httpx.TransportError:
                    await asyncio.sleep(0.1)
            first, later = workload(args.requests, args.seed)
            # the clients exist before the day starts: making one costs tens of ms of this process's loop
            clients = [httpx.AsyncClient(base_url=base, timeout=60) for _ in range(args.clients)]
            settings = {"budget": args.budget}
            if args.time_limit:
                settings["time_limit"] = args.time_limit
            made = (await c.post("/days", json={
                "name": "c150-load", "depot": {"x": float(inst.coords[0, 0]), "y": float(inst.coords[0, 1])},
                "capacity": inst.capacity, "day_length": inst.day_length, "settings": settings,
                "algorithm": "2mpso", "seed": args.seed, "clock": {"mode": "real", "speed": speed},
                "requests": first})).json()
            t0 = time.monotonic()
            day = made["id"]
            latencies: list[float] = []
            accepted = {a["request"] for a in made["admissions"] if a["status"] == "accepted"}
            errors: list[str] = []
            shares = [later[k::args.clients] for k in range(args.clients)]
            print(f"c150 day {day}: {len(first)} morning requests, {len(later)} posted by {args.clients} clients, "
                  f"2MPSO at {args.budget} evaluations, day of {args.minutes:g} min (speed {speed:.3f})", flush=True)
            await asyncio.gather(*(client(cl, day, s, t0, speed, latencies, accepted, errors)
                                   for cl, s in zip(clients, shares)))
            while not (await c.get(f"/days/{day}")).json()["closed"]:
                await asyncio.sleep(1.0)
            result = (await c.get(f"/days/{day}/result")).json()
    finally:
        server.terminate()
        server.wait(30)
    from hyperdvrp.service.storage import ServiceStorage

    storage = ServiceStorage(store)
    slices = storage.slices(day)
    rows = storage.requests(day)
    storage.close()
    served = {s["request"] for r in result["routes"] for s in r["stops"]}
    lost = accepted - served
    stored_accepted = {r.id for r in rows if r.accepted}
    ms = sorted(x * 1000 for x in latencies)
    p = lambda q: ms[min(len(ms) - 1, int(round(q * (len(ms) - 1))))]  # noqa: E731
    late = [s.slice for s in slices if s.late]
    print(f"posts            {len(ms)} ({len(errors)} errors), accepted {len(accepted) - len(first)} of them "
          f"plus {len(first)} morning")
    print(f"post latency     p50 {p(0.5):.1f} ms, p99 {p(0.99):.1f} ms, max {ms[-1]:.1f} ms, "
          f"mean {statistics.mean(ms):.1f} ms")
    print(f"slices           {len(slices)} planned, {len(late)} missed their deadline {late}")
    print(f"evaluations      {sum(s.evaluations for s in slices)} "
          f"(per slice min {min(s.evaluations for s in slices)}, max {max(s.evaluations for s in slices)})")
    print(f"lost requests    {len(lost)} (accepted but not served); stored accepted {len(stored_accepted)}, "
          f"served {len(served)}")
    print(f"result           total {result['total_distance']:.2f}, vehicles {result['vehicles']}, "
          f"rejected {len(result['rejected'])}")
    for e in errors[:5]:
        print("error:", e)
    return 0 if not lost and not errors else 1


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--requests", type=int, default=2000, help="requests posted during the day (default 2000)")
    ap.add_argument("--clients", type=int, default=20, help="concurrent clients (default 20)")
    ap.add_argument("--budget", type=int, default=1_000_000, help="2MPSO's evaluations for the day (default 10^6)")
    ap.add_argument("--minutes", type=float, default=4.0, help="wall-clock length of the day (default 4)")
    ap.add_argument("--time-limit", type=float, default=None, help="seconds of planning per slice at most")
    ap.add_argument("--seed", type=int, default=1)
    return asyncio.run(run(ap.parse_args()))


if __name__ == "__main__":
    sys.exit(main())
