"""The README's Python snippets run as written, each pasted into a file of its own and run."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import hyperdvrp

README = Path(__file__).resolve().parent.parent / "README.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```", README.read_text(encoding="utf-8"), flags=re.S | re.M)


def test_the_readme_has_python_snippets():
    assert len(BLOCKS) >= 3


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_a_readme_snippet_runs_as_a_script(tmp_path, index):
    script = tmp_path / f"snippet{index}.py"
    script.write_text(BLOCKS[index], encoding="utf-8")
    env = dict(os.environ, MPLBACKEND="Agg", NUMBA_NUM_THREADS="1")
    package_root = str(Path(hyperdvrp.__file__).resolve().parent.parent)  # this checkout, not another install
    env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, f"README snippet {index} failed:\n{BLOCKS[index]}\n{proc.stderr[-3000:]}"
    assert "Traceback" not in proc.stderr
