"""An explicit memo of expensive results, keyed on everything they depend on.

A :class:`Store` replaces module-level caches: the caller creates one (or none) and passes
it to the studies; two stores never share entries, so a result can never depend on which
computation a process happened to run first.  Keys are content hashes built by
:func:`content_key` from the inputs themselves (a vehicle's parameters, a mission's
definition, a schedule's arrays), never from ``id()``.

A store given a :class:`~rlvstab.cache.DiskCache` also keeps the kinds of
:data:`PERSISTED_KINDS` (recovery plans, gain schedules, the convex law's first plan) on
disk, keyed on the same content and the code fingerprint: processes sharing the cache
folder (the report's validation workers) compute each of them once
(:meth:`~rlvstab.cache.DiskCache.get_or_compute`) and read the others' results, which are
pickles of the computed ones (bit-identical).
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
from collections.abc import Mapping
from typing import Any, Callable

import numpy as np

__all__ = ["Store", "content_key", "PERSISTED_KINDS"]

#: Kinds of entries a store with a disk cache keeps on disk (the expensive ones; cheap
#: entries such as trim limits stay in memory).
PERSISTED_KINDS = frozenset({"recovery-plan", "closed-loop-pad", "schedule-perfect",
                             "schedule-iterated", "convex-first-plan"})


def _feed(h, obj: Any) -> None:
    """Feed a canonical byte form of ``obj`` into the hash ``h`` (recursive)."""
    if obj is None or isinstance(obj, (bool, str)):
        h.update(repr(obj).encode())
    elif isinstance(obj, (int, np.integer)):
        h.update(b"i" + repr(int(obj)).encode())
    elif isinstance(obj, (float, np.floating)):
        f = float(obj)
        h.update(b"f" + (f.hex() if math.isfinite(f) else repr(f)).encode())
    elif isinstance(obj, np.ndarray):
        h.update(b"a" + str(obj.shape).encode() + str(obj.dtype).encode())
        h.update(np.ascontiguousarray(obj).tobytes())
    elif isinstance(obj, Mapping):
        h.update(b"{")
        for k in sorted(obj, key=repr):
            _feed(h, k)
            _feed(h, obj[k])
        h.update(b"}")
    elif isinstance(obj, (list, tuple)):
        h.update(b"(")
        for v in obj:
            _feed(h, v)
        h.update(b")")
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        h.update(type(obj).__qualname__.encode())
        for f in dataclasses.fields(obj):
            _feed(h, f.name)
            _feed(h, getattr(obj, f.name))
    elif hasattr(obj, "content_key"):
        h.update(str(obj.content_key()).encode())
    elif isinstance(obj, os.PathLike):
        h.update(b"p" + os.fspath(obj).encode())
    else:
        raise TypeError(f"content_key: cannot hash an object of type {type(obj).__name__}; "
                        "give it a content_key() method")


def content_key(*parts: Any) -> str:
    """Hex sha256 of the contents of ``parts`` (dataclasses, arrays, numbers, strings).

    Equal contents give equal keys whatever the object identities; a changed number
    anywhere (a dispersed dry mass, a gain) gives a different key.
    """
    h = hashlib.sha256()
    for p in parts:
        _feed(h, p)
        h.update(b"|")
    return h.hexdigest()


class Store:
    """Memo of expensive results, keyed on :func:`content_key` of their inputs.

    Parameters
    ----------
    enabled : bool
        ``False`` gives a store that computes every time (no memo).
    disk : DiskCache, optional
        Where the entries of the ``persist`` kinds are also kept (read before computing,
        written after; computed once among the processes sharing its folder).  It is
        not pickled with the store: a copy sent to another process is memory-only.
    persist : iterable of str, optional
        The kinds kept on ``disk`` (default :data:`PERSISTED_KINDS`).
    """

    def __init__(self, enabled: bool = True, disk=None, persist=None):
        self.enabled = bool(enabled)
        self._entries: dict[tuple[str, str], Any] = {}
        self.hits = 0
        self.misses = 0
        self.disk = disk
        self.persist = PERSISTED_KINDS if persist is None else frozenset(persist)

    def __getstate__(self):
        state = dict(self.__dict__)
        state["disk"] = None  # the disk cache is the sender's; a copy is memory-only
        return state

    def get(self, kind: str, key_parts: tuple, compute: Callable[[], Any]) -> Any:
        """The result of ``compute()`` for these inputs, computed once per store.

        Parameters
        ----------
        kind : str
            What is stored (``"schedule"``, ``"pad"``, ...), part of the key.
        key_parts : tuple
            Everything the result depends on (passed to :func:`content_key`).
        compute : callable
            ``() -> result`` on a miss.
        """
        if not self.enabled:
            return compute()
        key = (kind, content_key(*key_parts))
        if key in self._entries:
            self.hits += 1
            return self._entries[key]
        self.misses += 1
        if self.disk is not None and kind in self.persist:
            disk_key = self.disk.key("store", kind, key[1])
            value = self.disk.get_or_compute(disk_key, lambda: (compute(),))[0]
        else:
            value = compute()
        self._entries[key] = value
        return value

    def __len__(self) -> int:
        return len(self._entries)

    def clear(self) -> None:
        """Forget every entry."""
        self._entries.clear()
