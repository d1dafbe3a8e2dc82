"""The dispatch service's HTTP API: FastAPI routes over :class:`~hyperdvrp.service.day.Day`.

``create_app(store)`` builds the app; ``hyperdvrp serve`` runs it under
uvicorn.  On start-up every day in the store is restored (open days go on
where they were); every write is on disk before its answer.  The browser
pages (:func:`hyperdvrp.web.live.mount`) are served at ``/`` and ``/days/{id}/view``.
"""

from __future__ import annotations

import asyncio
import json
import logging
import math
import secrets
import time
import uuid
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Annotated, Any

from fastapi import Depends, FastAPI, Header, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, StreamingResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from starlette.exceptions import HTTPException as StarletteHTTPException

from ..algorithms import default_config
from ..core import ConfigError, HyperdvrpError, max_visits
from ..web.live import mount as mount_pages
from .day import Day, ServiceError, request_from
from .models import (
    Admissions,
    ClockIn,
    DayCreate,
    DayCreated,
    DayStatus,
    PlanOut,
    RequestBatch,
    RequestIn,
    RequestState,
    VehiclePlan,
)
from .planner import warm_up
from .storage import DayRow, GroupCommit, ServiceStorage

__all__ = ["create_app", "DEFAULT_MAX_BODY", "Service"]

log = logging.getLogger("hyperdvrp.service")

#: largest request body accepted, in bytes (a batch of 10,000 requests fits)
DEFAULT_MAX_BODY = 2 * 1024 * 1024

_bearer = HTTPBearer(auto_error=False, description="the token given to 'hyperdvrp serve --token'")


class Service:
    """The days of one store, and how to make new ones."""

    def __init__(self, store: Path, planner: str = "thread"):
        self.store = store
        self.planner = planner
        self.storage = ServiceStorage(store)
        self.writer = GroupCommit(self.storage)
        self.days: dict[str, Day] = {}

    async def start(self, warmup: bool = False) -> None:
        """Restore every stored day; open real-clock days start planning again (late slices first)."""
        if warmup:
            await asyncio.to_thread(warm_up)  # the in-process planner's kernels (planner processes warm their own)
        for row in self.storage.days():
            day = Day(row, self.storage, self.writer, self.planner)
            await asyncio.to_thread(day.restore)
            self.days[row.id] = day
            if not day.view.closed and day.mode == "real":
                day.task = asyncio.create_task(day.run_real_clock())

    async def stop(self) -> None:
        for day in self.days.values():
            if day.task is not None:
                day.task.cancel()
        await asyncio.gather(*(d.task for d in self.days.values() if d.task), return_exceptions=True)
        for day in self.days.values():
            if day.sim is not None:
                await asyncio.to_thread(day.sim.close)
        self.storage.close()

    def day(self, day_id: str) -> Day:
        day = self.days.get(day_id)
        if day is None:
            raise ServiceError(404, f"no day {day_id!r} on this server")
        return day

    async def create(self, body: DayCreate) -> tuple[Day, dict[str, Any] | None]:
        limit = max_visits()
        if len(body.requests) > limit:
            raise ServiceError(
                422,
                f"requests: {len(body.requests)} requests are more than the {limit} a day may hold "
                "(HYPERDVRP_MAX_VISITS)",
            )
        choice = None
        chosen = body.algorithm
        if chosen == "auto":
            choice = await asyncio.to_thread(_morning_choice, self.store, body)
            chosen = choice["algorithm"]
        overrides = body.settings.model_dump(exclude={"time_limit"})
        try:
            config = default_config(chosen, **overrides)
        except ConfigError as exc:
            raise ServiceError(422, f"settings: {exc}") from None
        day_id = uuid.uuid4().hex[:12]
        spec = {
            "name": body.name or f"day-{day_id}",
            "depot": body.depot.model_dump(),
            "capacity": body.capacity,
            "day_length": body.day_length,
            "area": body.area,
            "config": config.to_dict(),
            "time_limit": body.settings.time_limit,
            "algorithm": body.algorithm,
            "chosen": chosen,
            "choice": choice,
            "seed": body.seed,
            "clock": body.clock.model_dump(),
        }
        created = time.time()
        day = Day(DayRow(day_id, spec, created, 0.0, False, None), self.storage, self.writer, self.planner)
        await asyncio.to_thread(day.start_planner)
        day.created = created = time.time()  # the real clock starts once the planner is ready
        rows = day.first_admissions([request_from(r) for r in body.requests])
        await asyncio.to_thread(self.storage.add_day, day_id, spec, created, rows)
        for row in rows:
            day.view.add_request(row)
        self.days[day_id] = day
        if day.mode == "real":
            day.task = asyncio.create_task(day.run_real_clock())
        return day, choice


def _morning_choice(store: Path, body: DayCreate) -> dict[str, Any]:
    """The hyper-heuristic's choice from the morning alone: the requests known at creation, or the area."""
    import numpy as np

    from ..experiments import HyperHeuristic

    hh = (
        HyperHeuristic(store=store)
        if body.settings.budget is None
        else HyperHeuristic(store=store, budget=body.settings.budget)
    ).fit()
    coords = np.array([[r.x, r.y] for r in body.requests], dtype=float).reshape(-1, 2)
    demand = np.array([r.demand for r in body.requests], dtype=float)
    try:
        choice = hh.choose_day(
            (body.depot.x, body.depot.y),
            body.capacity,
            coords,
            demand,
            area=(body.area[0], body.area[1], body.area[2], body.area[3]) if body.area else None,
            name=body.name or "day",
        )
    except HyperdvrpError as exc:
        raise ServiceError(422, f"auto cannot choose: {exc}") from None
    features = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in choice.features.items()}
    return {
        "algorithm": choice.algorithm,
        "prediction": choice.prediction,
        "features": features,
        "model_source": choice.model_source,
    }


class _BodyLimit:
    """ASGI middleware: refuse a body over ``limit`` bytes with 413, before the route reads it."""

    def __init__(self, app: Any, limit: int):
        self.app, self.limit = app, limit

    async def __call__(self, scope: dict, receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        length = dict(scope.get("headers") or []).get(b"content-length")
        if length is not None and length.isdigit() and int(length) > self.limit:
            return await _too_large(self.limit, send)
        seen, refused = 0, False

        async def limited() -> dict:
            nonlocal seen, refused
            message = await receive()
            if message["type"] == "http.request" and not refused:
                seen += len(message.get("body", b""))
                if seen > self.limit:  # answer now; to the app the client has gone
                    refused = True
                    await _too_large(self.limit, send)
                    return {"type": "http.disconnect"}
            return message

        async def guarded(message: dict) -> None:
            if not refused:
                await send(message)

        await self.app(scope, limited, guarded)


async def _too_large(limit: int, send: Any) -> None:
    body = json.dumps({"detail": f"the request body is over the limit of {limit} bytes"}).encode()
    await send(
        {
            "type": "http.response.start",
            "status": 413,
            "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())],
        }
    )
    await send({"type": "http.response.body", "body": body})


_SHAPES = {"RequestIn", "RequestBatch"}


def _one_sentence(exc: RequestValidationError) -> str:
    """The first validation error as one sentence: where, and what is wrong."""
    errors = list(exc.errors())
    if not errors:
        return "the request is malformed"
    # a body that may take several shapes (one request or a batch): blame the shape it is closest to
    by_shape: dict[str, list] = {}
    for e in errors:
        loc = tuple(e.get("loc", ()))
        shape = str(loc[1]) if len(loc) > 1 and loc[0] == "body" and str(loc[1]) in _SHAPES else ""
        by_shape.setdefault(shape, []).append(e)
    body = getattr(exc, "body", None)
    if isinstance(body, dict) and len(by_shape) > 1:  # the keys say which shape was meant
        meant = "RequestBatch" if "requests" in body else "RequestIn"
        errors = by_shape.get(meant, min(by_shape.values(), key=len))
    else:
        errors = min(by_shape.values(), key=len)
    e = errors[0]
    where = ".".join(str(p) for p in e.get("loc", ()) if p != "body" and str(p) not in _SHAPES) or "the body"
    msg = str(e.get("msg", "is invalid"))
    more = f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})" if len(errors) > 1 else ""
    return f"malformed request: {where}: {msg}{more}"


def create_app(
    store: str | Path,
    *,
    token: str | None = None,
    max_body: int = DEFAULT_MAX_BODY,
    warmup: bool = False,
    planner: str = "thread",
) -> FastAPI:
    """The dispatch service over the store at ``store`` (created if missing).

    With ``token``, every write (POST) needs ``Authorization: Bearer TOKEN``.  ``planner="process"``
    plans each day in a process of its own, so the optimizer never holds the server's GIL (``serve``
    does that); ``"thread"`` plans in a worker thread of this process and starts at once.  With
    ``warmup``, every algorithm plans a tiny day before the server listens.
    """
    if planner not in ("thread", "process"):
        raise ValueError(f"planner must be 'thread' or 'process', got {planner!r}")
    service_box: dict[str, Service] = {}

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        service = Service(Path(store), planner)
        await service.start(warmup)
        service_box["service"] = service
        app.state.service = service
        try:
            yield
        finally:
            await service.stop()

    app = FastAPI(
        title="hyperdvrp dispatch service",
        summary="Run a real day: requests as they come, planning on the clock, durable, restartable.",
        version="1",
        lifespan=lifespan,
    )

    def svc() -> Service:
        return service_box["service"]

    def write_access(credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)]) -> None:
        if token is None:
            return
        given = credentials.credentials if credentials is not None else ""
        if not secrets.compare_digest(given.encode(), token.encode()):
            raise ServiceError(401, "this server needs 'Authorization: Bearer TOKEN' for every write")

    @app.exception_handler(ServiceError)
    async def _service_error(request: Request, exc: ServiceError) -> JSONResponse:
        headers = {"WWW-Authenticate": "Bearer"} if exc.status == 401 else None
        return JSONResponse({"detail": str(exc)}, status_code=exc.status, headers=headers)

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        return JSONResponse({"detail": _one_sentence(exc)}, status_code=422)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        detail = exc.detail if isinstance(exc.detail, str) else "the request cannot be served"
        return JSONResponse({"detail": detail}, status_code=exc.status_code, headers=exc.headers)

    writes = [Depends(write_access)]

    @app.post("/days", status_code=201, response_model=DayCreated, dependencies=writes, tags=["days"])
    async def create_day(body: DayCreate) -> dict[str, Any]:
        """Create a day: depot, fleet, settings, algorithm (or ``auto``), seed, clock, the requests known."""
        day, choice = await svc().create(body)
        admissions = [day.view.requests[r.id].admission() for r in body.requests]
        return {"id": day.id, "algorithm": day.spec["chosen"], "choice": choice, "admissions": admissions}

    @app.get("/days", response_model=list[DayStatus], tags=["days"])
    async def list_days() -> list[dict[str, Any]]:
        return [d.status() for d in svc().days.values()]

    @app.get("/days/{day_id}", response_model=DayStatus, tags=["days"])
    async def day_status(day_id: str) -> dict[str, Any]:
        return svc().day(day_id).status()

    @app.post("/days/{day_id}/requests", response_model=Admissions, dependencies=writes, tags=["requests"])
    async def post_requests(day_id: str, body: RequestIn | RequestBatch) -> dict[str, Any]:
        """One request or ``{"requests": [...]}``: each accepted for a slice or rejected with a reason."""
        day = svc().day(day_id)
        items = body.requests if isinstance(body, RequestBatch) else [body]
        return {"admissions": await day.post([request_from(r) for r in items])}

    @app.get("/days/{day_id}/requests", response_model=list[RequestState], tags=["requests"])
    async def list_requests(day_id: str) -> list[dict[str, Any]]:
        day = svc().day(day_id)
        return day.view.request_list(day.now())

    @app.post("/days/{day_id}/clock", response_model=DayStatus, dependencies=writes, tags=["days"])
    async def set_clock(day_id: str, body: ClockIn) -> dict[str, Any]:
        """Manual clock: plan every slice boundary before ``time``; from the end of the day, close it."""
        day = svc().day(day_id)
        await day.advance(body.time)
        return day.status()

    @app.get("/days/{day_id}/plan", response_model=PlanOut, tags=["plan"])
    async def plan(day_id: str) -> dict[str, Any]:
        return svc().day(day_id).plan()

    @app.get("/days/{day_id}/vehicles/{k}", response_model=VehiclePlan, tags=["plan"])
    async def vehicle(day_id: str, k: int) -> dict[str, Any]:
        """One driver's instructions: committed stops with times, the tentative rest, the position now."""
        day = svc().day(day_id)
        if not 0 <= k < day.view.n_vehicles():
            raise ServiceError(404, f"day {day_id} has no vehicle {k} (it has {day.view.n_vehicles()})")
        return day.view.vehicle(k, day.now())

    @app.get("/days/{day_id}/result", tags=["days"])
    async def result(day_id: str) -> dict[str, Any]:
        """The result, exactly the JSON of ``hyperdvrp solve --output``; 409 until the day is closed."""
        day = svc().day(day_id)
        if day.view.result is None:
            raise ServiceError(
                409, f"day {day_id} is not over: slice {day.view.planned} of {day.config.slices} is next"
            )
        return day.view.result

    @app.get("/days/{day_id}/events", tags=["days"], response_class=StreamingResponse)
    async def events(
        day_id: str, since: int = 0, last_event_id: str | None = Header(None, alias="Last-Event-ID")
    ) -> StreamingResponse:
        """Server-sent events: ``accepted``, ``rejected``, ``slice``, ``committed``, ``closed`` (data JSON).

        The stream starts with the day's history after event ``since`` (or
        ``Last-Event-ID`` when a browser reconnects) and ends after ``closed``.
        """
        day = svc().day(day_id)
        start = int(last_event_id) if last_event_id and last_event_id.isdigit() else max(0, since)

        async def stream() -> AsyncIterator[str]:
            async for ev in day.events(start):
                if ev is None:
                    yield ": keep-alive\n\n"
                else:
                    yield f"id: {ev.id}\nevent: {ev.name}\ndata: {json.dumps(ev.data)}\n\n"

        return StreamingResponse(
            stream(), media_type="text/event-stream", headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"}
        )

    mount_pages(app)

    app.add_middleware(_BodyLimit, limit=max_body)
    return app
