"""The README is a product page whose claims are checked: its Python example runs, its quick-start
commands are the ones CI runs, its command table names every command, and its links resolve."""
from __future__ import annotations

import re
import runpy
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _section(title: str) -> str:
    start = README.index(f"\n## {title}\n")
    end = README.find("\n## ", start + 1)
    return README[start:end if end >= 0 else None]


def _blocks(text: str, lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S)


def test_readme_is_a_product_page_of_at_most_12_kb():
    assert len(README.encode()) <= 12 * 1024


def test_python_example_runs_and_prints_what_the_readme_says(tmp_path, monkeypatch, capsys):
    (code,) = _blocks(_section("Python API"), "python")
    assert 10 <= len(code.strip().splitlines()) <= 20
    path = tmp_path / "readme_example.py"
    path.write_text(code)
    monkeypatch.chdir(tmp_path)
    from ridgedyn.solvers.resolution import StickResolutionWarning

    with pytest.warns(StickResolutionWarning) as caught:
        runpy.run_path(str(path), run_name="__main__")
    out = capsys.readouterr().out
    # the README's sentence: the stick phases last 9.8 steps, under the 10 that resolve them
    steps = float(re.search(r"last ([\d.]+) time steps", str(caught[0].message)).group(1))
    assert round(steps, 1) == 9.8 and "stick phases last 9.8 time steps" in README
    wavelength = float(re.search(r"slip wavelength ([\d.]+) um", out).group(1))
    peak = float(re.search(r"peak (\d+) Hz", out).group(1))
    # the README's sentence after the example: 2.00 um, and the grating's line at v / wavelength
    assert wavelength == pytest.approx(2.00, abs=0.005)
    assert peak == pytest.approx(0.02 / 0.4e-3, abs=2.0)
    assert "slip wavelength of 2.00 µm and a peak at 50 Hz" in README


def test_quick_start_is_two_commands_and_ci_runs_the_readme_test_command():
    commands = [b.strip() for b in _blocks(_section("Quick start"), "bash")]
    assert commands == ['pip install . && ridgedyn run -o results',
                        'pip install ".[test]" && python -m pytest -q -n 2']
    ci = [ln.strip().replace(" --quiet", "") for ln in (ROOT / ".ci" / "run").read_text().splitlines()]
    install, test = commands[1].split(" && ")
    assert install in ci  # .ci/run installs exactly as the README says (quietly)
    assert test in ci  # and runs exactly the README's test command

def test_command_table_names_every_cli_command():
    from ridgedyn.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    table = _section("Commands")
    for name in sub.choices:
        assert f"`ridgedyn {name}" in table, name


def test_relative_links_and_images_exist():
    targets = re.findall(r"\]\(([^)\s#]+)(?:#[^)]*)?\)", README)
    local = [t for t in targets if not re.match(r"[a-z]+://", t)]
    assert local
    missing = [t for t in local if not (ROOT / t).exists()]
    assert not missing


def test_command_table_says_truthfully_which_commands_take_config_set_preset():
    from ridgedyn.cli import build_parser

    def subparsers(p):
        return next(a for a in p._actions if a.__class__.__name__ == "_SubParsersAction").choices

    def options(p):
        return {o for a in p._actions for o in a.option_strings}

    commands = subparsers(build_parser())
    rows = [r for r in _section("Commands").splitlines() if r.startswith("| `ridgedyn ")]
    seen = set()
    for row in rows:
        name = row.split("`ridgedyn ")[1].split()[0].rstrip("`")
        cell = row.rstrip(" |").rsplit("|", 1)[1].strip()
        p = commands[name]
        if name == "config":
            p = subparsers(p)["show"]
            assert cell.startswith("`show`: yes") and "`reference`: no" in cell
            assert not {"--set", "--preset"} & options(subparsers(commands["config"])["reference"])
        takes = {"--set", "--preset"} <= options(p)
        claims = cell.startswith(("yes", "`show`: yes")) or "`--preset`" in cell or cell == "as `spectrum`"
        assert takes == claims, (name, cell)
        seen.add(name)
    assert seen == set(commands)
