"""Configuration round-trips, validation and the CLI's exit-2 contract for bad input."""
import contextlib
import io
import math
import subprocess
import sys
from dataclasses import fields

import pytest
from hypothesis import given, settings, strategies as st, HealthCheck

from ridgedyn.cli import main
from ridgedyn.config import SECTIONS, Config, ConfigError, load_config, reference_table

PUBLIC_KEYS = """geometry.n_ridges geometry.ridge_period geometry.ridge_height geometry.skin_thickness
geometry.ridge_profile mesh.size material.youngs_modulus material.poissons_ratio material.density
material.depth friction.mu_static friction.mu_kinetic loading.indentation loading.curvature
loading.curvature_radius surface.kind surface.amplitude surface.wavelength surface.rms surface.seed
scan.velocity quasistatic.iterations quasistatic.step quasistatic.reverse_at_iteration quasistatic.backend
dynamic.duration dynamic.sample_rate""".split()

ALL_KEYS = [(s, f) for s, cls in SECTIONS.items() for f in fields(cls)]


def test_public_key_names_exist():
    names = {f"{s}.{f.name}" for s, f in ALL_KEYS}
    assert set(PUBLIC_KEYS) <= names


def test_defaults_are_the_thesis():
    c = Config()
    inch = 0.0254
    assert c.geometry.n_ridges == 20
    assert c.geometry.ridge_period == pytest.approx(inch / 64)
    assert c.geometry.ridge_height == pytest.approx(inch / 128)
    assert c.geometry.skin_thickness == pytest.approx(inch / 16)
    assert c.quasistatic.iterations == 200 and c.quasistatic.step == pytest.approx(80e-6 / 200)
    assert c.quasistatic.spring_stiffness == 1e10


def test_toml_round_trip(tmp_path):
    c = load_config(overrides={"friction.mu_static": 0.33, "geometry.ridge_profile": "rounded", "surface.seed": 7})
    p = tmp_path / "c.toml"
    p.write_text(c.to_toml())
    assert load_config(p) == c
    assert load_config(p).hash() == c.hash()


@pytest.mark.parametrize("section,f", ALL_KEYS, ids=[f"{s}.{f.name}" for s, f in ALL_KEYS])
def test_every_key_round_trips_through_set(section, f):
    """Each documented key accepts its default via --set-style override and keeps it."""
    c = load_config(overrides={f"{section}.{f.name}": f.default})
    assert getattr(getattr(c, section), f.name) == f.default
    assert f"`{section}.{f.name}`" in reference_table()
    assert f.metadata["unit"] and f.metadata["doc"]


def test_error_message_format():
    with pytest.raises(ConfigError, match=r"^material\.poissons_ratio must be in \(-1, 0\.5\), got 0\.7$"):
        load_config(overrides={"material.poissons_ratio": 0.7})


def _bad_value_for(f):
    """Strategy of values that must be rejected for field f."""
    m = f.metadata
    kind = m["kind"]
    junk = st.one_of(st.lists(st.integers(), max_size=2), st.dictionaries(st.text(max_size=3), st.integers(), max_size=1))
    if kind is bool:
        return st.one_of(st.integers(), st.text(max_size=5), st.floats(), junk)
    if kind is str:
        if m["choices"] is None:
            return st.one_of(st.integers(), st.floats(), junk)
        return st.one_of(st.text(max_size=8).filter(lambda s: s not in m["choices"]), st.integers(), junk)
    opts = [st.text(min_size=1, max_size=5), junk, st.just(float("nan")), st.just(float("inf")), st.just(True)]
    if m["lo"] is not None:
        opts.append(st.floats(max_value=m["lo"], allow_nan=False, allow_infinity=False).filter(
            lambda v: v < m["lo"] or (m["lo_open"] and v == m["lo"])))
    if m["hi"] is not None:
        opts.append(st.floats(min_value=m["hi"], allow_nan=False, allow_infinity=False).filter(
            lambda v: v > m["hi"] or (m["hi_open"] and v == m["hi"])))
    if kind is int:
        opts.append(st.floats(allow_nan=False, allow_infinity=False).filter(lambda v: not float(v).is_integer()))
    return st.one_of(*opts)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_bad_values_raise_config_error_naming_the_field(data):
    section, f = data.draw(st.sampled_from(ALL_KEYS))
    value = data.draw(_bad_value_for(f))
    with pytest.raises(ConfigError) as exc:
        load_config(overrides={f"{section}.{f.name}": value})
    assert f"{section}.{f.name}" in str(exc.value)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_section_check_is_the_constructor_check(data):
    """``Section.check(key, value)``, which library functions use for a key's value passed as an argument,
    refuses what construction refuses with the same message, and passes a default through."""
    section, f = data.draw(st.sampled_from(ALL_KEYS))
    cls = SECTIONS[section]
    assert cls.check(f.name, getattr(cls(), f.name)) == getattr(cls(), f.name)
    value = data.draw(_bad_value_for(f))
    with pytest.raises(ConfigError) as built:
        cls(**{f.name: value})
    with pytest.raises(ConfigError) as checked:
        cls.check(f.name, value)
    assert str(checked.value) == str(built.value) and str(built.value).startswith(f"{section}.{f.name} ")


@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_cli_bad_input_exits_2_with_one_line(data):
    section, f = data.draw(st.sampled_from(ALL_KEYS))
    value = data.draw(_bad_value_for(f).filter(lambda v: isinstance(v, (int, float, str))))
    text = repr(value) if isinstance(value, str) else (str(value).lower() if isinstance(value, bool) else repr(value))
    if isinstance(value, float) and not math.isfinite(value):
        text = {"nan": "nan", "inf": "inf", "-inf": "-inf"}[repr(value)]
    buf = io.StringIO()
    with contextlib.redirect_stderr(buf):
        rc = main(["modes", "-n", "1", "--set", f"{section}.{f.name}={text}"])
    err = buf.getvalue().strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and err[0].startswith("config error: ") and f"{section}.{f.name}" in err[0]


@pytest.mark.parametrize("args,needle", [
    (["modes", "--set", "geometry.n_ridges=0"], "geometry.n_ridges"),
    (["modes", "--set", "nosuch.key=1"], "nosuch.key"),
    (["modes", "--set", "material.nosuch=1"], "material.nosuch"),
    (["modes", "--set", "friction.mu_kinetic=0.5"], "friction.mu_kinetic"),
    (["modes", "/nonexistent/file.toml"], "does not exist"),
    (["modes", "-n", "0"], "-n"),
])
def test_cli_bad_input_subprocess_no_traceback(args, needle):
    r = subprocess.run([sys.executable, "-m", "ridgedyn", *args], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert needle in r.stderr and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("content", [b"[material\nyoungs = ", b"\x00\xff\xfe binary", b"geometry = 3", b"[unknown]\na=1"])
def test_malformed_files_exit_2(tmp_path, capsys, content):
    p = tmp_path / "bad.toml"
    p.write_bytes(content)
    assert main(["modes", str(p)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("config error:")


def test_empty_file_is_the_defaults(tmp_path):
    p = tmp_path / "empty.toml"
    p.write_text("")
    assert load_config(p) == Config()


def test_version_and_mesh_command(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert main(["mesh", "--set", "geometry.n_ridges=4", "--set", "mesh.tip_refinement=0", "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "dofs:" in out and "minimum angle" in out
    assert (tmp_path / "mesh.png").stat().st_size > 0
    import meshio
    vtu = meshio.read(tmp_path / "mesh.vtu")
    assert vtu.cells[0].type == "triangle6"
    import json
    meta = json.loads((tmp_path / "mesh.json").read_text())
    assert "config" in meta["provenance"] and meta["provenance"]["ridgedyn_version"]


def test_modes_command_prints_frequencies(capsys):
    assert main(["modes", "-n", "2", "--set", "mesh.tip_refinement=0", "--set", "geometry.n_ridges=6"]) == 0
    lines = capsys.readouterr().out.split()
    assert len(lines) == 2 and 0 < float(lines[0]) < float(lines[1])


def test_public_api_names_resolve():
    import ridgedyn
    missing = [n for n in ridgedyn.__all__ if not hasattr(ridgedyn, n)]
    assert not missing
    with pytest.raises(AttributeError):
        ridgedyn.no_such_name  # noqa: B018
