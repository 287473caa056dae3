"""Checkpoints of dynamic runs: integrator state + outputs so far, written atomically (NumPy ``.npz``).

A checkpoint records the configuration hash it belongs to; loading it for a
different configuration is refused, so ``--resume`` can never splice two runs.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ridgedyn.config import ConfigError
from ridgedyn.files import atomic_write


def save_checkpoint(path: str | Path, *, config_hash: str, chunk: int, state: dict, outputs: dict) -> Path:
    """Write ``state`` (name -> array) and ``outputs`` (name -> array) after ``chunk`` chunks."""
    payload = {"_config_hash": np.array(config_hash), "_chunk": np.array(chunk, np.int64)}
    payload.update({f"state/{k}": np.asarray(v) for k, v in state.items()})
    payload.update({f"out/{k}": np.asarray(v) for k, v in outputs.items()})

    def _w(p: Path):
        with open(p, "wb") as fh:
            np.savez(fh, **payload)

    return atomic_write(path, _w)


def load_checkpoint(path: str | Path, config_hash: str) -> tuple[int, dict, dict]:
    """``(chunk, state, outputs)`` from a checkpoint of the run with ``config_hash``.

    Raises
    ------
    ConfigError
        Missing or unreadable file, or a checkpoint of another configuration.
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"--resume: no checkpoint at {str(p)!r}")
    try:
        with np.load(p, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise ConfigError(f"--resume: checkpoint {str(p)!r} is unreadable: {exc}") from None
    h = str(data.pop("_config_hash"))
    if h != config_hash:
        raise ConfigError(f"--resume: checkpoint {str(p)!r} belongs to config {h}, not to this config {config_hash}")
    chunk = int(data.pop("_chunk"))
    state = {k[6:]: v for k, v in data.items() if k.startswith("state/")}
    outputs = {k[4:]: v for k, v in data.items() if k.startswith("out/")}
    return chunk, state, outputs
