"""The documentation site builds with warnings as errors, and its generated pages are current."""
from __future__ import annotations

import html
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("mkdocs", reason="the docs tools are in the 'docs' and 'test' extras")

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NO_MKDOCS_2_WARNING": "1", "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"),
                           "-d", str(out)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"mkdocs build --strict failed:\n{proc.stdout}\n{proc.stderr}"
    return out


def _text(page: Path) -> str:
    return html.unescape(re.sub(r"<[^>]+>", "", page.read_text()))


def test_docs_build_strict(site):
    assert (site / "index.html").is_file()
    assert (site / "guide" / "configuration" / "index.html").is_file()


def test_configuration_reference_is_generated_from_the_code(site):
    """Every row of ``reference_table()`` appears on the built configuration page."""
    from ridgedyn.config import reference_table

    page = _text(site / "guide" / "configuration" / "index.html")
    rows = reference_table().splitlines()[2:]
    assert len(rows) > 50
    for row in rows:
        key = row.split("|")[1].strip().strip("`")
        assert key in page, key
    assert "CONFIG-REFERENCE" not in page


def test_every_nav_page_exists_and_is_not_empty(site):
    import yaml

    cfg = yaml.load((ROOT / "mkdocs.yml").read_text(), Loader=yaml.BaseLoader)

    def pages(node):
        if isinstance(node, str):
            yield node
        elif isinstance(node, dict):
            for v in node.values():
                yield from pages(v)
        elif isinstance(node, list):
            for v in node:
                yield from pages(v)

    for page in pages(cfg["nav"]):
        src = ROOT / "docs" / page
        assert src.is_file(), page
        assert src.read_text().strip(), page


def test_documents_speak_only_of_the_software():
    """No page talks about how the work was organised."""
    banned = re.compile(r"\b(sessions?|helpers?|lent|the issue'?s?|issue \d+|earlier session|no GPU was)\b", re.I)
    hits = []
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]:
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if banned.search(line):
                hits.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not hits, "\n".join(hits)


def test_getting_started_example_is_the_readme_example():
    """One example in two places: tests/test_readme.py runs it, this keeps the copies equal."""
    def example(path: Path, section: str) -> str:
        text = path.read_text()
        start = text.index(f"\n## {section}\n")
        return re.search(r"```python\n(.*?)```", text[start:], flags=re.S).group(1)

    assert example(ROOT / "docs" / "getting-started.md", "The Python API") == example(ROOT / "README.md", "Python API")
