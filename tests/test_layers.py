"""The package's layers (pyproject.toml, [tool.importlinter]): an upward import fails this test."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_import_linter_contracts_are_kept(monkeypatch):
    from importlinter.cli import lint_imports

    monkeypatch.chdir(ROOT)
    assert lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True) == 0


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


@pytest.mark.parametrize("layer", ["errors.py", "interrupts.py"])
def test_leaf_modules_import_nothing_of_the_package(layer):
    assert not {m for m in _imports(ROOT / "ridgedyn" / layer) if m.split(".")[0] in ("ridgedyn", "quasistatic")}


def test_no_library_module_imports_the_cli():
    offenders = []
    for p in (ROOT / "ridgedyn").rglob("*.py"):
        if "cli" in p.relative_to(ROOT / "ridgedyn").parts or p.name == "__main__.py":
            continue
        if any(m == "ridgedyn.cli" or m.startswith("ridgedyn.cli.") for m in _imports(p)):
            offenders.append(str(p.relative_to(ROOT)))
    for p in (ROOT / "quasistatic").rglob("*.py"):
        if any(m.startswith("ridgedyn.cli") or m.startswith("ridgedyn.apps") for m in _imports(p)):
            offenders.append(str(p.relative_to(ROOT)))
    assert offenders == []
