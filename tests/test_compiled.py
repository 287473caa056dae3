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


@pytest.mark.parametrize("solver,key", [("explicit", "dynamic.dt"), ("modal", "dynamic.modal_dt")])
def test_runs_that_differ_in_their_step_share_one_compiled_chunk(caplog, modal_cache, solver, key):
    """The steps a sample are traced, not compiled in: a run at half the step (twice the steps a sample) compiles
    no new chunk runner, and its record is the one the same run gives with the count compiled in."""
    import logging

    import numpy as np

    from ridgedyn.config import load_config
    from ridgedyn.solvers import run
    from ridgedyn.solvers.explicit.drivers import run_chunk

    cfg = load_config(preset="dynamic", overrides={"geometry.n_ridges": 3, "dynamic.duration": 5e-4,
                                                   "dynamic.solver": solver})
    su = run.build_any_setup(cfg)
    half = run.build_any_setup(cfg.replace(**{key: su.dt / 2}))
    assert half.n_sub == 2 * su.n_sub
    run.run_dynamic(cfg, setup=su, progress=False)
    with jax.log_compiles(True), caplog.at_level(logging.WARNING):
        ds = run.run_dynamic(half.config, setup=half, progress=False)
    compiled_now = [r.getMessage() for r in caplog.records if "run_chunk" in r.getMessage()]
    assert compiled_now == [], compiled_now
    sampler = half.sampler if solver == "modal" else run.make_sampler(half, fields=False)
    S = min(half.config.dynamic.chunk_samples, half.n_samples)
    st, out = run_chunk(half.system, sampler, half.system.initial_state(), half.n_sub, S, run._interval_means(half))
    np.testing.assert_array_equal(np.asarray(out["normal_force"])[:half.n_samples], ds["normal_force"].values)
