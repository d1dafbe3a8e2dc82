"""The live pages of ``hyperdvrp serve``: the list of days at ``/`` and one day at ``/days/{id}/view``.

The service's app factory calls :func:`mount` when this module exists.  The
pages are static: their script reads the service's JSON API and its
server-sent events, so they hold no state of their own and need no
network beyond the server.
"""

from __future__ import annotations

from fastapi import FastAPI
from fastapi.responses import HTMLResponse

from .page import day_page, fill, static_text

__all__ = ["mount", "day_view_html", "days_html"]


def days_html() -> str:
    """The list of days, refreshed from ``GET /days``."""
    return fill(static_text("days.html"), {"style": static_text("day.css"), "script": static_text("days.js")})


def day_view_html(day_id: str) -> str:
    """The live view of day ``day_id``; its script finds the day in ``data-day``."""
    return day_page(
        f"day {day_id}",
        "live.js",
        distance="distance committed",
        body={"data-day": day_id},
        nav='<a href="/">all days</a>',
    )


def mount(app: FastAPI) -> None:
    """Add the pages to the service's ``app`` (left out of the API docs: they are not API)."""

    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    async def days_page() -> HTMLResponse:
        return HTMLResponse(days_html())

    @app.get("/days/{day_id}/view", response_class=HTMLResponse, include_in_schema=False)
    async def day_view(day_id: str) -> HTMLResponse:
        return HTMLResponse(day_view_html(day_id))
