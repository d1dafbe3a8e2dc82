"""The live page against a real dispatch service on 127.0.0.1, in a real headless Chromium.

Half of c50's day is played against the server with the manual clock, as an
order system would; the page must show what the API says, and follow it
when the clock moves, without reloading.
"""

from __future__ import annotations

import importlib.util
import os
import socket
import subprocess
import sys
import time

import pytest

from hyperdvrp.core import instance_request, known_at_start, load_instance

httpx = pytest.importorskip("httpx", reason="the live page tests need httpx")
if importlib.util.find_spec("hyperdvrp.service") is None:
    pytest.skip("no dispatch service (hyperdvrp.service) in this tree: the live page has nothing to run against",
                allow_module_level=True)

def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """``hyperdvrp serve`` in its own process on a free loopback port; its base URL."""
    folder, port = tmp_path_factory.mktemp("serve"), free_port()
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    with open(folder / "serve.log", "wb") as log:  # a file, not a pipe: a full pipe would stall the server
        proc = subprocess.Popen(
            [sys.executable, "-m", "hyperdvrp", "serve", "--store", str(folder / "days.sqlite"), "--port", str(port)],
            env=env, stdout=log, stderr=subprocess.STDOUT)
        url = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 60
        while True:
            try:
                httpx.get(f"{url}/days", timeout=1).raise_for_status()
                break
            except httpx.TransportError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    proc.kill()
                    pytest.fail(f"the service did not start: {(folder / 'serve.log').read_text()[-2000:]}")
                time.sleep(0.2)
        yield url
        proc.terminate()
        proc.wait(10)


class Day:
    """c50 played against the server like an order system: requests posted when they arrive."""

    def __init__(self, url: str, algorithm: str = "greedy"):
        self.inst = load_instance("c50")
        self.api = httpx.Client(base_url=url, timeout=120)
        morning = known_at_start(self.inst, 0.5)
        n = self.inst.n_requests
        self.later = sorted((r for r in range(1, n + 1) if not morning[r]), key=lambda r: (self.inst.available[r], r))
        depot = self.inst.coords[0]
        body = {
            "name": "c50 live", "depot": {"x": float(depot[0]), "y": float(depot[1])},
            "capacity": float(self.inst.capacity), "day_length": float(self.inst.day_length),
            "settings": {"budget": 1000}, "algorithm": algorithm, "seed": 1, "clock": {"mode": "manual"},
            "requests": [self.request(r) for r in range(1, n + 1) if morning[r]],
        }
        answer = self.api.post("/days", json=body)
        answer.raise_for_status()
        self.id = answer.json()["id"]
        self.now = 0.0

    def request(self, r: int) -> dict:
        q = instance_request(self.inst, r)
        return {"id": q.id, "x": q.x, "y": q.y, "demand": q.demand, "service": q.service}

    def play_until(self, t: float) -> None:
        """Post every request that arrives by ``t`` at its time, then set the clock to ``t``."""
        while self.later and self.inst.available[self.later[0]] <= t:
            r = self.later.pop(0)
            self.clock(float(self.inst.available[r]))
            self.api.post(f"/days/{self.id}/requests", json=self.request(r)).raise_for_status()
        self.clock(t)

    def clock(self, t: float) -> None:
        if t > self.now:
            self.api.post(f"/days/{self.id}/clock", json={"time": t}).raise_for_status()
            self.now = t

    def get(self, what: str = "") -> object:
        answer = self.api.get(f"/days/{self.id}{what}")
        answer.raise_for_status()
        return answer.json()


def shown_states(page) -> dict[str, str]:
    script = "els => els.map(e => [e.dataset.request, e.dataset.state])"
    return dict(page.eval_on_selector_all("[data-request]", script))


def wait_for_states(page, expected: dict[str, str]) -> None:
    """Wait (a few seconds at most) until the page shows exactly ``expected``, request by request."""
    page.wait_for_function(
        """expected => {
            const shown = Object.fromEntries([...document.querySelectorAll('[data-request]')]
                .map(e => [e.dataset.request, e.dataset.state]));
            return JSON.stringify(Object.entries(shown).sort()) === JSON.stringify(Object.entries(expected).sort());
        }""", arg=expected, timeout=10_000)


def api_states(day: Day) -> dict[str, str]:
    return {str(r["id"]): r["state"] for r in day.get("/requests")}


def test_the_list_of_days_links_to_each_day(page, server):
    day = Day(server)
    page.goto(f"{server}/")
    link = page.locator(f'tr[data-day="{day.id}"] a')
    link.wait_for()
    link.click()
    page.wait_for_url(f"**/days/{day.id}/view")
    page.locator("[data-request]").first.wait_for()


def test_the_live_page_follows_the_day_without_reloading(page, shoot, server):
    day = Day(server)
    T = day.inst.day_length
    day.play_until(T / 2)
    page.goto(f"{server}/days/{day.id}/view")
    before = api_states(day)
    wait_for_states(page, before)
    assert page.locator("[data-request]").count() == len(before)
    assert {"pending", "committed", "served"} <= set(before.values())
    plan = day.get("/plan")
    assert page.locator("[data-vehicle]").count() == len(plan["vehicles"]) > 0
    assert float(page.get_attribute("[data-clock]", "data-clock")) == pytest.approx(T / 2)
    assert page.inner_text("#day-length").strip() == f"of {T:.1f}"  # the clock shows how long the day is
    status = day.get()
    assert page.locator("#distance").inner_text() == f"{status['distance_committed']:.2f}"
    assert page.locator("#algorithm").inner_text() == "greedy"
    shoot("live_half.png")

    page.evaluate("window.stillTheSamePage = true")
    day.play_until(0.75 * T)
    after = api_states(day)
    assert after != before
    wait_for_states(page, after)
    assert page.evaluate("window.stillTheSamePage === true"), "the page reloaded"
    assert float(page.get_attribute("[data-clock]", "data-clock")) == pytest.approx(0.75 * T)
    assert page.locator("[data-vehicle]").count() == len(day.get("/plan")["vehicles"])
    shoot("live_three_quarters.png")

    day.play_until(T)
    wait_for_states(page, {r: "served" for r in before | after})
    page.wait_for_selector('body[data-closed="true"]')
    assert page.locator("#status").inner_text() == "closed"


def test_a_posted_request_appears_at_once_as_known(page, server):
    day = Day(server)
    day.play_until(day.inst.day_length / 4)
    page.goto(f"{server}/days/{day.id}/view")
    wait_for_states(page, api_states(day))
    r = day.later.pop(0)  # posted early: before the clock reaches its time, so no slice plans it yet
    day.api.post(f"/days/{day.id}/requests", json=day.request(r)).raise_for_status()
    assert api_states(day)[str(r)] == "known"
    page.wait_for_selector(f'[data-request="{r}"][data-state="known"]', timeout=10_000)
    page.hover(f'[data-request="{r}"]')
    assert page.locator("#tip").inner_text().startswith(f"request {r} · known")


def test_an_auto_day_shows_the_hyper_heuristics_prediction(page, server):
    day = Day(server, "auto")
    choice = day.get()["choice"]
    page.goto(f"{server}/days/{day.id}/view")
    page.locator("[data-request]").first.wait_for()
    assert page.locator("#algorithm").inner_text() == (
        f"{choice['algorithm']} (auto: MEMSO/2MPSO predicted {choice['prediction']:.3f}, "
        f"{choice['model_source']} model)"
    )
