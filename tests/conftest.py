"""Test configuration: float64 in JAX everywhere, a non-interactive matplotlib backend."""
import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("JAX_PLATFORMS", "cpu") if os.environ.get("RIDGEDYN_TEST_GPU") is None else None
# no persistent compilation cache in the test processes (the command line's default,
# tests/test_compilation_cache.py checks it in processes of its own): every test compiles what it runs
os.environ["JAX_COMPILATION_CACHE_DIR"] = ""

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

import pytest  # noqa: E402


@pytest.fixture(autouse=True, scope="session")
def _no_user_cache(tmp_path_factory):
    """No test writes to the user's ``~/.cache/ridgedyn``: every cache of the session (the modal solver's
    modes) goes to the session's temporary directory unless a test points it elsewhere."""
    mp = pytest.MonkeyPatch()
    mp.setenv("RIDGEDYN_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))
    yield
    mp.undo()


@pytest.fixture
def modal_cache(tmp_path_factory, monkeypatch):
    """The modal solver's mode cache in the session's temporary directory (shared by the modal tests of one
    worker, never the user's ``~/.cache``)."""
    monkeypatch.setenv("RIDGEDYN_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "modal-cache"))


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """Release every compiled JAX program after each test module.

    XLA keeps memory maps for each compiled executable, and jit caches keep every executable alive. One xdist
    worker that held all of its modules' programs reached 64 322 maps, against the kernel's limit
    (``vm.max_map_count``, 65 530 here). There it crashed with a segfault inside the next compilation.
    ``ridgedyn.solvers.compiled.release`` unmaps them; a module's tests still share their programs.
    """
    yield
    from ridgedyn.solvers.compiled import release

    release()
