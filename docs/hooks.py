"""mkdocs hooks: generated content of the documentation.

- ``<!-- CONFIG-REFERENCE -->`` in a page is replaced at build time by
  :func:`ridgedyn.config.reference_table`, the table of every configuration key with its default,
  unit, allowed range and meaning, so the configuration reference can never drift from the code.
- Every page joins the navigation, even one the nav of ``mkdocs.yml`` does not list yet: pages that
  scripts write (``benchmarks/*.py --write-docs`` -> ``docs/performance/<name>.md``) and pages added
  to a folder are appended to their section (:data:`AUTO_NAV`, by folder or file-name prefix),
  titled by their first heading; any other page goes before the references.
- ``<!-- API-REST pkg ... -->`` at the end of an API page becomes a ``::: module`` block for every
  module under those packages that the page does not already document, so a module added to a
  layer appears in the API reference without editing the page.
- ``<!-- MODULE-TABLE -->`` becomes a table of every public module of ``ridgedyn`` and
  ``quasistatic`` with the first line of its docstring (read with :mod:`ast`, nothing is imported).
- ``<!-- INCLUDE generated/NAME.md -->`` inserts a file that a command wrote (kept under
  ``docs/generated/``, e.g. ``ridgedyn reproduce thesis``'s ``thesis_comparison.md``): its title
  dropped, its headings one level down, and ``|`` inside table cells (absolute values) escaped.
- The docstrings use Sphinx cross-reference roles (``:func:`psd```, ``:class:`~x.Y```), which
  mkdocstrings renders as plain text; they are turned into inline code (``~`` keeps the last
  dotted component, as Sphinx does).

The repository root is put first on ``sys.path`` so the build documents this checkout.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MARKER = "<!-- CONFIG-REFERENCE -->"
#: Path prefix (relative to docs/) -> navigation section that an unlisted page joins.
AUTO_NAV = {"performance/": "Performance", "verification": "Verification", "theory/": "Theory and methods",
            "guide/": "User guide", "api/": "API reference"}
_ROLE = re.compile(r":(?:class|func|meth|mod|data|attr|exc|obj|const):<code>(~?)([^<]+)</code>")


def _listed(node) -> set[str]:
    if isinstance(node, str):
        return {node}
    if isinstance(node, dict):
        return set().union(*(_listed(v) for v in node.values())) if node else set()
    if isinstance(node, list):
        return set().union(*(_listed(v) for v in node)) if node else set()
    return set()


def _title(path: Path) -> str:
    for line in path.read_text().splitlines():
        if line.startswith("# "):
            return line[2:].strip()
    return path.stem.replace("_", " ")


def on_config(config):
    docs = Path(config["docs_dir"])
    nav = config["nav"] or []
    listed = _listed(nav)
    sections = {title: children for entry in nav if isinstance(entry, dict)
                for title, children in entry.items() if isinstance(children, list)}
    for page in sorted(docs.rglob("*.md")):
        rel = page.relative_to(docs).as_posix()
        if rel in listed or rel.startswith("generated/"):  # generated/: included into pages, not pages
            continue
        target = next((sections.get(sec) for pre, sec in AUTO_NAV.items() if rel.startswith(pre)), None)
        if target is None:
            at = next((i for i, e in enumerate(nav) if isinstance(e, dict) and "References" in e), len(nav))
            nav.insert(at, {_title(page): rel})
        else:
            target.append({_title(page): rel})
        listed.add(rel)
    config["nav"] = nav
    return config


_API_REST = re.compile(r"<!-- API-REST ([\w. ]+) -->")


def _modules(package: str) -> list[str]:
    """Every public module under ``package`` (dotted names; the package itself first)."""
    base = ROOT.joinpath(*package.split("."))
    if base.with_suffix(".py").is_file():
        return [package]
    out = []
    for path in sorted(base.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(x.startswith("_") for x in parts):
            continue
        out.append(".".join(parts))
    return out


def _api_rest(markdown: str) -> str:
    def repl(m: re.Match) -> str:
        done = set(re.findall(r"^::: ([\w.]+)", markdown, flags=re.M))
        new = [mod for pkg in m.group(1).split() for mod in _modules(pkg) if mod not in done]
        return "\n".join(f"::: {mod}\n" for mod in new)

    return _API_REST.sub(repl, markdown)


def _module_table() -> str:
    import ast

    order = ["ridgedyn", "ridgedyn._version", "ridgedyn.errors", "ridgedyn.interrupts", "ridgedyn.files",
             "ridgedyn.config", "ridgedyn.fem", "ridgedyn.physics", "quasistatic", "ridgedyn.solvers",
             "ridgedyn.results", "ridgedyn.analysis", "ridgedyn.apps", "ridgedyn.cli"]

    def layer(mod: str) -> tuple[int, str]:
        hits = [i for i, o in enumerate(order) if mod == o or mod.startswith(o + ".")]
        return (max(hits) if hits else len(order), mod)

    rows = ["| module | what it holds |", "|---|---|"]
    for mod in sorted(_modules("ridgedyn") + _modules("quasistatic"), key=layer):
        path = ROOT.joinpath(*mod.split("."))
        path = path / "__init__.py" if path.is_dir() else path.with_suffix(".py")
        doc = ast.get_docstring(ast.parse(path.read_text())) or ""
        first = " ".join(doc.strip().split("\n\n")[0].split()).replace("|", "\\|")
        rows.append(f"| `{mod}` | {first} |")
    return "\n".join(rows)


_INCLUDE = re.compile(r"<!-- INCLUDE (generated/[\w.-]+\.md) -->")


def _escape_cell_pipes(line: str) -> str:
    """In a table row, escape every ``|`` that is not a cell separator (one with a space on both sides)."""
    if not line.startswith("| "):
        return line
    out = []
    for i, ch in enumerate(line):
        sep = i in (0, len(line) - 1) or (line[i - 1] == " " and line[i + 1] == " ")
        out.append("\\|" if ch == "|" and not sep else ch)
    return "".join(out)


def _include(m: re.Match) -> str:
    lines = (ROOT / "docs" / m.group(1)).read_text().splitlines()
    if lines and lines[0].startswith("# "):
        lines = lines[1:]
    lines = ["#" + ln if ln.startswith("#") else _escape_cell_pipes(ln) for ln in lines]
    return "\n".join(lines).strip() + "\n"


def on_page_markdown(markdown: str, page, config, files) -> str:
    markdown = _INCLUDE.sub(_include, _api_rest(markdown))
    if "<!-- MODULE-TABLE -->" in markdown:
        markdown = markdown.replace("<!-- MODULE-TABLE -->", _module_table())
    if MARKER not in markdown:
        return markdown
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from ridgedyn.config import reference_table

    return markdown.replace(MARKER, reference_table())


def _role(m: re.Match) -> str:
    name = m.group(2).split(".")[-1] if m.group(1) else m.group(2)
    return f"<code>{name}</code>"


def on_page_content(html: str, page, config, files) -> str:
    return _ROLE.sub(_role, html)
