"""A headless system Chromium for the page tests, driven by Playwright.

No browser is downloaded: Playwright is pointed at the system's Chromium
(Debian's ``chromium``, or ``HYPERDVRP_CHROMIUM``).  Without one the tests skip
and say why -- except where ``HYPERDVRP_REQUIRE_BROWSER=1`` (CI), where a
missing browser is a failure, so a green CI run means the pages were tested.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def _chromium() -> str | None:
    given = os.environ.get("HYPERDVRP_CHROMIUM")
    if given:
        return given
    return next((path for path in map(shutil.which, CANDIDATES) if path), None)


def _unavailable(reason: str):
    if os.environ.get("HYPERDVRP_REQUIRE_BROWSER") == "1":
        pytest.fail(f"HYPERDVRP_REQUIRE_BROWSER=1 but {reason}", pytrace=False)
    pytest.skip(reason)


@pytest.fixture(scope="session")
def browser():
    try:
        from playwright.sync_api import Error, sync_playwright
    except ImportError:
        _unavailable("the browser tests need playwright (pip install -e '.[test]')")
    executable = _chromium()
    if executable is None:
        _unavailable(f"no Chromium found ({', '.join(CANDIDATES)} on PATH, or HYPERDVRP_CHROMIUM); "
                     "on Debian: apt-get install chromium")
    with sync_playwright() as pw:
        try:
            chromium = pw.chromium.launch(executable_path=executable, headless=True)
        except Error as exc:
            _unavailable(f"{executable} does not start headless: {str(exc).splitlines()[0]}")
        yield chromium
        chromium.close()


@pytest.fixture
def page(browser):
    """A fresh page that fails the test on any script error or console error."""
    context = browser.new_context(viewport={"width": 1200, "height": 800})
    pg = context.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda exc: errors.append(str(exc)))
    pg.on("console", lambda msg: errors.append(msg.text) if msg.type == "error" else None)
    yield pg
    context.close()
    assert not errors, f"the page reported errors: {errors}"


def distinct_colours(png: Path, box: dict | None = None) -> int:
    """How many colours an image has (within ``box``): a blank map has one, a drawn one many."""
    from PIL import Image

    with Image.open(png) as img:
        if box:
            img = img.crop((int(box["x"]), int(box["y"]), int(box["x"] + box["width"]), int(box["y"] + box["height"])))
        return len(img.convert("RGB").getcolors(maxcolors=1 << 24))


@pytest.fixture
def shoot(page, tmp_path):
    """``shoot(name)`` saves a screenshot of the page, checks its map is drawn, and returns its path.

    It goes where the run keeps its files: ``HYPERDVRP_SCREENSHOTS`` if set, else ``tmp_path``.
    """

    def take(name: str) -> Path:
        folder = Path(os.environ.get("HYPERDVRP_SCREENSHOTS") or tmp_path)
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / name
        page.screenshot(path=str(path))
        assert path.read_bytes()[:4] == b"\x89PNG"
        colours = distinct_colours(path, page.locator("#map").bounding_box())
        assert colours > 20, f"the map in {path} looks blank: {colours} colours"
        return path

    return take
