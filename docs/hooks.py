"""mkdocs hooks: generated content of the documentation.

- ``<!-- CONFIG-REFERENCE -->`` in a page is replaced at build time by
  :func:`ridgedyn.config.reference_table`, the table of every configuration key with its default,
  unit, allowed range and meaning, so the configuration reference can never drift from the code.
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
_ROLE = re.compile(r":(?:class|func|meth|mod|data|attr|exc|obj|const):<code>(~?)([^<]+)</code>")


def on_page_markdown(markdown: str, page, config, files) -> str:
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
