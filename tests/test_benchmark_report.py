"""The benchmark scripts' shared output (``benchmarks/_report.py``): a page is written only with ``--write-docs``, under
the script's name or the one ``--docs-page`` gives, headed by the command line, and never half-written."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import _report  # noqa: E402


@pytest.fixture
def docs(tmp_path, monkeypatch):
    monkeypatch.setattr(_report, "DOCS_DIR", tmp_path)
    return tmp_path


@pytest.mark.parametrize("argv, page", [([], None), (["--write-docs"], "study_x.md"),
                                        (["--write-docs", "--docs-page", "study_x_cutoff"], "study_x_cutoff.md")])
def test_the_page_goes_where_the_flags_say(docs, monkeypatch, capsys, argv, page):
    monkeypatch.setattr(sys, "argv", ["study_x.py", "--parts", "4", *argv])
    seen = []

    def main():
        seen.append(list(sys.argv[1:]))   # the script's own parser sees its own arguments only
        print("band 1.7641 Pa^2")

    _report.run(main, "study_x", "A study")
    assert seen == [["--parts", "4"]]
    assert "band 1.7641 Pa^2" in capsys.readouterr().out
    written = sorted(p.name for p in docs.iterdir())
    if page is None:
        assert written == []
        return
    assert written == [page]
    text = (docs / page).read_text()
    assert text.startswith("# A study\n")
    assert f"`python benchmarks/study_x.py --parts 4 {' '.join(argv)}`" in text
    assert "band 1.7641 Pa^2" in text and "| cores |" in text


def test_a_failed_run_leaves_the_old_page(docs):
    (docs / "study_x.md").write_text("old")
    with pytest.raises(RuntimeError):
        with _report.report("study_x", "A study", True, docs_dir=docs):
            print("half")
            raise RuntimeError("interrupted")
    assert (docs / "study_x.md").read_text() == "old"
    assert not list(docs.glob("*.tmp"))
