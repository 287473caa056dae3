"""The modal set-up shows its progress (modes, residual flexibility) and computes the same basis with or without it."""
import contextlib
import io

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ridgedyn.cli import main
from ridgedyn.config import load_config
from ridgedyn.fem.model import build_model
from ridgedyn.physics.held_modes import active_reduction
from ridgedyn.solvers.modal import basis as basis_mod
from ridgedyn.solvers.modal.basis import RHS_BLOCK, build_basis, solve_columns


@pytest.fixture(scope="module")
def small():
    model = build_model(load_config(preset="dynamic", overrides={"geometry.n_ridges": 3}))
    T, ma, _ = active_reduction(model, False, 1e-3)
    return model.fe.K, ma, T


def test_the_residual_solve_in_blocks_is_the_one_call_solve_to_round_off():
    n = 60
    D = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    A = sp.csc_matrix(sp.kron(sp.eye(n), D) + sp.kron(D, sp.eye(n)))
    lu = spla.splu(A)
    nL = 2 * RHS_BLOCK + 17                                  # two full blocks and a partial one
    rng = np.random.default_rng(1)
    B = sp.random(A.shape[0], nL, density=0.01, random_state=rng, format="csr")
    ref = lu.solve(B.toarray())
    # SuperLU's blocked multi-RHS solve: measured 5e-16 of the largest entry apart
    np.testing.assert_allclose(solve_columns(lu.solve, B), ref, rtol=0, atol=1e-14 * np.abs(ref).max())


def test_progress_bars_show_the_phases_and_the_basis_is_the_same_bit_for_bit(small, capsys):
    """Two builds, one with bars: the seeded Lanczos start makes them equal to the last bit."""
    K, ma, T = small
    load = np.arange(0, 2 * RHS_BLOCK + 10)                   # more loads than one block
    obs = sp.csr_matrix(np.eye(T.shape[1])[[3]])
    quiet = build_basis(K, ma, T, load, obs, 6000.0, cache_dir=None)
    assert capsys.readouterr().err == ""
    shown = build_basis(K, ma, T, load, obs, 6000.0, cache_dir=None, progress=True)
    err = capsys.readouterr().err
    assert "modes below 6000 Hz" in err and "6000/6000" in err, err   # accounted for up to the cutoff
    assert "residual flexibility" in err and f"{2 * RHS_BLOCK}/{load.size}" in err, err   # block by block
    for name in ("omega", "phi_L", "G", "obs_q", "obs_f"):
        np.testing.assert_array_equal(getattr(shown, name), getattr(quiet, name), err_msg=name)


def test_the_modes_bar_advances_window_by_window(small, capsys):
    # several spectrum windows (8 modes each): the bar steps through intermediate frequencies to the cutoff
    K, ma, T = small
    Ka = sp.csr_matrix(T.T @ K @ T)
    basis_mod.modes_below(Ka, ma, 8000.0, slice_modes=8, progress=True)
    steps = [s for s in capsys.readouterr().err.replace("\r", "\n").splitlines() if "modes below 8000 Hz" in s]
    done = [int(s.split("|")[2].split("/")[0]) for s in steps if s.count("|") >= 2]
    assert len(set(done)) >= 3 and done == sorted(done) and done[-1] == 8000, steps


def test_the_dynamic_command_shows_the_set_up_when_it_is_not_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("RIDGEDYN_CACHE_DIR", str(tmp_path / "cache"))
    argv = ["dynamic", "--set", "geometry.n_ridges=2", "--set", "dynamic.duration=2e-4", "-o", str(tmp_path / "o")]
    for cached in (False, True):
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            assert main(argv) == 0
        text = err.getvalue()
        assert ("residual flexibility" in text) is not cached and ("modes from the cache" in text) is cached, text
