"""The architecture as a test: each subpackage imports only from the layers below it."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import hyperdvrp

PACKAGE = Path(hyperdvrp.__file__).parent

#: bottom up; a module may import from its own layer and the ones before it
LAYERS = ("core", "algorithms", "selection", "plotting", "experiments", "web", "service", "cli")


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else None


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _type_checking_only(tree: ast.Module) -> set[int]:
    """Lines under ``if TYPE_CHECKING:``: annotations, no import at run time."""
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", getattr(node.test, "attr", None)) == "TYPE_CHECKING":
            for child in node.body:
                lines.update(range(child.lineno, (child.end_lineno or child.lineno) + 1))
    return lines


def _imports(path: Path) -> list[tuple[int, str, list[str]]]:
    """``(line, imported module, names)`` of every hyperdvrp import in ``path``, relative ones resolved."""
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = _type_checking_only(tree)
    out = []
    for node in ast.walk(tree):
        if node.lineno in skip if hasattr(node, "lineno") else False:
            continue
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name, []) for a in node.names if a.name.split(".")[0] == "hyperdvrp"]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] == "hyperdvrp":
                out.append((node.lineno, target, [a.name for a in node.names]))
    return out


MODULES = sorted(p for p in PACKAGE.rglob("*.py") if _layer(_module_name(p)))


def test_every_subpackage_is_a_layer():
    subpackages = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert subpackages <= set(LAYERS)


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_only_from_lower_layers(path):
    own = LAYERS.index(_layer(_module_name(path)))
    wrong = []
    for line, target, names in _imports(path):
        layer = _layer(target)
        if layer is None:  # the top-level package: only its version, defined there once
            if target == "hyperdvrp" and names == ["__version__"]:
                continue
            wrong.append(f"line {line}: {target} {names}")
        elif LAYERS.index(layer) > own:
            wrong.append(f"line {line}: {target} ({layer} is above {LAYERS[own]})")
    assert not wrong, "\n".join(wrong)
