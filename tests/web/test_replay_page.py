"""The replay page of a finished run, in a real headless Chromium."""

import dataclasses
import json
import re

import pytest

from hyperdvrp.algorithms import solve
from hyperdvrp.cli import main
from hyperdvrp.core import load_instance
from hyperdvrp.web.export import write_day_html


@pytest.fixture(scope="module")
def c50_run(tmp_path_factory):
    """``hyperdvrp solve c50 --output --html``: the result and its page."""
    folder = tmp_path_factory.mktemp("c50")
    out, html = folder / "c50.json", folder / "c50.html"
    assert main(["solve", "c50", "-a", "greedy", "--advance", "0.04", "--output", str(out), "--html", str(html),
                 "--no-progress"]) == 0
    return json.loads(out.read_text()), html


def set_clock(page, t: float) -> None:
    """Move the slider as a user would: set it and fire its input event."""
    page.eval_on_selector("#time", "(s, t) => { s.value = t; s.dispatchEvent(new Event('input')); }", t)


def states(page) -> dict[int, str]:
    return {int(k): v for k, v in page.eval_on_selector_all(
        "[data-request]", "els => els.map(e => [e.dataset.request, e.dataset.state])")}


def test_the_end_of_the_day_shows_every_request_served(page, shoot, c50_run):
    result, html = c50_run
    page.goto(html.as_uri())
    T = float(page.get_attribute("#time", "max"))
    set_clock(page, T)
    assert float(page.get_attribute("[data-clock]", "data-clock")) == T
    assert states(page) == {r: "served" for r in range(1, 51)}
    assert page.locator("[data-vehicle]").count() == len(result["routes"])
    assert page.locator("#distance").inner_text() == f"{result['total_distance']:.2f}"
    shoot("replay_end.png")


def test_the_morning_shows_only_what_is_known(page, c50_run):
    result, html = c50_run
    page.goto(html.as_uri())
    set_clock(page, 0)
    known = {r: s for r, s in states(page).items()}
    assert known and set(known.values()) <= {"known", "pending", "committed"}
    assert len(known) < 50


def test_mid_day_states_follow_the_schedule(page, shoot, c50_run):
    result, html = c50_run
    page.goto(html.as_uri())
    t = 0.45 * float(page.get_attribute("#time", "max"))
    set_clock(page, t)
    shown = states(page)
    served = {s["request"] for r in result["routes"] for s in r["stops"] if s["arrival"] <= t}
    assert {r for r, s in shown.items() if s == "served"} == served
    assert {"pending", "committed", "served"} <= set(shown.values())
    started = [k for k, r in enumerate(result["routes"]) if r["depart"] <= t]
    assert page.locator("[data-vehicle]").count() >= len(started)
    shoot("replay_mid.png")


def test_vehicles_drive_along_their_legs(page, c50_run):
    """Halfway between leaving stop a and reaching stop b, each vehicle is halfway between them."""
    result, html = c50_run
    page.goto(html.as_uri())
    xy = load_instance("c50").coords
    legs = [(k, route) for k, route in enumerate(result["routes"]) if len(route["stops"]) >= 2]
    assert legs
    for k, route in legs:
        a, b = (xy[s["request"]] for s in route["stops"][:2])
        arrival = route["stops"][1]["arrival"]
        set_clock(page, arrival - float(((b - a) ** 2).sum() ** 0.5) / 2)
        shown = page.get_attribute(f'[data-truck="{k}"]', "transform")
        x, y = map(float, re.fullmatch(r"translate\((.*),(.*)\)", shown).groups())
        assert (x, -y) == pytest.approx(tuple((a + b) / 2), abs=1e-6)


def test_hovering_shows_the_data(page, c50_run):
    result, html = c50_run
    page.goto(html.as_uri())
    set_clock(page, float(page.get_attribute("#time", "max")))
    page.hover('[data-request="7"]')
    tip = page.locator("#tip")
    assert tip.is_visible() and tip.inner_text().startswith("request 7 · served")
    vehicle = next(k for k, r in enumerate(result["routes"]) if any(s["request"] == 7 for s in r["stops"]))
    assert f"vehicle {vehicle}, arrives" in tip.inner_text()
    set_clock(page, 0.45 * float(page.get_attribute("#time", "max")))
    on_top = page.evaluate("""() => [...document.querySelectorAll('[data-truck]')].find(e => {
        const b = e.getBoundingClientRect();
        return document.elementFromPoint(b.x + b.width / 2, b.y + b.height / 2) === e; }).dataset.truck""")
    page.hover(f'[data-truck="{on_top}"]')
    assert tip.inner_text().startswith(f"vehicle {on_top}\nat (")
    assert "committed (" in tip.inner_text()


def test_play_moves_the_clock(page, c50_run):
    _, html = c50_run
    page.goto(html.as_uri())
    page.select_option("#speed", "10")
    page.click("#play")
    page.wait_for_function("Number(document.querySelector('[data-clock]').dataset.clock) > 5")
    page.click("#play")
    stopped = page.get_attribute("[data-clock]", "data-clock")
    page.wait_for_timeout(300)
    assert page.get_attribute("[data-clock]", "data-clock") == stopped


def test_a_rejected_request_is_shown_rejected(page, tmp_path):
    inst = load_instance("c50")
    demand = inst.demand.copy()
    demand[7] = inst.capacity + 1
    heavy = dataclasses.replace(inst, demand=demand)
    html = tmp_path / "heavy.html"
    write_day_html(html, solve(heavy, "greedy").to_dict(), heavy)
    page.goto(html.as_uri())
    set_clock(page, heavy.day_length)
    shown = states(page)
    assert shown.pop(7) == "rejected" and set(shown.values()) == {"served"}
