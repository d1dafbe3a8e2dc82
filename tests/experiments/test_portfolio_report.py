"""The report's measures on a hand-made portfolio: sums, means, single best, oracle, captured share, goal."""

import pytest

from hyperdvrp.experiments._arms import Arm
from hyperdvrp.experiments._corpus import parse_day
from hyperdvrp.experiments._portfolio import DayScores
from hyperdvrp.experiments._portfolio_report import (
    HELD_OUT_SINGLE_BEST,
    ORACLE,
    PortfolioReport,
    goal_met,
    render,
)

ARMS = (Arm("a", "greedy"), Arm("b", "greedy", {}, {"dispatch": "early"}))


def _report(choice):
    days = [
        DayScores(parse_day("c50"), {"a": (100.0, 102.0, 101.0), "b": (90.0, 90.2, 90.1)}, {"a": 1.0, "b": 1.0}),
        DayScores(parse_day("c75"), {"a": (1000.0,), "b": (1100.0,)}, {"a": 1.0, "b": 1.0}),
        DayScores(parse_day("f71"), {"a": (200.0,), "b": (210.0,)}, {"a": 1.0, "b": 1.0}),
    ]
    choices = {"sel": dict(zip(["c50", "c75", "f71"], choice, strict=True))}
    return PortfolioReport(ARMS, "a", days, {}, choices, 1000, "store")


def test_sums_means_oracle_and_captured_share():
    r = _report(["b", "a", "a"])  # every choice right
    assert r.sums() == {"a": 1301.0, "b": 1400.1}
    assert r.single_best() == "a" and r.oracle() == pytest.approx(90.1 + 1000 + 200)
    assert r.captured("sel") == pytest.approx(1.0)
    assert r.measure("a", "mean") == pytest.approx((101 / 90.1 + 1 + 1) / 3)
    assert r.measure(ORACLE, "mean") == 1.0
    assert r.vs_single_best(r.choices["sel"]) == pytest.approx(100 * (1290.1 - 1301) / 1301)
    assert r.accuracy("sel") == (3, 3)
    # right every day, but only 0.84% below the single best by the sum: the goal needs 1%
    assert goal_met(r, "sum") == [] and goal_met(r, "mean") == ["sel"]


def test_a_wrong_choice_on_a_long_day_costs_the_sum_more_than_the_mean():
    r = _report(["b", "b", "a"])
    assert r.captured("sel") == pytest.approx((1301 - 1390.1) / (1301 - 1290.1))
    assert 0 < r.captured("sel", "mean") < 0.5  # by the mean the choice still wins a little
    assert goal_met(r, "sum") == []


def test_significance_needs_two_runs_of_the_two_best_arms():
    r = _report(["b", "a", "a"])
    assert r.significant(r.days[0]) is True  # 101 +- 1 against 90.1 +- 0.1, three runs each
    assert r.significant(r.days[1]) is None
    assert r.accuracy("sel", only_significant=True) == (1, 1)


def test_render_states_the_budget_and_the_verdict():
    text = render(_report(["b", "a", "a"]))
    assert "1,000 fitness evaluations per day" in text
    assert "runs per day and arm: 1 (2 days), 3 (1 days)." in text
    assert "met by sel." in text and "met by no selector." in text
    assert "| sel |" in text and "oracle (every day's best arm)" in text
    assert "on the 1 days with two runs of a, its first two runs differ by 2.0%" in text  # 200 |100 - 102| / 202


def test_significance_of_deterministic_or_nearly_equal_runs_is_decided_without_a_warning():
    import warnings

    days = [
        DayScores(parse_day("c50"), {"a": (100.0, 100.0), "b": (90.0, 90.0)}, {"a": 1.0, "b": 1.0}),
        DayScores(parse_day("c75"), {"a": (90.0, 90.0), "b": (90.0, 90.0)}, {"a": 1.0, "b": 1.0}),
        DayScores(parse_day("f71"), {"a": (1e6, 1e6 + 1e-9), "b": (1e6, 1e6 + 2e-9)}, {"a": 1.0, "b": 1.0}),
    ]
    r = PortfolioReport(ARMS, "a", days, {}, {}, 1000, "store")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert [r.significant(d) for d in days] == [True, False, False]


def test_the_oracles_noise_is_measured_by_picking_on_one_run_and_scoring_on_the_other():
    from hyperdvrp.experiments._portfolio_report import _oracle_noise

    days = [
        DayScores(parse_day("c50"), {"a": (10.0, 12.0), "b": (11.0, 9.0)}, {"a": 1.0, "b": 1.0}),
        DayScores(parse_day("c75"), {"a": (20.0, 20.0), "b": (21.0, 23.0)}, {"a": 1.0, "b": 1.0}),
        DayScores(parse_day("f71"), {"a": (5.0,), "b": (1.0, 2.0)}, {"a": 1.0, "b": 1.0}),  # one run of a: left out
    ]
    r = PortfolioReport(ARMS, "a", days, {}, {}, 1000, "store")
    n, arms, single, same, cross, k, most = _oracle_noise(r)
    assert (n, arms, single, k, most) == (2, ["a", "b"], "a", 1, 2)  # a: 11 + 20 = 31, b: 10 + 22 = 32
    assert same == pytest.approx(100 * (31 - 30) / 31)  # the oracle on the mean of two runs: 10 + 20
    # picked on run 1: a, a -> scored on run 2: 12 + 20; picked on run 2: b, a -> scored on run 1: 11 + 20
    assert cross == pytest.approx(100 * (31 - 31.5) / 31)
    assert "is noise even a perfect choice" in render(r)
    assert "(both ways, averaged) is 1.61% above." in render(r)  # a loss is said as one


def test_with_four_runs_the_oracle_is_picked_on_the_mean_of_two_and_scored_on_the_other_two():
    from hyperdvrp.experiments._portfolio_report import _oracle_noise

    days = [
        DayScores(parse_day("c50"), {"a": (10.0, 12.0, 14.0, 12.0), "b": (9.0, 11.0, 15.0, 15.0)}, {"a": 1, "b": 1}),
        DayScores(parse_day("c75"), {"a": (20.0, 20.0, 20.0, 20.0), "b": (23.0, 23.0, 19.0, 19.0)}, {"a": 1, "b": 1}),
    ]
    r = PortfolioReport(ARMS, "a", days, {}, {}, 1000, "store")
    n, arms, single, same, cross, k, most = _oracle_noise(r)
    assert (n, single, k, most) == (2, "a", 2, 4)  # a: 12 + 20 = 32, b: 12.5 + 21 = 33.5
    assert same == pytest.approx(0.0)  # a is each day's best on the mean of four
    # on runs 1-2 b (10 < 11) and a (20 < 23): scored on runs 3-4, 15 + 20; on runs 3-4 a and b: 11 + 23
    assert cross == pytest.approx(100 * (32 - (35 + 34) / 2) / 32)
    assert "the mean of 2 runs" in render(r) and "on the 2 days with 4 runs of each of a, b" in render(r)
    assert "--instances c50,c75 --budget 1000 --runs 4 --store STORE" in render(r)


def test_render_says_how_many_runs_each_arm_has_when_the_arms_differ():
    days = [DayScores(parse_day(k), {"a": (10.0, 11.0, 12.0), "b": (9.0,)}, {"a": 1, "b": 1}) for k in ("c50", "c75")]
    text = render(PortfolioReport(ARMS, "a", days, {}, {}, 1000, "store"))
    assert "sources; runs per day: 3 (2 days) of a; 1 (2 days) of b." in text
    assert "--instances c50,c75 --budget 1000 --runs a=3,b=1 --store STORE" in text


def test_with_three_runs_the_noise_check_says_it_uses_the_first_two():
    from hyperdvrp.experiments._portfolio_report import _oracle_noise

    days = [
        DayScores(parse_day("c50"), {"a": (10.0, 12.0, 50.0), "b": (11.0, 9.0, 50.0)}, {"a": 1.0, "b": 1.0}),
        DayScores(parse_day("c75"), {"a": (20.0, 20.0), "b": (21.0, 23.0)}, {"a": 1.0, "b": 1.0}),
    ]
    r = PortfolioReport(ARMS, "a", days, {}, {}, 1000, "store")
    noise = _oracle_noise(r)
    assert (noise.k, noise.most) == (1, 3)
    # the third runs (50) are left out: the same figures as with the first two alone
    assert noise.same == pytest.approx(100 * (31 - 30) / 31) and noise.cross == pytest.approx(100 * (31 - 31.5) / 31)
    text = render(r)
    assert "on the 2 days with 2 runs or more of each of a, b" in text and "the mean of its first 2 runs" in text


def test_with_three_runs_the_oracle_is_bracketed_by_every_number_of_runs_it_picks_on():
    from hyperdvrp.experiments._portfolio_report import _room_by_runs

    days = [
        DayScores(parse_day("c50"), {"a": (10.0, 12.0, 14.0), "b": (11.0, 9.0, 16.0)}, {"a": 1.0, "b": 1.0}),
        DayScores(parse_day("c75"), {"a": (20.0, 20.0, 20.0), "b": (23.0, 17.0, 20.0)}, {"a": 1.0, "b": 1.0}),
    ]
    r = PortfolioReport(ARMS, "a", days, {}, {"sel": {"c50": "b", "c75": "a"}}, 1000, "store")
    room = _room_by_runs(r)
    assert (room.days, room.arms, room.single, room.runs) == (2, ["a", "b"], "a", 3)  # a and b: 32 each
    # j = 1: picked on run 1 (a, a), 2 (b, b), 3 (a, a tie to the first arm): 30, 26, 34 on those runs,
    # 33, 35, 31 on the other two; j = 2: on runs 1-2 (b, a), 1-3 (a, a), 2-3 (b, b): 30, 32, 31
    # on those, 36, 32, 34 on the third; j = 3: a ties b on both days, no gain
    assert room.same == pytest.approx([6.25, 3.125, 0.0])
    assert room.cross == pytest.approx([-3.125, -6.25])
    text = render(r)
    assert "on the 2 days with 3 runs of each of a, b" in text
    assert "| 1 | 6.25 | -3.12 |\n| 2 | 3.12 | -6.25 |\n| 3 | 0.00 | - |" in text
    assert "lies between the last figures, -6.25% and 0.00%." in text
    # G + c / j through (2, 3.125) and (3, 0): 3 * 0 - 2 * 3.125; through (1, -3.125) and (2, -6.25): -9.375
    assert "the first points to -6.25%, the second to -9.38%." in text
    assert "captures" not in text  # no upper figure to take a share of


def test_the_best_selector_is_said_as_a_share_of_the_bracketed_room():
    days = [
        DayScores(parse_day("c50"), {"a": (10.0, 10.0, 10.0), "b": (8.0, 9.0, 7.0)}, {"a": 1.0, "b": 1.0}),
        DayScores(parse_day("c75"), {"a": (20.0, 20.0, 20.0), "b": (23.0, 23.0, 23.0)}, {"a": 1.0, "b": 1.0}),
    ]
    r = PortfolioReport(ARMS, "a", days, {}, {"sel": {"c50": "b", "c75": "a"}}, 1000, "store")
    # b is the best of c50 on every run: same and cross are both 2 of 30 (6.67%), and sel takes it all
    said = (
        "captures 100% to 100% of that room, 100% of the extrapolated 6.67%; the goal's 1% is 15% to 15% of it, "
        "15% of the extrapolated."
    )
    assert said in render(r)


def test_the_largest_losses_are_listed_with_their_share_of_the_oracles_gain():
    r = _report(["b", "b", "a"])  # wrong on c75 only: 1100 against 1000
    assert [(d.day.key, loss) for d, loss in r.losses("sel")] == [("c75", pytest.approx(100.0))]
    text = render(r)
    room = 1301 - 1290.1
    assert f"| c75 | 75 | b | a | 100.0 | {100 * 100 / room:.1f} |" in text
    assert "This day carries 100% of its loss against the oracle" in text
    assert f"from {100 * (1301 - 1390.1) / room:.0f}% to 100%" in text


def test_no_loss_table_when_every_choice_is_right():
    assert "loses most" not in render(_report(["b", "a", "a"]))


def test_the_loss_table_is_of_a_model_not_of_the_held_out_single_best_baseline():
    r = _report(["b", "b", "a"])  # sel: captured far below 0
    r.choices[HELD_OUT_SINGLE_BEST] = {"c50": "a", "c75": "a", "f71": "a"}  # captured 0, yet no model
    assert r.captured(HELD_OUT_SINGLE_BEST) == 0.0 > r.captured("sel")
    assert "Where sel loses most" in render(r)


def test_the_gain_is_shown_by_size_against_the_single_best_arm():
    from hyperdvrp.experiments._portfolio_report import _by_size

    text = "\n".join(_by_size(_report(["b", "b", "a"])))  # wrong on c75 (1100 against a's 1000)
    # every day is below 100 requests: one column, the single best a's sum 1301 of 1301
    assert "| < 100 (3 days, 100% of the sum) |" in text and "150-249" not in text
    assert f"| sel | {100 * (90.1 + 1100 + 200 - 1301) / 1301:+.2f} |" in text
    assert f"| oracle (every day's best arm) | {100 * (1290.1 - 1301) / 1301:+.2f} |" in text


def test_reproduce_names_the_corpus_the_days_are_or_else_the_days():
    """A page of a part of a corpus (its days with runs of every arm) names those days, not the whole corpus."""
    from hyperdvrp.experiments._corpus import corpus
    from hyperdvrp.experiments._portfolio_report import _reproduce

    def line(days):
        scores = [DayScores(d, {"a": (1.0,), "b": (2.0,)}, {"a": 1.0, "b": 1.0}) for d in days]
        return _reproduce(PortfolioReport(ARMS, "a", scores, {}, {}, 1000, "s"))[3]

    city = corpus("city")
    assert line(city).endswith(" --corpus city --budget 1000 --store STORE")
    assert line(city[-2:]).endswith(f" --instances {city[-2].key},{city[-1].key} --budget 1000 --store STORE")
    text = line([parse_day("c50"), parse_day("day:gen:uniform:n=10:seed=1")])
    assert text.endswith(" --instances c50,day:gen:uniform:n=10:seed=1 --budget 1000 --store STORE")
