"""On-disk store of flown missions and other expensive results, keyed on every input and
the code that computed them.

This module only stores: it never decides which simulator runs (that is
:func:`rlvstab.studies.flights.fly`).  A :class:`DiskCache` maps a key built by
:meth:`DiskCache.key` from the inputs themselves (the vehicle's and the mission's data,
the attitude mode, the wind level and seed, the rlvstab version and a fingerprint of its
source code and packaged parameter files) to a
:class:`~rlvstab.missions.results.MissionResult` (:meth:`DiskCache.load`,
:meth:`DiskCache.save`) or to any picklable result (:meth:`DiskCache.load_object`,
:meth:`DiskCache.save_object`: the report's analysis stages and rendered files).  Both are
pickles, so a result read back is the one computed, to the bit.  The folder is
``$RLVSTAB_CACHE`` or ``~/.cache/rlvstab`` (:func:`cache_dir`); entries are written
atomically, so an interrupted run leaves either a complete entry or none.
``RLVSTAB_CACHE=off`` disables the cache.

Computed once: :meth:`DiskCache.get_or_compute` takes an exclusive lock on the entry
(``flock`` on a file in its folder) before computing a missing result, so processes
sharing a cache folder (the report's validation workers and the main process) wait for
the one computing it and read it instead of computing it again.

Size: the entries together stay under ``$RLVSTAB_CACHE_MAX_MB`` megabytes (default
:data:`DEFAULT_MAX_MB`; :func:`cache_max_bytes`).  After each write the least recently
used entries (modification time of the entry folder, refreshed on every hit) are removed
until the total fits; the entry just written is never removed.

Layer: with :mod:`rlvstab.studies` (it stores mission results for the studies).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import pickle
import shutil
from pathlib import Path
from typing import Any

from rlvstab.errors import ConfigError

__all__ = ["DEFAULT_MAX_MB", "cache_dir", "cache_max_bytes", "code_fingerprint", "DiskCache",
           "EntryBusy"]

#: Size limit of the cache folder when ``$RLVSTAB_CACHE_MAX_MB`` is not set, megabytes.
DEFAULT_MAX_MB = 2000.0
_OBJECT_FILE = "object.pkl"
_RESULT_FILE = "result.pkl"
_LOCK_FILE = ".lock"


def cache_dir() -> Path | None:
    """The cache folder, or ``None`` when caching is switched off (``RLVSTAB_CACHE=off``)."""
    env = os.environ.get("RLVSTAB_CACHE")
    if env and env.lower() in ("off", "0", "none", "false"):
        return None
    return Path(env) if env else Path.home() / ".cache" / "rlvstab"


def cache_max_bytes() -> int:
    """The size limit of the cache, bytes, from ``$RLVSTAB_CACHE_MAX_MB`` (default
    :data:`DEFAULT_MAX_MB`); ConfigError for a value that is not a number > 0."""
    text = os.environ.get("RLVSTAB_CACHE_MAX_MB", "").strip()
    if not text:
        return int(DEFAULT_MAX_MB * 1e6)
    try:
        mb = float(text)
    except ValueError:
        mb = float("nan")
    if not mb > 0 or mb == float("inf"):
        raise ConfigError("must be a number of megabytes > 0", key="RLVSTAB_CACHE_MAX_MB",
                          value=text)
    return int(mb * 1e6)


def _entry_bytes(entry: Path) -> int:
    total = 0
    for f in entry.rglob("*"):
        try:
            total += f.stat().st_size if f.is_file() else 0
        except OSError:
            pass
    return total


def code_fingerprint(root: os.PathLike | str | None = None) -> str:
    """Hash of the package's Python sources and TOML files (computed afresh on every call).

    A changed simulator gives a different fingerprint, hence different cache keys; so does
    an edited packaged parameter file (``rlvstab/data/**/*.toml``: the closed loop's
    options, the follower's settings, the gain design ..., which no input hashed by value
    carries).  Every ``*.py`` and ``*.toml`` file under ``root`` (default: the rlvstab
    package) counts, by its path relative to ``root`` and its bytes; other files do not.
    (A directory walk, as ``sorted`` of the ``rglob`` of both patterns gives the same hash
    in ~60 % of its time.)
    """
    root = os.path.realpath(root if root is not None else os.path.dirname(__file__))
    files = []      # (parts of the relative path, path): the order of sorted(rglob(...))
    for folder, subfolders, names in os.walk(root):
        subfolders[:] = [d for d in subfolders if d != "__pycache__"]  # no sources there
        rel = os.path.relpath(folder, root)
        for name in names:
            if name.endswith((".py", ".toml")):
                parts = (name,) if rel == os.curdir else (*rel.split(os.sep), name)
                files.append((parts, os.path.join(folder, name)))
    h = hashlib.sha256()
    for parts, path in sorted(files):
        h.update("/".join(parts).encode())
        with open(path, "rb") as fh:
            h.update(fh.read())
    return h.hexdigest()[:16]


class EntryBusy(RuntimeError):
    """Raised by :meth:`DiskCache.get_or_compute` of a cache made with ``wait=False``
    when another process is computing the entry."""


class DiskCache:
    """Mission results stored in ``folder``, one sub-folder per key.

    Parameters
    ----------
    folder : path-like
        Where entries live (created on the first write).
    wait : bool
        :meth:`get_or_compute` of a missing entry that another process is computing
        waits for it (default) or, ``False``, raises :class:`EntryBusy` (work that can
        be left to that process: the report's flights flown ahead of their blocks);
        only for the outermost entry: what it needs on the way (a recovery plan) is
        waited for.

    Notes
    -----
    The code fingerprint is computed once per store object (on its first key), so a
    long-lived process that edits its sources should create a new store.
    """

    def __init__(self, folder: os.PathLike | str, wait: bool = True):
        self.folder = Path(folder)
        self.wait = bool(wait)
        self._fingerprint: str | None = None
        self._depth = 0  # get_or_compute calls under way (nested entries)

    @classmethod
    def from_env(cls) -> DiskCache | None:
        """The store at :func:`cache_dir`, or ``None`` when the cache is off."""
        folder = cache_dir()
        return None if folder is None else cls(folder)

    @property
    def fingerprint(self) -> str:
        """:func:`code_fingerprint` of the sources, held by this store."""
        if self._fingerprint is None:
            self._fingerprint = code_fingerprint()
        return self._fingerprint

    def key(self, *inputs: Any) -> str:
        """Hash of every input of a result (dataclasses, arrays, numbers, strings), the
        rlvstab version and the code fingerprint."""
        from rlvstab import __version__
        from rlvstab.studies.store import content_key
        return content_key(__version__, self.fingerprint, *inputs)[:32]

    def load(self, key: str):
        """The stored :class:`~rlvstab.missions.results.MissionResult`, or ``None``.

        A missing or damaged entry gives ``None`` (the caller recomputes it).
        """
        from rlvstab.missions.results import MissionResult
        obj = self._read(key, _RESULT_FILE)
        return obj if isinstance(obj, MissionResult) else None

    def save(self, key: str, result) -> None:
        """Store ``result`` (a MissionResult, pickled whole: the trajectory's every column,
        the indicators and metadata as they are) under ``key`` (atomically; a read-only
        folder is ignored)."""
        self._write(key, _RESULT_FILE, result)

    def load_object(self, key: str):
        """The object stored by :meth:`save_object` under ``key``, or ``None`` (missing,
        damaged, or written by code whose classes have changed)."""
        return self._read(key, _OBJECT_FILE)

    def save_object(self, key: str, obj) -> None:
        """Store a picklable ``obj`` under ``key`` (atomically; a read-only folder or an
        object that cannot be pickled is ignored: the next run computes it again)."""
        self._write(key, _OBJECT_FILE, obj)

    def _read(self, key: str, name: str):
        entry = self.folder / key
        try:
            data = (entry / name).read_bytes()
            obj = pickle.loads(data)  # our own cache folder, written by _write
        except Exception:  # noqa: BLE001 - any unreadable entry is a miss
            return None
        self._touch(entry)
        return obj

    def _write(self, key: str, name: str, obj) -> None:
        from rlvstab.io_utils import atomic_write_bytes
        try:
            data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception:  # noqa: BLE001 - unpicklable result: not cached
            return
        try:
            (self.folder / key).mkdir(parents=True, exist_ok=True)
            atomic_write_bytes(self.folder / key / name, data)
        except OSError:
            return  # a read-only home: run without the cache
        self.evict(keep=key)

    @contextlib.contextmanager
    def locked(self, key: str, wait: bool = True):
        """Hold an exclusive lock on entry ``key`` (``flock`` on ``<key>/.lock``; released
        when the block ends or the process dies).  Where no lock can be taken (read-only
        folder, no ``fcntl``) the block runs unlocked.  ``wait=False``: raise
        :class:`EntryBusy` instead of waiting for another holder."""
        try:
            import fcntl
            (self.folder / key).mkdir(parents=True, exist_ok=True)
            fh = open(self.folder / key / _LOCK_FILE, "a+b")  # noqa: SIM115 - held below
        except (ImportError, OSError):
            yield
            return
        try:
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
            except BlockingIOError:
                raise EntryBusy(f"cache entry {key} is being computed by another "
                                "process") from None
            yield
        finally:
            fh.close()  # releases the lock

    def has(self, key: str, result: bool = False) -> bool:
        """Whether entry ``key`` holds a result (``result``: a MissionResult) or object."""
        return (self.folder / key / (_RESULT_FILE if result else _OBJECT_FILE)).is_file()

    def busy(self, key: str) -> bool:
        """Whether another process holds the lock of entry ``key`` (computing it now)."""
        try:
            import fcntl
            with open(self.folder / key / _LOCK_FILE, "rb") as fh:
                try:
                    fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    return True
        except (ImportError, OSError):
            return False
        return False

    def get_or_compute(self, key: str, compute, *, result: bool = False):
        """The entry ``key``, or ``compute()`` stored under it: computed once among the
        processes sharing this folder (the first takes the entry's lock and computes;
        the others wait for it and read its result).

        Parameters
        ----------
        key : str
            From :meth:`key`.
        compute : callable
            ``() -> value`` on a miss.
        result : bool
            The value is a MissionResult (:meth:`load`/:meth:`save`) rather than an
            object (:meth:`load_object`/:meth:`save_object`).

        Raises
        ------
        EntryBusy
            A cache made with ``wait=False``, the entry being computed elsewhere.
        """
        load, save = (self.load, self.save) if result else (self.load_object,
                                                            self.save_object)
        hit = load(key)
        if hit is not None:
            return hit
        with self.locked(key, wait=self.wait or self._depth > 0):
            hit = load(key)
            if hit is not None:
                return hit
            self._depth += 1
            try:
                value = compute()
            finally:
                self._depth -= 1
            save(key, value)
        return value

    @staticmethod
    def _touch(entry: Path) -> None:
        try:
            os.utime(entry)  # last use, for the LRU eviction
        except OSError:
            pass

    def size_bytes(self) -> int:
        """Total size of the entries, bytes."""
        if not self.folder.is_dir():
            return 0
        return sum(_entry_bytes(e) for e in self.folder.iterdir() if e.is_dir())

    def evict(self, max_bytes: int | None = None, keep: str | None = None) -> list:
        """Remove least recently used entries until the total is at most ``max_bytes``
        (default :func:`cache_max_bytes`); ``keep`` is never removed.

        Returns
        -------
        list of str
            The keys removed, oldest first.
        """
        limit = cache_max_bytes() if max_bytes is None else int(max_bytes)
        try:
            entries = [e for e in self.folder.iterdir() if e.is_dir()]
            stamped = sorted((e.stat().st_mtime, e.name, _entry_bytes(e)) for e in entries)
        except OSError:
            return []
        total = sum(b for _, _, b in stamped)
        removed = []
        for _, name, size in stamped:
            if total <= limit:
                break
            if name == keep:
                continue
            shutil.rmtree(self.folder / name, ignore_errors=True)
            total -= size
            removed.append(name)
        return removed
