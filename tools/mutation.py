#!/usr/bin/env python
"""Mutation testing of the core, one module at a time, with mutmut (not in CI).

    python tools/mutation.py                       # every core module
    python tools/mutation.py selection features    # some of them
    python tools/mutation.py budget                # SimulationConfig and the budget check only
    python tools/mutation.py simulation --survivors

Each module runs in a scratch copy of the work tree (``--workdir``, default
``/tmp/hyperdvrp-mutation/<module>``) whose ``[tool.mutmut]`` (from
pyproject.toml) is narrowed to that module and to the tests that pin it, so a
run never touches the work tree and one module's mutants only run its own tests.
The copy is kept: a second run re-tests the mutants of functions whose source changed,
not the survivors of functions whose tests changed; ``--fresh`` starts over.

Prints, per module, the mutants killed (a test failed or timed out) out of
those checked, and with ``--survivors`` the name of every survivor
(``mutmut show NAME`` in the scratch copy prints its diff).  Runs under
``nice -n 19`` with one child by default: the machine is shared.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tomllib
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: module -> (files to mutate, mutant-name patterns or None for all, tests that pin it)
MODULES: dict[str, tuple[list[str], list[str] | None, list[str]]] = {
    # without the CLI test whose experiment spawns a worker: a spawned child re-imports the mutmut script
    # as its __main__ in the test's temporary directory, and mutmut cannot find its configuration there
    "instance": (["core/_instance.py"], None,
                 ["tests/core/test_instance.py", "-k", "not the_cli_never_takes_a_local_file_for_a_benchmark"]),
    # without the 42 greedy days of test_simulation: they cover every line and take minutes per mutant
    "simulation": (
        ["core/_simulation.py"],
        None,
        ["tests/core/test_rules.py", "tests/core/test_simulation.py", "tests/core/test_rejections.py",
         "tests/service/test_service_simulation.py", "-k", "not every_benchmark"],
    ),
    "budget": (
        ["core/_interface.py", "core/_simulation.py"],
        ["hyperdvrp.core._interface.xǁSimulationConfigǁ*", "hyperdvrp.core._simulation.x__check_plan__mutmut_*"],
        ["tests/core/test_rules.py", "tests/core/test_simulation.py"],
    ),
    "validate": (["core/_validate.py", "core/_schedule_checks.py"], None,
                 ["tests/core/test_validate.py", "tests/core/test_rules.py", "tests/core/test_rejections.py",
                  "tests/core/test_schedule_checks.py"]),
    "features": (["selection/_features.py"], None, ["tests/selection/test_features.py"]),
    # test_cli_hh reads the CSV tables; test_hyperheuristic is left out: its store fixtures make a
    # looping step_aic mutant take minutes to time out
    "selection": (
        ["selection/_stepwise.py", "selection/_summary.py", "selection/_model.py", "selection/_loo.py",
         "selection/_tables.py"],
        None,
        ["tests/selection/test_selection.py", "tests/cli/test_cli_hh.py"],
    ),
}

KILLED = {"killed", "timeout", "caught by type check"}
UNCOUNTED = {"skipped", "not checked", "check was interrupted by user"}


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} to TOML")


def _pyproject_for(module_files: list[str], tests: list[str], tree: Path) -> str:
    """The work tree's pyproject.toml with [tool.mutmut] narrowed to one module's files and its tests (those in ``tree``)."""
    text = (ROOT / "pyproject.toml").read_text()
    conf = dict(tomllib.loads(text)["tool"]["mutmut"])
    conf["only_mutate"] = [f"*/hyperdvrp/{f}" for f in module_files]
    # test files missing from ``tree`` (an older commit) are left out; options are kept
    conf["pytest_add_cli_args_test_selection"] = [t for t in tests if not t.startswith("tests/") or (tree / t).exists()]
    kept = re.sub(r"(?ms)^\[tool\.mutmut\].*?(?=^\[|\Z)", "", text)
    return kept.rstrip() + "\n\n[tool.mutmut]\n" + "".join(f"{k} = {_toml_value(v)}\n" for k, v in conf.items())


def _prepare(workdir: Path, module_files: list[str], tests: list[str], tree: Path) -> None:
    workdir.mkdir(parents=True, exist_ok=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis", ".pytest_cache")
    for name in ("src", "tests"):
        dst = workdir / name
        if dst.exists():
            shutil.rmtree(dst)
        shutil.copytree(tree / name, dst, ignore=ignore)
    (workdir / "pyproject.toml").write_text(_pyproject_for(module_files, tests, tree))


def _statuses(workdir: Path, mutmut: str, patterns: list[str] | None) -> dict[str, str]:
    out = subprocess.run([mutmut, "results", "--all", "true"], cwd=workdir, capture_output=True, text=True,
                         check=True).stdout
    found = {}
    for line in out.splitlines():
        name, sep, status = line.strip().rpartition(": ")
        if sep and name.startswith("hyperdvrp."):
            found[name] = status
    if patterns:
        import fnmatch

        found = {k: v for k, v in found.items() if any(fnmatch.fnmatchcase(k, p) for p in patterns)}
    return found


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("modules", nargs="*", help=f"of {', '.join(MODULES)} (default: all but budget)")
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/hyperdvrp-mutation"))
    ap.add_argument("--max-children", type=int, default=1)
    ap.add_argument("--tree", type=Path, default=ROOT,
                    help="take src/ and tests/ from this directory (e.g. an older commit's, for a score before)")
    ap.add_argument("--survivors", action="store_true", help="list every surviving mutant")
    ap.add_argument("--fresh", action="store_true", help="forget the scratch copy's earlier verdicts")
    ap.add_argument("--retest-survivors", action="store_true",
                    help="after new tests: re-test the last run's survivors, then what changed (a killed mutant "
                         "stays killed while its test stays)")
    ap.add_argument("--report-only", action="store_true", help="print the scores of the last run, run nothing")
    args = ap.parse_args(argv)
    unknown = sorted(set(args.modules) - set(MODULES))
    if unknown:
        ap.error(f"unknown module {', '.join(unknown)}; choose from {', '.join(MODULES)}")
    args.modules = args.modules or [m for m in MODULES if m != "budget"]
    mutmut = str(Path(sys.executable).with_name("mutmut"))
    rows = []
    for module in args.modules:
        module_files, patterns, tests = MODULES[module]
        workdir = args.workdir / module
        if not args.report_only:
            if args.fresh and (workdir / "mutants").exists():
                shutil.rmtree(workdir / "mutants")
            runs = [patterns or []]
            if args.retest_survivors and not args.fresh and (workdir / "mutants").exists():
                survivors = [k for k, v in _statuses(workdir, mutmut, patterns).items() if v not in KILLED]
                # named mutants are re-run whatever their verdict; the second run takes those whose
                # function changed (mutmut forgot their verdict) and nothing else
                runs = [survivors, patterns or []] if survivors else [patterns or []]
            _prepare(workdir, module_files, tests, args.tree)
            for names in runs:
                cmd = ["nice", "-n", "19", mutmut, "run", "--max-children", str(args.max_children), *names]
                print(f"== {module}: mutmut run ({len(names) or 'all'} names) in {workdir}", flush=True)
                subprocess.run(cmd, cwd=workdir, stdout=subprocess.DEVNULL, check=False)
        statuses = _statuses(workdir, mutmut, patterns)
        counts = Counter(statuses.values())
        checked = sum(n for s, n in counts.items() if s not in UNCOUNTED)
        killed = sum(counts[s] for s in KILLED)
        rows.append((module, killed, checked, counts))
        if args.survivors:
            for name, status in sorted(statuses.items()):
                if status not in KILLED | UNCOUNTED:
                    print(f"   {status:10} {name}")
    print(f"{'module':12} {'killed':>7} {'checked':>8} {'score':>7}  other")
    for module, killed, checked, counts in rows:
        other = ", ".join(f"{s} {n}" for s, n in sorted(counts.items()) if s not in KILLED)
        score = f"{100 * killed / checked:.1f}%" if checked else "-"
        print(f"{module:12} {killed:7d} {checked:8d} {score:>7}  {other}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
