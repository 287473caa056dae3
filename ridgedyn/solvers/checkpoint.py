"""Checkpoints of dynamic runs: the solver state (any pytree) and the outputs so far, in one atomic file.

A checkpoint is a NumPy ``.npz`` archive written with :func:`ridgedyn.files.atomic_write`:

- ``state``: the solver state serialised by :func:`equinox.tree_serialise_leaves` (uint8 bytes);
  it is read back into a *like-shaped template*, the solver's own initial state, with
  :func:`equinox.tree_deserialise_leaves`. No field list is kept here: any equinox state pytree
  (the explicit integrator's ``State``, a modal solver's state, extra internal variables) works.
- ``out/<name>``: the sampled outputs so far (name -> array, shapes grow with the run).
- ``_meta``: JSON with the chunk count and the *key* (:func:`checkpoint_key`): the configuration
  hash, the package version and the hash of the package sources (:func:`ridgedyn.files.source_hash`),
  plus the state's tree structure and leaf shapes.

Loading refuses, with one line naming both keys, a checkpoint of another configuration, another
ridgedyn version or other sources, or one whose state does not fit the template, so ``--resume``
can never splice two runs or two solver versions.
"""
from __future__ import annotations

import io
import json
from pathlib import Path

import equinox as eqx
import jax
import numpy as np

from ridgedyn._version import __version__
from ridgedyn.errors import ConfigError
from ridgedyn.files import atomic_write, source_hash

#: Format of the ``_meta`` record (bumped when the layout of the file changes).
FORMAT = 2


def checkpoint_key(config_hash: str) -> dict[str, str]:
    """What a checkpoint must match to be resumed: config hash, ridgedyn version, source hash."""
    return {"config_hash": str(config_hash), "ridgedyn_version": __version__, "source_hash": source_hash()}


def _describe(key: dict) -> str:
    return f"config {key.get('config_hash')}, ridgedyn {key.get('ridgedyn_version')} (sources {key.get('source_hash')})"


def _layout(state) -> dict:
    leaves, tree = jax.tree_util.tree_flatten(state)
    return {"tree": str(tree), "leaves": [[list(np.shape(x)), np.asarray(x).dtype.str] for x in leaves]}


def save_checkpoint(path: str | Path, *, key: dict, chunk: int, state, outputs: dict, extra: dict | None = None) -> Path:
    """Write ``state`` (a pytree of arrays) and ``outputs`` (name -> array) after ``chunk`` chunks, atomically.

    Parameters
    ----------
    path : path
        The checkpoint file (``.npz``).
    key : dict
        :func:`checkpoint_key` of the run.
    chunk : int
        Chunks completed.
    state : pytree
        The solver state (e.g. an ``equinox.Module``).
    outputs : dict of str -> ndarray
        Outputs sampled so far.
    extra : dict, optional
        JSON-able facts the solver needs to rebuild a template of ``state`` on resume
        (:func:`checkpoint_extra`).
    """
    buf = io.BytesIO()
    eqx.tree_serialise_leaves(buf, state)
    meta = {"format": FORMAT, "chunk": int(chunk), "key": dict(key), "state_layout": _layout(state),
            "extra": dict(extra or {})}
    payload = {"_meta": np.array(json.dumps(meta)), "state": np.frombuffer(buf.getvalue(), dtype=np.uint8)}
    payload.update({f"out/{k}": np.asarray(v) for k, v in outputs.items()})

    def _w(p: Path):
        with open(p, "wb") as fh:
            np.savez(fh, **payload)

    return atomic_write(path, _w)


def checkpoint_extra(path: str | Path) -> dict:
    """The ``extra`` facts saved with the checkpoint at ``path``; ``{}`` when it has none or cannot be read (then
    :func:`load_checkpoint` says why)."""
    try:
        with np.load(Path(path), allow_pickle=False) as z:
            return dict(json.loads(str(z["_meta"])).get("extra", {}))
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return {}


def load_checkpoint(path: str | Path, key: dict, like) -> tuple[int, object, dict]:
    """``(chunk, state, outputs)`` from the checkpoint at ``path``, if it matches ``key`` and ``like``.

    Parameters
    ----------
    path : path
    key : dict
        :func:`checkpoint_key` of the run to resume.
    like : pytree
        Template of the state (the solver's initial state): same structure, shapes and dtypes.

    Raises
    ------
    ConfigError
        Missing or unreadable file; a checkpoint of another configuration, ridgedyn version or
        source tree; a state that does not fit ``like``.
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"--resume: no checkpoint at {str(p)!r}")
    try:
        with np.load(p, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
        meta = json.loads(str(data.pop("_meta")))
        stored = dict(meta["key"])
        chunk = int(meta["chunk"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"--resume: checkpoint {str(p)!r} is unreadable or of an older format "
                          f"({type(exc).__name__}); rerun without --resume") from None
    if stored != dict(key):
        raise ConfigError(f"--resume: checkpoint {str(p)!r} belongs to {_describe(stored)}, not to this run's "
                          f"{_describe(key)}; rerun without --resume")
    if meta.get("state_layout") != _layout(like):
        raise ConfigError(f"--resume: checkpoint {str(p)!r} holds a solver state of another structure than this "
                          f"solver's; rerun without --resume")
    try:
        state = eqx.tree_deserialise_leaves(io.BytesIO(data.pop("state").tobytes()), like)
    except Exception as exc:  # truncated bytes etc.: equinox/numpy raise various types
        raise ConfigError(f"--resume: the state in checkpoint {str(p)!r} is unreadable ({type(exc).__name__}); "
                          f"rerun without --resume") from None
    outputs = {k[4:]: v for k, v in data.items() if k.startswith("out/")}
    return chunk, state, outputs
