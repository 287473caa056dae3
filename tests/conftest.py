"""Test configuration: float64 in JAX everywhere, a non-interactive matplotlib backend."""
import os
import shutil
import tempfile

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("JAX_PLATFORMS", "cpu") if os.environ.get("RIDGEDYN_TEST_GPU") is None else None
# JAX's persistent compilation cache in a folder of this test process's own, new for every session: a program
# compiled by one test module is loaded, not compiled again, by a later module of the same worker (each module's
# compiled programs are released after it, below). Four modal test modules under `-n 2`: 302 s against 337-344 s
# without (user CPU 9.6 against 10.7 min, runs bracketed on one VM). One folder per xdist worker: JAX writes its
# entries unlocked, and a folder shared by the workers (285 s) could hand a test a half-written entry, which JAX
# reports with a warning and compiles again (a test that turns every warning into an error would fail). Processes
# a test starts (the command line, a sweep's Dask workers) inherit the folder; the same holds for them, and their
# warnings do not reach the test. The command line's own cache is checked in processes of its own
# (tests/test_compilation_cache.py).
XLA_CACHE = os.path.join(tempfile.gettempdir(), f"ridgedyn-test-xla-{os.getpid()}-{os.environ.get('PYTEST_XDIST_WORKER', 'main')}")
os.environ["JAX_COMPILATION_CACHE_DIR"] = XLA_CACHE

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

import pytest  # noqa: E402


@pytest.fixture(autouse=True, scope="session")
def _own_compilation_cache():
    """The session's compilation cache folder is removed when the session ends."""
    yield
    shutil.rmtree(XLA_CACHE, ignore_errors=True)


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
