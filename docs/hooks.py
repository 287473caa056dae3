"""mkdocs hook: generated content of the documentation.

``<!-- CONFIG-REFERENCE -->`` in a page is replaced at build time by
:func:`ridgedyn.config.reference_table`, the table of every configuration key with its default,
unit, allowed range and meaning, so the configuration reference can never drift from the code.
The repository root is put first on ``sys.path`` so the build documents this checkout.
"""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MARKER = "<!-- CONFIG-REFERENCE -->"


def on_page_markdown(markdown: str, page, config, files) -> str:
    if MARKER not in markdown:
        return markdown
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from ridgedyn.config import reference_table

    return markdown.replace(MARKER, reference_table())
