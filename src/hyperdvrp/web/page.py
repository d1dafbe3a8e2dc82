"""Fill the page template with the shared style and script, so every page is one offline file."""

from __future__ import annotations

import html
import json
from importlib import resources

__all__ = ["static_text", "fill", "json_script", "day_page"]


def static_text(name: str) -> str:
    """A file of ``static/``, read from the installed package."""
    return (resources.files(__package__) / "static" / name).read_text(encoding="utf-8")


def fill(template: str, slots: dict[str, str]) -> str:
    # plain replacement: CSS and JS are full of braces a format string would trip on
    for key, value in slots.items():
        template = template.replace("{{" + key + "}}", value)
    return template


def json_script(element_id: str, data: object) -> str:
    """``data`` as an inert JSON script element; ``</`` is escaped so no value can close it."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return f'<script type="application/json" id="{element_id}">{text}</script>'


def day_page(
    title: str,
    script: str,
    *,
    distance: str,
    body: dict[str, str] | None = None,
    nav: str = "",
    note: str = "",
    controls: str = "",
    data: str = "",
) -> str:
    """The day view with the page's own ``script`` (a ``static/`` file name) after the shared one.

    ``body`` becomes attributes of ``<body>`` (the live page passes the day's id that way);
    ``nav``, ``controls`` and ``data`` are trusted HTML made by the callers.
    """
    attrs = "".join(f' {k}="{html.escape(v)}"' for k, v in (body or {}).items())
    return fill(
        static_text("day.html"),
        {
            "title": html.escape(title),
            "style": static_text("day.css"),
            "body": attrs,
            "nav": nav,
            "distance": html.escape(distance),
            "note": html.escape(note),
            "controls": controls,
            "data": data,
            "script": static_text("day.js") + "\n" + static_text(script),
        },
    )
