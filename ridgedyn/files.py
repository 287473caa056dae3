"""Files: provenance, the cache folder, atomic writes (JSON, CSV, any writer callback), output-directory checks, the CSV reader.

Every file is written to a temporary name in its destination folder and then
renamed into place (``os.replace`` is atomic on POSIX), so a crash never
leaves a half-written file under the final name.
"""
from __future__ import annotations

import contextlib
import datetime as _dt
import functools
import json
import os
import platform
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ridgedyn._version import __version__
from ridgedyn.errors import OutputError  # noqa: F401 (re-exported)


def provenance(config=None, **extra: Any) -> dict[str, str]:
    """Attributes recorded in every output file.

    Returns
    -------
    dict
        ``ridgedyn_version``, ``created`` (UTC ISO 8601), ``python``,
        ``platform`` and, given a config, ``config`` (full resolved JSON), ``config_hash`` and
        ``preset`` (the preset the values were resolved from, ``"none"`` for the built-in
        defaults); plus ``extra`` (stringified).
    """
    out = {
        "ridgedyn_version": __version__,
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "platform": platform.platform(),
    }
    if config is not None:
        out["config"] = config.to_json()
        out["config_hash"] = config.hash()
        out["preset"] = getattr(config, "preset", "") or "none"
    out.update({k: str(v) for k, v in extra.items()})
    return out


@functools.lru_cache(maxsize=1)
def source_hash() -> str:
    """SHA-256 prefix (16 hex digits) of every ``.py`` file of the installed ``ridgedyn`` package.

    Names (relative to the package folder) and contents are hashed in sorted order, so two
    installs hash alike exactly when their sources are the same. In an editable or source
    install this changes with every edit, where :data:`ridgedyn.__version__` does not.
    Computed once per process.
    """
    import hashlib

    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def cache_root() -> Path:
    """The folder of ridgedyn's on-disk caches: ``$RIDGEDYN_CACHE_DIR``, or ``~/.cache/ridgedyn`` when it is unset.

    The modal solver keeps its modes under ``modal/``, the command line its compiled JAX programs under ``xla/``.
    """
    return Path(os.environ.get("RIDGEDYN_CACHE_DIR") or os.path.join(os.path.expanduser("~"), ".cache", "ridgedyn"))


def ensure_output_dir(path: str | Path, min_free_bytes: int = 0) -> Path:
    """Create ``path`` if needed and check it is writable (before a run starts).

    ``min_free_bytes`` > 0 also checks the free space of its file system, so a
    full disk is reported before the run rather than when its output is written.
    """
    import shutil

    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=p, prefix=".probe-"):
            pass
        free = shutil.disk_usage(p).free if min_free_bytes > 0 else None
    except OSError as exc:
        raise OutputError(f"output directory {str(p)!r} is not writable: {exc.strerror or exc}") from None
    if free is not None and free < min_free_bytes:
        raise OutputError(f"output directory {str(p)!r} has {free / 2**20:.1f} MiB free, "
                          f"the run needs about {min_free_bytes / 2**20:.1f} MiB")
    return p


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` and rename the result onto ``path`` atomically.

    On any failure the temporary file is removed and the final name untouched. A SIGINT
    arriving during the write is held until the file is in place (:func:`ridgedyn.interrupts.deferred`).
    """
    from ridgedyn.interrupts import deferred

    with deferred():
        return _atomic_write(Path(path), write)


_UMASK_LOCK = threading.Lock()


def _umask() -> int:
    """The process's umask (read by setting and restoring it, under a lock)."""
    with _UMASK_LOCK:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def _atomic_write(path: Path, write: Callable[[Path], None]) -> Path:
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:  # missing / unwritable folder, full disk: say so, no traceback
        raise OutputError(f"could not write {str(path)!r}: {exc.strerror or exc}") from None
    os.close(fd)
    tmp = Path(tmp)
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600: give the file the mode any new file gets
        write(tmp)
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OSError):
            raise OutputError(f"could not write {str(path)!r}: {exc.strerror or exc}") from None
        raise
    return path


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        x = float(x)
        return x if np.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def write_json(path: str | Path, data: dict, config=None) -> Path:
    """Atomically write ``data`` (plus a ``provenance`` entry) as indented JSON; NaN/inf become null."""
    payload = dict(_jsonable(data))
    payload["provenance"] = provenance(config)
    text = json.dumps(payload, indent=2, sort_keys=False)
    return atomic_write(path, lambda p: p.write_text(text))


def write_csv(path: str | Path, columns: dict[str, np.ndarray], header_note: str = "") -> Path:
    """Atomically write equal-length columns as CSV with a header row (SI units in the names)."""
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    header = ",".join(names)

    def _w(p: Path):
        with open(p, "w") as fh:
            if header_note:
                for line in header_note.splitlines():
                    fh.write(f"# {line}\n")
            np.savetxt(fh, data, delimiter=",", header=header, comments="")

    return atomic_write(path, _w)


@dataclass(frozen=True)
class CSVTable:
    """Numeric rows of a CSV file (:func:`read_csv`).

    Attributes
    ----------
    data : ndarray, shape (n_rows, n_columns)
        The values; an empty cell is NaN (so that callers refuse or fill it, naming the row).
    lines : ndarray of int, shape (n_rows,)
        1-based line number of each row in the file, for messages.
    header : tuple of str
        Cells of the last non-numeric line before the first numeric row (empty when there is none).
    empty : ndarray of bool, shape (n_rows, n_columns)
        Where a cell was empty.
    width : int
        The most cells a numeric row has (its columns beyond ``n_columns`` are not read).
    """

    data: np.ndarray
    lines: np.ndarray
    header: tuple
    empty: np.ndarray
    width: int = 0

    def first_nonfinite(self, column: int) -> tuple[int, str] | None:
        """``(line, text)`` of the first row whose ``column`` is NaN/inf/empty, or None."""
        bad = np.nonzero(~np.isfinite(self.data[:, column]))[0]
        if not bad.size:
            return None
        v = self.data[bad[0], column]
        return int(self.lines[bad[0]]), ("an empty cell" if self.empty[bad[0], column] else repr(float(v)))


def read_csv(path: str | Path, columns: int, error: type[Exception], label: str) -> CSVTable:
    """Read the numeric columns of a small CSV file: the package's one CSV reader.

    Lines that are blank or start with ``#`` are skipped; non-numeric lines before the first numeric
    row are a header; cells are separated by ``,`` (or ``;``); the first ``columns`` cells of each row
    are read (``nan``/``inf`` are numbers; an empty cell is NaN). Anything else raises ``error`` with a
    one-line message that starts with ``label`` and names the line.

    Parameters
    ----------
    path : path
    columns : int
        Number of leading columns every row must have.
    error : exception class
        Raised on bad input (e.g. :class:`ridgedyn.errors.ConfigError` for a configured file).
    label : str
        How messages name the file, e.g. ``"surface.file 'p.csv'"``.

    Returns
    -------
    CSVTable
    """
    p = Path(path)
    if not str(path) or not p.is_file():
        raise error(f"{label} does not exist or is not a file")
    try:
        text = p.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{label} is not a text (UTF-8) CSV file") from None
    except OSError as exc:
        raise error(f"{label} cannot be read: {exc.strerror or exc}") from None
    rows, lines, empty = [], [], []
    width = 0
    header: tuple = ()
    for no, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        cells = [c.strip() for c in s.replace(";", ",").split(",")]
        if len(cells) < columns:
            if not rows:  # a one-cell title line before the data
                header = tuple(cells)
                continue
            raise error(f"{label}: line {no} has {len(cells)} column(s), expected {columns}: {s[:40]!r}")
        vals, gaps = [], []
        try:
            for c in cells[:columns]:
                gaps.append(c == "")
                vals.append(float("nan") if c == "" else float(c))
        except ValueError:
            if not rows and not all(gaps):
                header = tuple(cells)
                continue
            raise error(f"{label}: line {no} is not numeric: {s[:40]!r}") from None
        rows.append(vals)
        lines.append(no)
        empty.append(gaps)
        width = max(width, len(cells))
    if not rows:
        raise error(f"{label} holds no numeric rows of {columns} columns")
    return CSVTable(np.asarray(rows, dtype=float), np.asarray(lines, dtype=np.int64), header,
                    np.asarray(empty, dtype=bool), width)
