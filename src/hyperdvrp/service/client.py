"""The replay client: plays a benchmark's day against a running service, as an order system would.

It creates the day with the requests known at the start, then posts every
later request once the day has reached its availability time (with the
manual clock it first sets the clock to that time), and finally reads the
result.  The requests go in :func:`hyperdvrp.simulation.submission_order`'s
order, so with the manual clock the day is exactly ``hyperdvrp solve``'s.

Every call is retried on a transport error (the server restarting) until
``patience`` seconds have passed: posts are idempotent by request id and a
clock set to the same time twice plans nothing the second time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx

from ..algorithms import default_config
from ..core import HyperdvrpError, Instance, instance_request, known_at_start, load_instance

__all__ = ["ReplayError", "Replay", "replay"]


class ReplayError(HyperdvrpError):
    """The server refused a call, or could not be reached for longer than the patience."""


def _request_json(inst: Instance, r: int) -> dict[str, Any]:
    q = instance_request(inst, r)
    return {"id": q.id, "x": q.x, "y": q.y, "demand": q.demand, "service": q.service}


@dataclass
class Replay:
    """One benchmark day played against ``url``; :meth:`run` returns the result JSON."""

    instance: Instance
    url: str
    algorithm: str = "greedy"
    seed: int = 1
    clock: str = "manual"
    speed: float = 1.0
    settings: dict[str, Any] | None = None
    token: str | None = None
    patience: float = 60.0
    client: httpx.Client | None = None
    day_id: str | None = None

    def __post_init__(self) -> None:
        headers = {"Authorization": f"Bearer {self.token}"} if self.token else {}
        if self.client is None:
            self.client = httpx.Client(base_url=self.url, headers=headers, timeout=600.0)
        elif headers:
            self.client.headers.update(headers)

    def _call(self, method: str, path: str, **kw: Any) -> Any:
        """One call, retried while the server cannot be reached; a 4xx or 5xx answer is an error."""
        assert self.client is not None
        give_up = time.monotonic() + self.patience
        while True:
            try:
                return self._answer(method, path, self.client.request(method, path, **kw))
            except httpx.TransportError as exc:
                if time.monotonic() > give_up:
                    raise ReplayError(
                        f"{self.url} cannot be reached ({exc}); gave up after {self.patience:g} s"
                    ) from None
                time.sleep(0.2)

    @staticmethod
    def _answer(method: str, path: str, resp: httpx.Response) -> Any:
        if resp.status_code >= 400:
            try:
                detail = resp.json().get("detail", resp.text)
            except ValueError:
                detail = resp.text
            raise ReplayError(f"{method} {path}: {resp.status_code} {detail}")
        return resp.json()

    def _cutoff(self) -> float:
        given = (self.settings or {}).get("cutoff")
        if given is not None:
            return float(given)
        return default_config("2mpso" if self.algorithm == "auto" else self.algorithm).cutoff

    def _create(self, body: dict[str, Any]) -> str:
        """Create the day once; if the server died before answering, pick up the day it made, if any."""
        assert self.client is not None
        before = {d["id"] for d in self._call("GET", "/days")}
        try:
            return self._answer("POST", "/days", self.client.post("/days", json=body))["id"]
        except httpx.TransportError:
            for d in self._call("GET", "/days"):
                if d["id"] not in before and d["name"] == body["name"]:
                    return d["id"]
            return self._call("POST", "/days", json=body)["id"]

    def run(self) -> dict[str, Any]:
        inst = self.instance
        morning = known_at_start(inst, self._cutoff())
        first = [r for r in range(1, inst.n_requests + 1) if morning[r]]
        later = sorted(
            (r for r in range(1, inst.n_requests + 1) if not morning[r]), key=lambda r: (float(inst.available[r]), r)
        )
        clock: dict[str, Any] = {"mode": "manual"} if self.clock == "manual" else {"mode": "real", "speed": self.speed}
        body = {
            "name": inst.name,
            "depot": {"x": float(inst.coords[0, 0]), "y": float(inst.coords[0, 1])},
            "capacity": float(inst.capacity),
            "day_length": float(inst.day_length),
            "settings": {k: v for k, v in (self.settings or {}).items() if v is not None},
            "algorithm": self.algorithm,
            "seed": self.seed,
            "clock": clock,
            "requests": [_request_json(inst, r) for r in first],
        }
        if self.day_id is None:
            self.day_id = self._create(body)
        base = f"/days/{self.day_id}"
        if self.clock == "manual":
            now = self._call("GET", base)["time"]  # a resumed day: what was posted before is posted again, idempotently
            for r in later:
                a = float(inst.available[r])
                if a > now:
                    self._call("POST", f"{base}/clock", json={"time": a})
                    now = a
                self._call("POST", f"{base}/requests", json=_request_json(inst, r))
            self._call("POST", f"{base}/clock", json={"time": float(inst.day_length)})
        else:
            status = self._call("GET", base)
            t0, m0 = status["time"], time.monotonic()
            for r in later:
                wait = (float(inst.available[r]) - t0) / self.speed - (time.monotonic() - m0)
                if wait > 0:
                    time.sleep(wait)
                self._call("POST", f"{base}/requests", json=_request_json(inst, r))
            while not self._call("GET", base)["closed"]:
                time.sleep(min(1.0, max(0.05, inst.day_length / self.speed / 200)))
        return self._call("GET", f"{base}/result")


def replay(instance: str | Path | Instance, url: str, **kw: Any) -> dict[str, Any]:
    """Play ``instance``'s day against the service at ``url``; the result JSON (see :class:`Replay`)."""
    inst = instance if isinstance(instance, Instance) else load_instance(instance)
    return Replay(inst, url, **kw).run()
