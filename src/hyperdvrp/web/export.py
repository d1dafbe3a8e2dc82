"""One self-contained HTML file that replays a finished run: ``solve --html`` and ``show --html``."""

from __future__ import annotations

from pathlib import Path

from ..core import HyperdvrpError, Instance, load_instance
from .page import day_page, json_script
from .timeline import day_timeline

__all__ = ["day_html", "write_day_html"]

_CONTROLS = """<footer class="controls">
<button id="play" type="button">▶ play</button>
<input id="time" type="range" min="0" max="1" step="any" value="0" aria-label="time of day">
<label>day in <select id="speed"><option value="10">10 s</option><option value="30" selected>30 s</option>
<option value="90">90 s</option></select></label>
</footer>"""


def day_html(result: dict, instance: Instance | None = None) -> str:
    """The replay page of ``result`` (``Result.to_dict()``); ``instance`` defaults to the one it names."""
    inst = instance if instance is not None else load_instance(result["instance"])
    timeline = day_timeline(result, inst)
    title = f"{inst.name} · {result['algorithm']} · {timeline['total_distance']:.2f}"
    return day_page(
        title,
        "replay.js",
        distance="distance driven",
        note=" A finished run keeps no tentative plans: the replay shows what was committed.",
        controls=_CONTROLS,
        data=json_script("day-data", timeline),
    )


def write_day_html(path: str | Path, result: dict, instance: Instance | None = None) -> None:
    """Write :func:`day_html` to ``path``."""
    try:
        Path(path).write_text(day_html(result, instance), encoding="utf-8")
    except OSError as exc:
        raise HyperdvrpError(f"{path}: cannot write ({exc.strerror})") from None
