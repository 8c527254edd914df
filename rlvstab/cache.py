"""On-disk store of flown missions, keyed on every input and the code that flew them.

This module only stores: it never decides which simulator runs (that is
:func:`rlvstab.studies.flights.fly`).  A :class:`DiskCache` maps a key built by
:meth:`DiskCache.key` from the inputs themselves (the vehicle's and the mission's data,
the attitude mode, the wind level and seed, the rlvstab version and a fingerprint of its
source code) to a :class:`~rlvstab.missions.results.MissionResult`.  The folder is
``$RLVSTAB_CACHE`` or ``~/.cache/rlvstab`` (:func:`cache_dir`); entries are written
atomically, so an interrupted run leaves either a complete entry or none.
``RLVSTAB_CACHE=off`` disables the cache.

Layer: with :mod:`rlvstab.studies` (it stores mission results for the studies).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

__all__ = ["cache_dir", "code_fingerprint", "DiskCache"]


def cache_dir() -> Path | None:
    """The cache folder, or ``None`` when caching is switched off (``RLVSTAB_CACHE=off``)."""
    env = os.environ.get("RLVSTAB_CACHE")
    if env and env.lower() in ("off", "0", "none", "false"):
        return None
    return Path(env) if env else Path.home() / ".cache" / "rlvstab"


def code_fingerprint() -> str:
    """Hash of the package's Python sources (computed afresh on every call).

    A changed simulator gives a different fingerprint, hence different cache keys.
    """
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


class DiskCache:
    """Mission results stored in ``folder``, one sub-folder per key.

    Parameters
    ----------
    folder : path-like
        Where entries live (created on the first write).

    Notes
    -----
    The code fingerprint is computed once per store object (on its first key), so a
    long-lived process that edits its sources should create a new store.
    """

    def __init__(self, folder: os.PathLike | str):
        self.folder = Path(folder)
        self._fingerprint: str | None = None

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
        from rlvstab.sim.trajectory import Trajectory
        entry = self.folder / key
        meta_file, csv_file = entry / "result.json", entry / "trajectory.csv"
        if not (meta_file.exists() and csv_file.exists()):
            return None
        try:
            doc = json.loads(meta_file.read_text())
            traj = Trajectory.from_csv(csv_file)
            return MissionResult(trajectory=traj, indicators=doc["indicators"],
                                 pad=doc["pad"], meta=doc["meta"])
        except (OSError, ValueError, KeyError):
            return None

    def save(self, key: str, result) -> None:
        """Store ``result`` under ``key`` (atomically; a read-only folder is ignored)."""
        from rlvstab.io_utils import write_json
        entry = self.folder / key
        try:
            entry.mkdir(parents=True, exist_ok=True)
            result.trajectory.to_csv(entry / "trajectory.csv")
            write_json(entry / "result.json", {"indicators": result.indicators,
                                               "pad": result.pad, "meta": result.meta})
        except OSError:
            pass  # a read-only home: run without the cache
