"""Arms: the TOML file and the command-line form, what they mean, and how they fail."""

import pytest

from helpers import one_line_error, run_cli
from hyperdvrp.experiments._arms import DEFAULT_ARMS, Arm, ArmsError, arms_from, parse_arm, read_arms
from hyperdvrp.experiments._corpus import parse_day
from hyperdvrp.experiments._portfolio import plan_portfolio
from hyperdvrp.experiments._runner import plan_grid

GOOD = """
[arms.2mpso]
algorithm = "2mpso"

[arms.early]
algorithm = "2mpso"
dispatch = "early"
advance = 0.1
particles = 30

[arms.hgs]
algorithm = "hgs"
iterations = 40
budget = 5e4
"""


def test_file_gives_settings_and_parameters_apart(tmp_path):
    path = tmp_path / "arms.toml"
    path.write_text(GOOD)
    arms = read_arms(path)
    assert [a.name for a in arms] == ["2mpso", "early", "hgs"]
    early = arms[1]
    assert early.settings == {"dispatch": "early", "advance": 0.1}
    assert early.params == {"particles": 30}
    cfg = early.config(budget=1000)
    assert (cfg.dispatch, cfg.advance, cfg.budget, cfg.slices) == ("early", 0.1, 1000, 40)
    assert early.full_params()["particles"] == 30
    hgs = arms[2]
    assert hgs.settings == {"budget": 50000} and isinstance(hgs.settings["budget"], int)
    assert hgs.config(budget=1000).budget == 50000  # the arm's own budget wins over the command's


def test_command_line_form_equals_the_file(tmp_path):
    path = tmp_path / "arms.toml"
    path.write_text(GOOD)
    from_file = read_arms(path)[1]
    from_cli = parse_arm("early=2mpso:dispatch=early,advance=0.1,particles=30")
    assert from_cli == from_file


def test_default_portfolio_is_the_papers_grid():
    """The pair at published settings plans exactly the runs (and keys) of the paper's experiment grid."""
    assert arms_from() == DEFAULT_ARMS
    days = [parse_day(b) for b in ("c50", "f71")]
    mine = plan_portfolio(days, DEFAULT_ARMS, None)
    grid = plan_grid(["c50", "f71"])
    assert sorted(s.key for s in mine) == sorted(s.key for s in grid)
    assert len(mine) == 2 * (20 + 30)


def test_a_day_cutoff_replaces_the_arms_but_not_the_rest():
    arm = Arm("a", "2mpso", {}, {"cutoff": 0.6, "advance": 0.2})
    variant = parse_day("day:variant:c50:seed=1:cutoff=0.8:capacity=1")
    (spec,) = plan_portfolio([variant], [arm], 1)
    assert spec.config.cutoff == 0.8 and spec.config.advance == 0.2
    (spec,) = plan_portfolio([parse_day("c50")], [arm], 1)
    assert spec.config.cutoff == 0.6


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ('[arms.x]\nalgorithm = "3mpso"\n', "arm 'x': field 'algorithm': unknown algorithm '3mpso'"),
        ("[arms.x]\nparticles = 3\n", "arm 'x': field 'algorithm' is missing"),
        ('[arms.x]\nalgorithm = "2mpso"\nparticle = 3\n', "field 'particle' is neither a simulation setting"),
        ('[arms.x]\nalgorithm = "2mpso"\nparticles = 0\n', "arm 'x': particles must be"),
        ('[arms.x]\nalgorithm = "2mpso"\ncutoff = 1.5\n', "arm 'x': cutoff must be in [0, 1)"),
        ('[arms.x]\nalgorithm = "2mpso"\ndispatch = "soon"\n', "arm 'x': dispatch must be 'early' or 'late'"),
        ('[arm.x]\nalgorithm = "2mpso"\n', "unknown top-level field 'arm'"),
        ("[arms]\n", "no arms defined"),
        ("[arms.x\n", "not valid TOML"),
        ('[arms."a b"]\nalgorithm = "2mpso"\n', "an arm's name is letters"),
    ],
)
def test_bad_file_is_one_sentence_naming_file_and_field(tmp_path, text, needle):
    path = tmp_path / "arms.toml"
    path.write_text(text)
    with pytest.raises(ArmsError) as exc:
        read_arms(path)
    message = str(exc.value)
    assert message.startswith(str(path)) or message.startswith("arms.toml") or "arms.toml" in message
    assert needle in message
    assert "\n" not in message


@pytest.mark.parametrize(
    ("item", "needle"),
    [
        ("x", "expected NAME=ALGORITHM"),
        ("x=nope", "unknown algorithm 'nope'"),
        ("x=2mpso:particles", "expected KEY=VALUE"),
        ("x=2mpso:particles=many", "expected integer"),
        ("x=2mpso:budget=1.5", "budget must be a whole number"),
        ("x=2mpso:swarm=3", "2mpso has no parameter 'swarm'"),
    ],
)
def test_bad_command_line_arm(item, needle):
    with pytest.raises(ArmsError) as exc:
        parse_arm(item)
    assert needle in str(exc.value)


def test_arm_defined_twice(tmp_path):
    path = tmp_path / "arms.toml"
    path.write_text('[arms.x]\nalgorithm = "2mpso"\n')
    with pytest.raises(ArmsError, match="arm 'x' is defined twice"):
        arms_from(path, ["x=memso"])


def test_cli_bad_arms_file_exits_2(tmp_path, capsys):
    path = tmp_path / "arms.toml"
    path.write_text('[arms.x]\nalgorithm = "2mpso"\nparticle = 3\n')
    rc, _, err = run_cli(capsys, ["experiment", "run", "--arms", str(path), "--store", str(tmp_path / "s.sqlite")])
    line = one_line_error(rc, err)
    assert "arms.toml" in line and "'particle'" in line
    assert not (tmp_path / "s.sqlite").exists()


def test_cli_runs_a_portfolio_and_resumes(tmp_path, capsys):
    store = str(tmp_path / "s.sqlite")
    argv = [
        "experiment",
        "run",
        "--arm",
        "g=greedy",
        "--arm",
        "ge=greedy:dispatch=early",
        "--instances",
        "c50,day:gen:uniform:n=30:seed=1",
        "--runs",
        "1",
        "--store",
        store,
        "--no-progress",
    ]
    rc, out, _ = run_cli(capsys, argv)
    assert rc == 0 and "4 runs stored, 0 already in the store" in out
    rc, out, _ = run_cli(capsys, argv)
    assert rc == 0 and "0 runs stored, 4 already in the store" in out


def test_cli_below_runs_a_portfolio_on_its_smaller_days_only(tmp_path, capsys):
    from hyperdvrp.experiments import ResultsStore

    store = tmp_path / "s.sqlite"
    argv = ["experiment", "run", "--arm", "g=greedy", "--instances", "c50,c75,day:gen:uniform:n=30:seed=1",
            "--runs", "1", "--store", str(store), "--no-progress"]
    rc, out, _ = run_cli(capsys, [*argv, "--below", "75"])
    assert rc == 0 and "2 runs stored, 0 already in the store" in out
    with ResultsStore(store) as db:
        assert sorted(r.key.instance for r in db.runs()) == ["c50", "day:gen:uniform:n=30:seed=1"]
    rc, out, _ = run_cli(capsys, argv)  # without it, the day of 75 requests too
    assert rc == 0 and "1 runs stored, 2 already in the store" in out


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--arm", "g=greedy", "--below", "30"], "--below 30: no day to run has fewer than 30 requests"),
        (["--algorithms", "greedy", "--below", "60"], "--below chooses a portfolio's days"),
        (["--arm", "g=greedy", "--below", "0"], "must be at least 1"),
    ],
)
def test_cli_below_errors_are_one_line(tmp_path, capsys, extra, needle):
    store = tmp_path / "s.sqlite"
    argv = ["experiment", "run", "--instances", "c50,day:gen:uniform:n=30:seed=1", "--store", str(store), *extra]
    rc, _, err = run_cli(capsys, argv)
    assert needle in one_line_error(rc, err)
    assert not store.exists()


@pytest.mark.parametrize(
    "name",
    [
        "portfolio.toml",
        "portfolio_1e6.toml",
        "portfolio_city.toml",
        "portfolio_city_observed.toml",
        "portfolio_city_hgs.toml",
        "portfolio_city_memso8.toml",
        "portfolio_city_race.toml",
        "portfolio_large_days.toml",
    ],
)
def test_the_shipped_portfolios_parse_and_leave_the_budget_to_the_command(name):
    from pathlib import Path

    arms = read_arms(Path(__file__).parents[2] / "benchmarks" / name)
    assert {"2mpso", "memso", "hgs", "greedy"} <= {a.algorithm for a in arms}
    assert all("budget" not in a.settings for a in arms)  # the PSOs take --budget (10^6 without it)
    hgs = next(a for a in arms if a.algorithm == "hgs" and "anticipation" not in a.params)
    # hgs gets 2MPSO's wall time as a count of iterations: per_sqrt at 20,000, a fixed 500 a slice at 10^6,
    # and 750 a slice for 2mpso-city's
    expected = {"portfolio.toml": {"iterations": 1000, "per_sqrt": 3}, "portfolio_city_hgs.toml": {"iterations": 750}}
    assert hgs.params == expected.get(name, {"iterations": 500})
