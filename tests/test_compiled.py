"""A long-lived process releases its compiled JAX programs before it nears the kernel's memory-map limit."""
import jax
import jax.numpy as jnp
import pytest

from ridgedyn.solvers import compiled

pytestmark = pytest.mark.skipif(compiled.map_usage() is None, reason="needs Linux /proc")


def _compile_some(n=60):
    for k in range(n):
        jax.jit(lambda x, k=k: jnp.cumsum(x) * k)(jnp.ones(7 + k)).block_until_ready()


def test_the_maps_are_counted():
    maps, limit = compiled.map_usage()
    assert 0 < maps < limit
    before = maps
    _compile_some()
    assert compiled.map_usage()[0] > before            # compiled programs hold maps


def test_a_crowded_process_releases_its_programs_and_an_uncrowded_one_keeps_them():
    _compile_some()
    maps = compiled.map_usage()[0]
    assert not compiled.release_if_crowded()            # far below half the limit: nothing happens
    assert compiled.map_usage()[0] >= maps - 50
    limit = compiled.map_usage()[1]
    assert compiled.release_if_crowded(fraction=0.5 * maps / limit)   # "crowded" at half the current count
    assert compiled.map_usage()[0] < maps - 50          # the programs' maps are gone


def test_a_dynamic_run_checks_before_it_compiles(monkeypatch):
    from ridgedyn.config import load_config
    from ridgedyn.solvers import run

    calls = []
    monkeypatch.setattr(compiled, "release_if_crowded", lambda *a, **k: calls.append(1) or True)
    cfg = load_config(preset="dynamic", overrides={"geometry.n_ridges": 3, "dynamic.duration": 5e-4})
    ds = run.run_dynamic(cfg, progress=False)
    assert calls == [1] and int(ds.attrs["complete"]) == 1
