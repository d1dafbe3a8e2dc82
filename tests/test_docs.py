"""What the docs say is what the code does: the format's example, the help texts' commands, Listing 1."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from helpers import run_cli
from hyperdvrp.cli import COMMANDS

ROOT = Path(__file__).resolve().parent.parent
FORMAT = (ROOT / "docs" / "format.md").read_text(encoding="utf-8")
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_the_format_docs_minimal_example_is_solved_and_validated(capsys, tmp_path):
    example = re.search(r"```\n(VRPTEST 1\.0\n.*?\nEOF\n)```", FORMAT, flags=re.S).group(1)
    vrp, out = tmp_path / "tiny.vrp", tmp_path / "tiny.json"
    vrp.write_text(example)
    rc, stdout, _ = run_cli(capsys, ["solve", str(vrp), "-o", str(out), "--no-progress"])
    assert rc == 0 and "instance        tiny (n=3)" in stdout
    rc, stdout, _ = run_cli(capsys, ["validate", str(vrp), str(out)])
    assert rc == 0 and "3 requests served" in stdout


def test_the_format_doc_states_every_section_the_reader_requires():
    from hyperdvrp.core._instance import _REQUIRED_HEADERS, _SECTIONS

    for name in (*_SECTIONS, *_REQUIRED_HEADERS):
        assert f"`{name}" in FORMAT, name
    assert "10,000 visits" in FORMAT and "HYPERDVRP_MAX_VISITS" in FORMAT


def _help(capsys, argv: list[str]) -> str:
    with pytest.raises(SystemExit):
        run_cli(capsys, [*argv, "--help"])
    return capsys.readouterr().out


SUBCOMMANDS = {
    "hh": ("model", "loo", "solve"),
    "experiment": ("run", "summary", "table3", "portfolio", "inday", "branch"),
    "instances": ("generate",),
}


def _all_help(capsys) -> str:
    texts = []
    for command in COMMANDS:
        texts.append(_help(capsys, [command]))
        for action in SUBCOMMANDS.get(command, ()):
            texts.append(_help(capsys, [command, action]))
    return re.sub(r"\s+", " ", "\n".join(texts))


def test_every_command_a_help_text_names_exists(capsys):
    named = re.findall(r"'hyperdvrp ([^']+)'", _all_help(capsys))
    assert named
    for text in named:
        words = text.split()
        assert words[0] in COMMANDS, text
        if words[0] in SUBCOMMANDS and len(words) > 1:  # 'hyperdvrp hh --features FILE' is no command
            assert words[1] in SUBCOMMANDS[words[0]], text


def test_the_readme_and_hh_model_help_agree_on_listing_1(capsys):
    help_text = re.sub(r"\s+", " ", _help(capsys, ["hh", "model"]))
    command = re.search(r"The paper's Listing 1 is the fit without tai150d: '(hyperdvrp [^']+)'", help_text).group(1)
    line = next(line for line in README.splitlines() if "Listing 1" in line)
    assert line.startswith(command + " ")
