"""Fuzzing the configuration loader and the CLI: every input either runs (exit 0, or starts its run)
or exits 2 with one stderr line naming the offending field, file or argument -- within 10 s, never a
hang, never a traceback.

Random inputs run in-process through ``ridgedyn.cli.main``: TOML documents (odd values, wrong
nesting), ``--set`` overrides, measured-profile CSV files (``config check``: the validation pass, nothing
built), and the arguments of every command (the work each would start is replaced by a sentinel, so
a case "runs" when it gets past all validation to where the work begins); plus a handful of real
``python -m ridgedyn modes`` subprocesses with bad input.
"""
import math
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, event, example, given, settings, strategies as st

from cli_capture import run_cli as _run
from ridgedyn.config import PRESETS, SECTIONS, ConfigError, load_config
from ridgedyn.apps.sweep import build_points, parse_param

KNOWN = {f"{s}.{f.name}": f for s, cls in SECTIONS.items() for f in fields(cls)}
SECTION_NAMES = list(SECTIONS)
TMP = Path(tempfile.mkdtemp(prefix="ridgedyn-fuzz-"))

# ------------------------------------------------------------------ strategies

extreme_floats = st.sampled_from([0.0, -0.0, 1e-320, 5e-324, 1e-300, 1e300, 1.7976931348623157e308,
                                  -1e300, math.nan, math.inf, -math.inf, 0.5, 1.0, 2.0, 1e-6, 1e-3])
scalars = st.one_of(
    st.integers(min_value=-2**63, max_value=2**63 - 1),
    st.sampled_from([0, 1, -1, 2, 2**31, 2**32, 2**63 - 1, -2**63]),
    st.floats(allow_nan=True, allow_infinity=True), extreme_floats,
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from(["triangle", "rounded", "flat", "tips", "surface", "strain", "stress", "thesis", "",
                     "coulomb", "sine", "random", "file", "none", "biotac"]),
)
values = st.one_of(scalars, scalars, st.lists(scalars, max_size=3), st.dictionaries(st.text(max_size=4), scalars, max_size=2))


def known_key_value():
    """A known key with a value near, at or beyond its limits (or of the wrong type)."""
    def for_key(key):
        m = KNOWN[key].metadata
        opts = [values, st.just(KNOWN[key].default)]
        for lim in ("lo", "hi"):
            if m[lim] is not None:
                v = m[lim]
                opts.append(st.sampled_from([v, v * (1 + 1e-12) + 1e-300, v * (1 - 1e-12) - 1e-300,
                                             int(v) if float(v).is_integer() and abs(v) < 2**63 else v]))
        if m["choices"]:
            opts.append(st.sampled_from(m["choices"]))
        return st.tuples(st.just(key), st.one_of(*opts))
    return st.sampled_from(sorted(KNOWN)).flatmap(for_key)


names = st.one_of(st.sampled_from(SECTION_NAMES), st.text(min_size=1, max_size=8))
key_value = st.one_of(known_key_value(), known_key_value(), st.tuples(
    st.builds(lambda s, k: f"{s}.{k}", names, st.text(min_size=0, max_size=8)), values))


_leaf = st.one_of(scalars, st.lists(scalars, max_size=2))
_deep = st.recursive(_leaf, lambda inner: st.one_of(
    st.dictionaries(st.one_of(st.sampled_from(SECTION_NAMES + sorted({k.partition(".")[2] for k in KNOWN})),
                              st.text(max_size=4)), inner, max_size=3),
    st.lists(st.dictionaries(st.sampled_from(SECTION_NAMES), inner, max_size=2), min_size=1, max_size=2)),
    max_leaves=8)
#: documents with sections inside sections, keys one level too high or too low, arrays of tables,
#: a section given as a value, odd ``preset`` keys
wrong_nesting = st.dictionaries(
    st.one_of(st.sampled_from(SECTION_NAMES + ["preset"]), st.sampled_from(sorted(KNOWN)),
              st.sampled_from(sorted({k.partition(".")[2] for k in KNOWN}))),
    st.one_of(_deep, st.sampled_from(sorted(PRESETS) + ["nope", ""])), max_size=4)


@st.composite
def toml_documents(draw):
    """Bytes of a config file: structured TOML with odd content, plain junk, or nothing."""
    kind = draw(st.sampled_from(["structured", "structured", "structured", "empty", "binary", "text",
                                 "toplevel", "truncated", "nested", "nested"]))
    if kind == "nested":
        return tomli_w.dumps(draw(wrong_nesting)).encode(), set(SECTION_NAMES) | set(KNOWN) | {"preset"}
    if kind == "empty":
        return b"", set()
    if kind == "binary":
        return draw(st.binary(max_size=200)), set()
    if kind == "text":
        return draw(st.text(max_size=200)).encode("utf-8", "surrogatepass"), set()
    doc, used = {}, set()
    for dotted, v in draw(st.lists(key_value, max_size=8)):
        sec, _, key = dotted.partition(".")
        used |= {sec, dotted}
        if kind == "toplevel" and draw(st.booleans()):
            doc[sec] = v
        elif isinstance(doc.get(sec, {}), dict):
            doc.setdefault(sec, {})[key or "k"] = v
    text = tomli_w.dumps(doc)
    if kind == "truncated" and text:
        text = text[: draw(st.integers(0, len(text) - 1))]
    return text.encode(), used


set_args = st.lists(st.one_of(
    st.builds(lambda kv: f"{kv[0]}={tomli_w.dumps({'v': kv[1]})[4:].strip() if not isinstance(kv[1], dict) else kv[1]}",
              key_value),
    st.text(max_size=20),
), max_size=4)
presets = st.one_of(st.none(), st.sampled_from(sorted(PRESETS)), st.text(max_size=6))

# ------------------------------------------------------------------ the contract

_prefix = re.compile(r"^(config error|error|usage error): ")


def _check(argv, used, path=None):
    rc, out, err = _run(argv)
    event(f"exit {rc}")
    assert "Traceback" not in err and "Traceback" not in out
    assert rc in (0, 2), (rc, argv, err)
    if rc == 0:
        assert err == ""
        first, _, body = out.partition("\n")
        h = first.rsplit(" ", 1)[-1]
        assert load_config_text(body).hash() == h  # what is printed loads back to the same config
        return rc
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    line = lines[0]
    assert _prefix.match(line), line
    names_it = (any(k in line for k in KNOWN) or any(u and (u in line or repr(u)[1:-1] in line) for u in used) or
                (path is not None and str(path) in line) or "--set" in line or "--preset" in line or
                "argument" in line or "unknown section" in line or "empty key" in line or
                "empty section name" in line)
    assert names_it, (line, used)
    return rc


def load_config_text(text):
    p = TMP / "roundtrip.toml"
    p.write_text(text)
    return load_config(p)


FUZZ = settings(max_examples=350, deadline=None, suppress_health_check=list(HealthCheck), database=None)


@FUZZ
@given(doc=toml_documents(), sets=set_args, preset=presets)
def test_config_file_fuzz(doc, sets, preset):
    data, used = doc
    path = TMP / "c.toml"
    path.write_bytes(data)
    argv = ["config", "show", str(path)] + [a for s in sets for a in ("--set", s)]
    used = set(used) | {s.partition("=")[0].strip() for s in sets} | {s.partition("=")[0].strip().partition(".")[0] for s in sets}
    if preset is not None:
        argv += ["--preset", preset]
    _check(argv, used, path)


@FUZZ
@given(pairs=st.lists(key_value, min_size=1, max_size=5), preset=presets)
def test_set_override_fuzz(pairs, preset):
    sets = []
    used = set()
    for k, v in pairs:
        try:
            rhs = tomli_w.dumps({"v": v})[4:].strip()
        except (TypeError, ValueError):
            rhs = str(v)
        sets += ["--set", f"{k}={rhs}"]
        seen = f"{k}={rhs}".partition("=")[0].strip()  # the key as the parser splits it
        used |= {k, k.partition(".")[0], seen, repr(seen), seen.partition(".")[0]}
    argv = ["config", "show"] + sets + (["--preset", preset] if preset is not None else [])
    _check(argv, used)


@settings(max_examples=150, deadline=None, database=None)
@given(text=st.one_of(st.text(max_size=30),
                      st.builds(lambda k, a, b, n: f"{k}={a}:{b}:{n}", st.sampled_from(sorted(KNOWN)),
                                st.one_of(st.floats(), st.text(max_size=3)), st.floats(), st.integers(-3, 6)),
                      st.builds(lambda k, vs: f"{k}=" + ",".join(vs), st.sampled_from(sorted(KNOWN)),
                                st.lists(st.text(max_size=5), max_size=4))))
def test_sweep_param_fuzz(text):
    """--param either parses into validated points or raises ConfigError naming --param or the field."""
    from ridgedyn.config import Config
    try:
        key, vals = parse_param(text)
        build_points(Config(), [(key, vals)])
    except ConfigError as exc:
        msg = str(exc)
        assert "\n" not in msg and ("--param" in msg or any(k in msg for k in KNOWN)), msg


BAD_INPUTS = [
    (["--set", "geometry.n_ridges=0"], "geometry.n_ridges"),
    (["--set", "material.poissons_ratio=nan"], "material.poissons_ratio"),
    (["--set", "nosuch.key=1"], "nosuch.key"),
    (["--preset", "nope"], "--preset"),
    (["-n", "0"], "-n"),
    (["BINARY"], "not valid TOML"),
    (["missing.toml"], "missing.toml"),
]


@pytest.mark.parametrize("extra,field", BAD_INPUTS, ids=[f for _, f in BAD_INPUTS])
def test_real_process_bad_input_exits_2_with_one_line(tmp_path, extra, field):
    junk = tmp_path / "junk.toml"
    junk.write_bytes(b"\x00\xff\xfe[geometry\x89 = \x01\n" * 5)
    argv = [str(junk) if a == "BINARY" else str(tmp_path / a) if a == "missing.toml" else a for a in extra]
    proc = subprocess.run([sys.executable, "-m", "ridgedyn", "modes"] + argv, capture_output=True, text=True,
                          timeout=120)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert len(lines) == 1 and field in lines[0], lines


def test_config_reference_and_show_hash():
    from ridgedyn.config import Config, reference_table
    rc, out, err = _run(["config", "reference"])
    assert rc == 0 and out.strip() == reference_table().strip()
    rc, out, err = _run(["config", "show", "--hash", "--set", "friction.mu_static=0.3"])
    assert rc == 0 and out.strip() == Config().replace(**{"friction.mu_static": 0.3}).hash()
    rc, out, err = _run(["config"])
    assert rc == 2 and err.strip() == "error: config needs an action: show, check or reference"


@pytest.mark.parametrize("argv,expect", [
    (["--set", "=1"], "--set expects section.key=value, got '=1' (an empty key before '=')"),
    (["--set", " = 1"], "(an empty key before '=')"),
    (["--set", ".=1"], "unknown key '.' (an empty section name)"),
    (["--set", "geometry.=1"], "unknown key 'geometry.' (no key name after the section)"),
    (["TOML:[geometry]\n\"\" = 1\n"], "an empty key name in [geometry]"),
    (["TOML:\"\" = 1\n"], "an empty section name"),
    (["TOML:[\"\"]\nx = 1\n"], "an empty section name"),
])
def test_empty_keys_are_reported_clearly(tmp_path, argv, expect):
    p = tmp_path / "c.toml"
    argv = [a for a in argv]
    if argv[0].startswith("TOML:"):
        p.write_text(argv[0][5:])
        argv = [str(p)]
    rc, out, err = _run(["config", "show", *argv])
    assert rc == 2 and len(err.strip().splitlines()) == 1 and expect in err, err


# ------------------------------------------------------------------ measured-profile CSV files

_cell = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.just(""),
                  st.sampled_from(["nan", "NaN", "inf", "-inf", "x", "z (m)", "1e-6", "0", "-0", "1e308", "---"]),
                  st.floats(-1e-3, 1e-3).map(repr), st.text(max_size=5))


@st.composite
def profile_csv(draw):
    """Text of a profile file: mostly plausible x,z rows (in m, um or mm), with drop-outs, junk and disorder."""
    kind = draw(st.sampled_from(["rows", "rows", "rows", "junk", "binary"]))
    if kind == "binary":
        return draw(st.binary(max_size=300))
    if kind == "junk":
        return draw(st.text(max_size=300)).encode("utf-8", "surrogatepass")
    n = draw(st.integers(0, 60))
    scale = draw(st.sampled_from([1.0, 1.0, 1e3, 1e6]))
    x = np.sort(draw(st.lists(st.floats(-2e-3, 4e-2), min_size=n, max_size=n))) if draw(st.booleans()) else \
        np.linspace(-2e-3, draw(st.floats(1e-4, 4e-2)), n)
    z = 1e-6 * np.sin(2 * np.pi * x / 1e-3)
    rows = [f"{float(a * scale)!r},{float(b * scale)!r}" for a, b in zip(x, z)]
    for _ in range(draw(st.integers(0, 4))):  # drop-outs, junk cells, swapped or extra rows
        if rows:
            i = draw(st.integers(0, len(rows) - 1))
            how = draw(st.sampled_from(["z", "x", "swap", "extra", "short"]))
            a, _, b = rows[i].partition(",")
            if how == "z":
                rows[i] = f"{a},{draw(_cell)}"
            elif how == "x":
                rows[i] = f"{draw(_cell)},{b}"
            elif how == "swap" and i + 1 < len(rows):
                rows[i], rows[i + 1] = rows[i + 1], rows[i]
            elif how == "extra":
                rows.insert(i, ",".join(draw(st.lists(_cell, max_size=4))))
            else:
                rows[i] = a
    head = draw(st.sampled_from(["", "x,z\n", "# profilometer\nx (m),z (m)\n", "x;z\n"]))
    sep = draw(st.sampled_from([",", ",", ";"]))
    return (head + "\n".join(r.replace(",", sep) for r in rows) + "\n").encode()


def _contract(rc, out, err, wall, names):
    """The CLI contract: exit 0 (warnings allowed) or 2 with one line naming the input; within 10 s."""
    assert "Traceback" not in err and "Traceback" not in out
    assert wall < 10.0, wall
    assert rc in (0, 2), (rc, err)
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("warning: ")]
    if rc == 0:
        assert lines == [], err
        return
    assert len(lines) == 1, err
    assert _prefix.match(lines[0]) and any(n in lines[0] for n in names), (lines[0], names)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck), database=None)
@given(data=profile_csv(), fill=st.sampled_from(["none", "interpolate"]))
def test_surface_file_fuzz(data, fill):
    path = TMP / "profile.csv"
    path.write_bytes(data)
    t0 = time.perf_counter()
    rc, out, err = _run(["config", "check", "--set", "surface.kind=file", "--set", f"surface.file='{path}'",
                         "--set", f"surface.fill={fill}", "--set", "geometry.n_ridges=3"])
    event(f"exit {rc}")
    _contract(rc, out, err, time.perf_counter() - t0, [str(path), "surface.file"])


# ------------------------------------------------------------------ the arguments of every command


class _WouldRun(Exception):
    """Raised where a command's real work would begin: the input passed every check."""


def _would_run(*a, **k):
    raise _WouldRun


def _commands():
    from ridgedyn.cli.main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    out = {}
    for name, p in sub.choices.items():
        opts = [o for a in p._actions for o in a.option_strings if o not in ("-h", "--help")]
        out[name] = sorted(set(opts))
    return out


COMMANDS = _commands()
_TOML = TMP / "ok.toml"
_TOML.write_text("[geometry]\nn_ridges = 3\n")
_SIGNAL = TMP / "signal.csv"
_SIGNAL.write_text("time,pressure\n" + "\n".join(f"{i / 1000!r},{float(np.sin(i / 7))!r}" for i in range(64)) + "\n")
tokens = st.one_of(
    st.sampled_from(["show", "check", "reference", "thesis", "dynamic", "quasistatic", "pressure", "normal_force",
                     str(_TOML), str(_SIGNAL), str(TMP / "missing.nc"), str(TMP / "out"), "0", "1", "-1", "3", "1e9",
                     "nan", "", "--", "-x", "friction.mu_static=0.2,0.3", "friction.mu_static=0:1:3",
                     "probe=0", "local", "tcp://127.0.0.1:1"]),
    set_args.map(lambda xs: xs[0] if xs else "geometry.n_ridges=3"),
    st.text(max_size=8))


@st.composite
def command_lines(draw):
    name = draw(st.sampled_from(sorted(COMMANDS)))
    argv = [name]
    for _ in range(draw(st.integers(0, 3))):
        argv.append(draw(tokens))  # positionals (or junk)
    for opt in draw(st.lists(st.sampled_from(COMMANDS[name] or ["--bogus"]), max_size=5)):
        argv.append(opt)
        if draw(st.integers(0, 4)):
            argv.append(draw(tokens))
    if name not in ("config",) and draw(st.booleans()):
        argv += ["--set", "geometry.n_ridges=3"]  # keep what a valid case would mesh small
    return argv


@settings(max_examples=250, deadline=None, suppress_health_check=list(HealthCheck), database=None)
@given(argv=command_lines())
@example(argv=["modes", "--set", "geometry. =0"])   # found by the fuzzer: the message names the key as --set strips it
def test_every_command_argument_fuzz(argv):
    import ridgedyn.apps.reproduce
    import ridgedyn.apps.sweep
    import ridgedyn.cli.commands.mesh
    import ridgedyn.fem.model
    import ridgedyn.files
    import ridgedyn.solvers.explicit.setup
    import ridgedyn.solvers.modal.setup

    t0 = time.perf_counter()
    with pytest.MonkeyPatch.context() as mp:
        # where the work of each command begins (after all of its validation)
        for mod in (ridgedyn.files, ridgedyn.cli.commands.mesh, ridgedyn.apps.sweep):
            mp.setattr(mod, "ensure_output_dir", _would_run)
        for mod in (ridgedyn.fem.model, ridgedyn.solvers.explicit.setup, ridgedyn.solvers.modal.setup):
            mp.setattr(mod, "build_model", _would_run)
        mp.setattr(ridgedyn.apps.reproduce, "reproduce_thesis", _would_run)
        try:
            rc, out, err = _run(argv)
        except _WouldRun:
            event("would run")
            assert time.perf_counter() - t0 < 10.0
            return
    event(f"exit {rc}")
    names = [t for t in argv if t] + [repr(t)[1:-1] for t in argv if t] + [repr(t) for t in argv]
    names += ["argument", "--set", "--param", "--mode", "--preset"]
    names += [t.split("=", 1)[0] for t in argv if "=" in t and t.split("=", 1)[0]]   # the key of KEY=VALUE
    names += [t.split("=", 1)[0].strip() for t in argv if "=" in t and t.split("=", 1)[0].strip()]   # as --set strips it
    names += [k for k in KNOWN] + [str(TMP)]
    _contract(rc, out, err, time.perf_counter() - t0, names)
