"""The command line's persistent compilation cache: where it goes, how it is switched off, and that a run repeated in
a new process loads its compiled programs and gives the same numbers bit for bit."""
from __future__ import annotations

import importlib
import os
import subprocess
import sys
from pathlib import Path

import jax
import numpy as np
import pytest
import xarray as xr

import ridgedyn
from ridgedyn.files import cache_root

cli_main = importlib.import_module("ridgedyn.cli.main")   # the module (ridgedyn.cli.main is also its function)

ENV_KEYS = ("JAX_COMPILATION_CACHE_DIR", "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS")


@pytest.fixture
def jax_cache_config():
    """Restore this process's cache settings (the tests below change them but compile nothing meanwhile)."""
    saved = (jax.config.jax_compilation_cache_dir, jax.config.jax_persistent_cache_min_compile_time_secs)
    yield
    jax.config.update("jax_compilation_cache_dir", saved[0])
    jax.config.update("jax_persistent_cache_min_compile_time_secs", saved[1])


def test_cache_root_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("RIDGEDYN_CACHE_DIR", str(tmp_path))
    assert cache_root() == tmp_path
    monkeypatch.delenv("RIDGEDYN_CACHE_DIR")
    assert cache_root() == Path.home() / ".cache" / "ridgedyn"


def test_command_line_defaults_to_the_ridgedyn_cache(monkeypatch, tmp_path, jax_cache_config):
    monkeypatch.setenv("RIDGEDYN_CACHE_DIR", str(tmp_path))
    for key in ENV_KEYS:
        monkeypatch.delenv(key, raising=False)
    cli_main._process_settings()
    assert os.environ["JAX_COMPILATION_CACHE_DIR"] == str(tmp_path / "xla")
    assert jax.config.jax_compilation_cache_dir == str(tmp_path / "xla")
    assert os.environ["JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS"] == "0"
    assert jax.config.jax_persistent_cache_min_compile_time_secs == 0.0


def test_command_line_keeps_the_users_choice(monkeypatch, tmp_path, jax_cache_config):
    monkeypatch.setenv("RIDGEDYN_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("JAX_COMPILATION_CACHE_DIR", "")        # empty: no cache
    monkeypatch.setenv("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "2.5")
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 2.5)   # as jax read it at its import
    cli_main._process_settings()
    assert os.environ["JAX_COMPILATION_CACHE_DIR"] == ""
    assert not jax.config.jax_compilation_cache_dir
    assert jax.config.jax_persistent_cache_min_compile_time_secs == 2.5


def test_library_switch(tmp_path, jax_cache_config):
    assert ridgedyn.enable_compilation_cache(tmp_path / "c") == tmp_path / "c"
    assert jax.config.jax_compilation_cache_dir == str(tmp_path / "c")
    assert jax.config.jax_persistent_cache_min_compile_time_secs == 0.0


def _run(tmp_path: Path, out: str) -> subprocess.CompletedProcess:
    """One millisecond of the `dynamic` preset on 2 ridges: the cache does not depend on the mesh, and the preset's
    20 ridges made the cold and warm runs 26 and 9 s against 14 and 9 s (2-core VM, 2026-12-24)."""
    env = {k: v for k, v in os.environ.items() if k not in ENV_KEYS}
    env.update(RIDGEDYN_CACHE_DIR=str(tmp_path / "cache"), JAX_LOG_COMPILES="1")
    cmd = [sys.executable, "-m", "ridgedyn", "dynamic", "--preset", "dynamic", "--set", "dynamic.duration=0.001",
           "--set", "geometry.n_ridges=2", "-o", str(tmp_path / out)]
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)


def test_a_repeated_run_loads_its_programs(tmp_path):
    cold = _run(tmp_path, "cold")
    assert cold.returncode == 0, cold.stderr[-2000:]
    entries = sorted((tmp_path / "cache" / "xla").iterdir())
    assert any(p.name.startswith("jit_run_chunk") for p in entries), [p.name for p in entries]
    assert "Persistent compilation cache hit" not in cold.stderr
    warm = _run(tmp_path, "warm")
    assert warm.returncode == 0, warm.stderr[-2000:]
    assert "Persistent compilation cache hit for 'jit_run_chunk'" in warm.stderr
    assert "Error reading persistent compilation cache" not in warm.stderr
    assert sorted((tmp_path / "cache" / "xla").iterdir()) == entries      # nothing compiled anew
    with xr.open_dataset(tmp_path / "cold" / "dynamic.nc") as a, xr.open_dataset(tmp_path / "warm" / "dynamic.nc") as b:
        floats = [v for v in a.data_vars if a[v].dtype.kind == "f"]
        assert {"pressure", "normal_force", "friction_force"} <= set(floats)
        for v in floats:
            np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
