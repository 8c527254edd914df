"""Small I/O helpers: atomic writes (temporary file in the same folder, then rename)."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["atomic_write_text", "atomic_write_bytes", "write_json", "to_jsonable"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically: a reader sees the old file or the new one.

    The file gets the usual mode (``0o666`` less the umask), not the ``0o600`` of the
    temporary file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path


def atomic_write_text(path, text: str) -> Path:
    """Atomic text write (UTF-8)."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def to_jsonable(obj, fallback=None):
    """JSON-ready copy: numpy scalars and arrays as Python values, non-finite floats as
    ``None``, tuples as lists, keys and paths as strings (numeric arrays in one step).

    Parameters
    ----------
    obj : object
        Data to convert (recursively through dicts, lists and tuples).
    fallback : callable, optional
        Applied to objects of any other type (e.g. ``str``); default: left as they are.
    """
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v, fallback) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v, fallback) for v in obj]
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind == "f":
            finite = np.isfinite(obj)
            return obj.tolist() if finite.all() else np.where(finite, obj, None).tolist()
        if obj.dtype.kind in "biu":
            return obj.tolist()
        return [to_jsonable(v, fallback) for v in obj.tolist()]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return fallback(obj) if fallback is not None else obj


def write_json(path, obj, indent: int | None = 1) -> Path:
    """Atomic JSON write of ``obj`` (numpy-aware, :func:`to_jsonable`).

    Parameters
    ----------
    path : path-like
        Destination (its folder is created if needed).
    obj : object
        Data to write.
    indent : int or None
        Indentation; ``None`` writes compact JSON (no spaces: ~10x faster for documents
        made of long arrays).
    """
    seps = (",", ":") if indent is None else None
    text = json.dumps(to_jsonable(obj), indent=indent, separators=seps, allow_nan=False)
    return atomic_write_text(path, text + "\n")
