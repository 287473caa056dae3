"""Checkpoints: equinox pytree serialisation into a like-shaped template, atomic, keyed by config + version + sources."""
import subprocess
import sys

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

from ridgedyn.config import ConfigError
from ridgedyn.solvers import checkpoint as ck


class _OtherState(eqx.Module):
    """A state of another solver (e.g. modal amplitudes plus internal variables)."""

    q: jnp.ndarray
    qdot: jnp.ndarray
    internal: tuple
    n: jnp.ndarray


def _other(x=0.0):
    return _OtherState(jnp.arange(5.0) + x, jnp.ones(5) * x, (jnp.zeros((3, 2)) + x, jnp.asarray(7, jnp.int32)),
                       jnp.asarray(3, jnp.int64))


def _leaves_equal(a, b):
    import jax
    la, lb = jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)
    return len(la) == len(lb) and all(np.asarray(x).dtype == np.asarray(y).dtype and
                                      np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(la, lb))


@pytest.fixture(scope="module")
def system_state():
    from ridgedyn.config import load_config
    from ridgedyn.solvers.explicit.setup import build_setup

    su = build_setup(load_config(preset="dynamic", overrides={"geometry.n_ridges": 2, "dynamic.duration": 1e-4}))
    s0 = su.system.initial_state()
    return s0, su.system.step(su.system.step(s0))


def test_integrator_state_round_trips_bit_for_bit(tmp_path, system_state):
    s0, s2 = system_state
    key = ck.checkpoint_key("abc")
    outs = {"pressure": np.arange(4.0), "contact_state": np.zeros((4, 3), np.int8)}
    ck.save_checkpoint(tmp_path / "c.npz", key=key, chunk=5, state=s2, outputs=outs)
    chunk, st, o = ck.load_checkpoint(tmp_path / "c.npz", key, like=s0)
    assert chunk == 5 and type(st) is type(s2) and _leaves_equal(st, s2)
    assert set(o) == set(outs) and all(np.array_equal(o[k], outs[k]) and o[k].dtype == outs[k].dtype for k in o)


def test_any_state_pytree_works_with_its_own_template(tmp_path):
    key = ck.checkpoint_key("h")
    ck.save_checkpoint(tmp_path / "c.npz", key=key, chunk=1, state=_other(2.5), outputs={})
    _, st, outs = ck.load_checkpoint(tmp_path / "c.npz", key, like=_other())
    assert _leaves_equal(st, _other(2.5)) and outs == {}


@pytest.mark.parametrize("field, value", [("config_hash", "0123456789abcdef"), ("ridgedyn_version", "0.0.9"),
                                          ("source_hash", "ffffffffffffffff")])
def test_a_checkpoint_of_another_config_version_or_source_is_refused(tmp_path, field, value):
    key = ck.checkpoint_key("0000aaaa0000aaaa")
    stored = {**key, field: value}
    ck.save_checkpoint(tmp_path / "c.npz", key=stored, chunk=1, state=_other(), outputs={})
    with pytest.raises(ConfigError) as e:
        ck.load_checkpoint(tmp_path / "c.npz", key, like=_other())
    msg = str(e.value)
    assert "\n" not in msg and value in msg and str(key[field]) in msg and "rerun without --resume" in msg


def test_a_state_of_another_structure_is_refused(tmp_path, system_state):
    key = ck.checkpoint_key("h")
    ck.save_checkpoint(tmp_path / "c.npz", key=key, chunk=1, state=_other(), outputs={})
    with pytest.raises(ConfigError, match="another structure"):
        ck.load_checkpoint(tmp_path / "c.npz", key, like=system_state[0])
    bigger = eqx.tree_at(lambda s: s.q, _other(), jnp.zeros(6))
    with pytest.raises(ConfigError, match="another structure"):
        ck.load_checkpoint(tmp_path / "c.npz", key, like=bigger)


def test_unreadable_and_old_format_checkpoints_are_refused(tmp_path):
    key = ck.checkpoint_key("h")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ConfigError, match="unreadable"):
        ck.load_checkpoint(tmp_path / "junk.npz", key, like=_other())
    np.savez(tmp_path / "old.npz", _config_hash=np.array("h"), _chunk=np.array(1))  # the former field-list format
    with pytest.raises(ConfigError, match="older format"):
        ck.load_checkpoint(tmp_path / "old.npz", key, like=_other())
    with pytest.raises(ConfigError, match="no checkpoint"):
        ck.load_checkpoint(tmp_path / "missing.npz", key, like=_other())


def test_a_failed_write_keeps_the_previous_checkpoint(tmp_path, monkeypatch):
    key = ck.checkpoint_key("h")
    path = tmp_path / "c.npz"
    ck.save_checkpoint(path, key=key, chunk=1, state=_other(1.0), outputs={})
    before = path.read_bytes()

    def boom(*a, **k):
        raise RuntimeError("disk gone")

    monkeypatch.setattr(ck.np, "savez", boom)
    with pytest.raises(RuntimeError):
        ck.save_checkpoint(path, key=key, chunk=2, state=_other(2.0), outputs={})
    assert path.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["c.npz"]


def test_key_has_version_and_a_hash_of_the_package_sources():
    import ridgedyn
    from ridgedyn.files import source_hash

    k = ck.checkpoint_key("h")
    assert k == {"config_hash": "h", "ridgedyn_version": ridgedyn.__version__, "source_hash": source_hash()}
    assert len(k["source_hash"]) == 16 and int(k["source_hash"], 16) >= 0


def test_source_hash_changes_with_any_source_file(tmp_path):
    """A copy of the package hashes alike; editing one file changes the hash (a fresh process each time)."""
    import shutil

    import ridgedyn
    from pathlib import Path
    src = Path(ridgedyn.__file__).parent
    shutil.copytree(src, tmp_path / "ridgedyn", ignore=shutil.ignore_patterns("__pycache__"))
    code = "from ridgedyn.files import source_hash; print(source_hash())"

    def h():
        return subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                              env={"PYTHONPATH": str(tmp_path), "PATH": ""}, check=True).stdout.strip()

    from ridgedyn.files import source_hash
    assert h() == source_hash()
    with open(tmp_path / "ridgedyn" / "solvers" / "run.py", "a") as fh:
        fh.write("\n# edited\n")
    assert h() != source_hash()


def test_cli_resume_of_a_mismatched_checkpoint_exits_2_with_one_line(tmp_path, capsys, system_state):
    from ridgedyn.cli import main
    from ridgedyn.config import load_config

    args = ["dynamic", "--set", "geometry.n_ridges=2", "--set", "dynamic.duration=1e-4", "--no-progress",
            "--set", "output.figures=false"]
    out = tmp_path / "run"
    out.mkdir()
    cfg = load_config(preset="dynamic", overrides={"geometry.n_ridges": 2, "dynamic.duration": 1e-4,
                                                   "output.figures": False})
    stale = {**ck.checkpoint_key(cfg.hash()), "ridgedyn_version": "0.0.1"}
    ck.save_checkpoint(out / "dynamic.ckpt.npz", key=stale, chunk=1, state=system_state[0], outputs={})
    assert main([*args, "--resume", "-o", str(out)]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.startswith("config error")]
    assert len(err) == 1 and "ridgedyn 0.0.1" in err[0] and "rerun without --resume" in err[0]
    assert not (out / "dynamic.nc").exists()
