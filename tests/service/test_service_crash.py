"""End to end: a real ``hyperdvrp serve`` process, SIGKILLed in the middle of a day, restarted on the same store.

The replay client runs through it all, retrying with its idempotent ids.
Checked: no accepted request lost, every stop committed before the kill
unchanged (vehicle, order, times), the day goes on, and the final result is
still the offline ``solve``'s.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import httpx
from test_service import same_result

from hyperdvrp.algorithms import solve
from hyperdvrp.core import load_instance
from hyperdvrp.service.client import Replay

SRC = str(Path(__file__).resolve().parents[2] / "src")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(store: Path, port: int, log: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": SRC, "NUMBA_NUM_THREADS": "1"}
    return subprocess.Popen(
        [sys.executable, "-m", "hyperdvrp", "serve", "--store", str(store), "--host", "127.0.0.1",
         "--port", str(port)],
        env=env, stdout=log.open("ab"), stderr=subprocess.STDOUT,
    )


def wait_until(predicate, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            if predicate():
                return
        except httpx.TransportError:
            pass
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def test_sigkill_mid_day_loses_nothing_and_the_day_ends_as_offline(tmp_path):
    inst = load_instance("c75")
    budget, seed = 12_000, 11
    offline = solve(inst, "2mpso", seed=seed, budget=budget).to_dict()
    store, port, log = tmp_path / "store.sqlite", free_port(), tmp_path / "server.log"
    url = f"http://127.0.0.1:{port}"
    server = start_server(store, port, log)
    try:
        look = httpx.Client(base_url=url, timeout=30)
        wait_until(lambda: look.get("/days").status_code == 200, 120, "the server to start")
        rp = Replay(inst, url, algorithm="2mpso", seed=seed, settings={"budget": budget}, patience=180)
        outcome: dict = {}

        def play() -> None:
            try:
                outcome["result"] = rp.run()
            except BaseException as exc:  # reported by the main thread
                outcome["error"] = exc

        player = threading.Thread(target=play, daemon=True)
        player.start()
        wait_until(lambda: look.get("/days").json() and look.get("/days").json()[0]["slice"] >= 12, 300,
                   "the day to reach slice 12")
        day = look.get("/days").json()[0]["id"]
        server.send_signal(signal.SIGKILL)
        server.wait(30)
        # what the server had reported before it died: it was on disk before it was said
        # (read from the store, since the server is gone; the last answers are among them)
        from hyperdvrp.service.storage import ServiceStorage

        storage = ServiceStorage(store)
        accepted = {r.id for r in storage.requests(day) if r.accepted}
        commits = [c for s in storage.slices(day) for c in s.commits]
        planned = len(storage.slices(day))
        storage.close()
        assert planned >= 12 and commits and accepted
        time.sleep(0.5)  # the client meanwhile retries against a closed port
        server = start_server(store, port, log)
        player.join(600)
        assert not player.is_alive(), "the replay did not finish after the restart"
        if "error" in outcome:
            raise outcome["error"]
        result = outcome["result"]
        same_result(result, offline)
        # no accepted request lost: every one is served; every commitment unchanged
        served = {s["request"] for r in result["routes"] for s in r["stops"]}
        assert accepted <= served
        stops = {s["request"]: (k, i, s["arrival"]) for k, r in enumerate(result["routes"])
                 for i, s in enumerate(r["stops"])}
        by_vehicle: dict[int, list] = {}
        for c in commits:
            by_vehicle.setdefault(c.vehicle, []).append(c)
        for k, cs in by_vehicle.items():
            for i, c in enumerate(cs):
                assert stops[c.request] == (k, i, c.arrival)
        # the restarted server shows the same commitments in its plan
        plan = look.get(f"/days/{day}/plan").json()
        for k, cs in by_vehicle.items():
            shown = plan["vehicles"][k]["committed"][: len(cs)]
            assert shown == [{"request": c.request, "depart": c.depart, "arrival": c.arrival} for c in cs]
        assert look.get(f"/days/{day}").json()["closed"]
    finally:
        server.kill()
        server.wait(30)


def test_sigkill_of_a_real_clock_day_keeps_every_commitment_and_the_day_goes_on(tmp_path):
    """A real clock's slices cannot be recomputed (deadlines cut them): the stored plans restore the day."""
    inst = load_instance("c50")
    slices, day_wall = 10, 30.0  # room for a restart on a loaded machine (compiling the kernels holds it up)
    store, port, log = tmp_path / "store.sqlite", free_port(), tmp_path / "server.log"
    url = f"http://127.0.0.1:{port}"
    server = start_server(store, port, log)
    try:
        look = httpx.Client(base_url=url, timeout=30)
        wait_until(lambda: look.get("/days").status_code == 200, 120, "the server to start")
        rp = Replay(inst, url, algorithm="memso", seed=5, clock="real", speed=inst.day_length / day_wall,
                    settings={"slices": slices, "budget": 10**8}, patience=120)
        outcome: dict = {}
        player = threading.Thread(target=lambda: outcome.setdefault("result", rp.run()), daemon=True)
        player.start()
        wait_until(lambda: look.get("/days").json() and look.get("/days").json()[0]["slice"] >= 4, 120,
                   "the day to reach slice 4")
        day = look.get("/days").json()[0]["id"]
        server.send_signal(signal.SIGKILL)
        server.wait(30)
        from hyperdvrp.service.storage import ServiceStorage

        storage = ServiceStorage(store)
        accepted = {r.id for r in storage.requests(day) if r.accepted}
        commits = [c for s in storage.slices(day) for c in s.commits]
        storage.close()
        assert commits and accepted
        server = start_server(store, port, log)
        player.join(300)
        assert not player.is_alive() and "result" in outcome, "the replay did not finish after the restart"
        result = outcome["result"]
        served = {s["request"]: (k, i, s["arrival"]) for k, r in enumerate(result["routes"])
                  for i, s in enumerate(r["stops"])}
        assert accepted <= set(served)
        position: dict[int, int] = {}
        for c in commits:
            i = position.get(c.vehicle, 0)
            assert served[c.request] == (c.vehicle, i, c.arrival)
            position[c.vehicle] = i + 1
        assert len(result["routes"]) >= len(position)
    finally:
        server.kill()
        server.wait(30)
