"""Helpers of the numba-compiled hot paths, shared by every layer that compiles one.

- :func:`numba_available`: whether numba can be imported (the compiled paths are optional),
- :func:`jit_cached`: ``numba.njit(cache=True)`` with the cache in a folder named after the
  source of every function the compiled one calls (numba itself checks only the compiled
  function's own file),
- :func:`on_disk`: whether numba's disk cache holds machine code of a kernel (a load,
  about 0.05 s, instead of a compile, 4-17 s of CPU),
- :func:`compile_once` and :func:`one_compile_at_a_time`: a kernel compiled by one
  process at a time (a file lock in its cache folder), the others loading it (or, with
  ``compile_once(wait=False)``, going on in Python meanwhile): the report's worker processes
  and its main process need the same kernels within seconds of each other, and on a
  2-core machine two processes compiling the same kernel before either has written the
  cache double its cost (measured: 65 s of CPU of compiles in the first report after an
  install, 33 s of it the same kernels again),
- :func:`table_coefficients`: :meth:`~rlvstab.vehicle.aerodynamics.AeroTable.coefficients`
  on the table's arrays (the cell by ``searchsorted``, then the one formula
  :func:`~rlvstab.vehicle.aerodynamics.bilinear_cell`).

Used by :mod:`rlvstab.missions.booster_kernel` (the closed loop's 6-DOF step),
:mod:`rlvstab.missions.translational_kernel` (the perfect-attitude step) and
:mod:`rlvstab.guidance.convex.follower_kernel` (the convex follower's command); they lived
in the booster kernel until the follower, a lower layer, needed them.
"""

from __future__ import annotations

import contextlib
import hashlib
import inspect
import os
from pathlib import Path

import numpy as np

from rlvstab.vehicle.aerodynamics import bilinear_cell

__all__ = ["numba_available", "source_digest", "jit_cached", "on_disk", "compile_once",
           "one_compile_at_a_time", "table_coefficients"]


def numba_available() -> bool:
    """Whether numba can be imported (the compiled paths are then used)."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def source_digest(functions) -> str:
    """SHA-256 (16 hex digits) of the source files of ``functions`` (a disk cache's key)."""
    digest = hashlib.sha256()
    for path in sorted({inspect.getsourcefile(fn) for fn in functions}):
        digest.update(Path(path).read_bytes())
    return digest.hexdigest()[:16]


def jit_cached(fn, functions):
    """``numba.njit(cache=True)(fn)`` with the cache in a directory named after
    :func:`source_digest` of ``functions`` (every function ``fn`` calls, itself included):
    an edit of a callee (``mass_point``, ``bilinear_cell``...) gets a new cache, not the old
    code.  Falls back to numba's own cache locations where that directory is not
    writable.  Its compiles are :func:`one_compile_at_a_time`."""
    import numba
    from numba.core import config
    saved = config.CACHE_DIR
    config.CACHE_DIR = str(Path(__file__).resolve().parent / "__pycache__"
                           / f"numba-{source_digest(functions)}")
    try:
        return one_compile_at_a_time(numba.njit(cache=True)(fn))
    finally:
        config.CACHE_DIR = saved


def on_disk(dispatcher, sig=None) -> bool:
    """Whether numba's disk cache of ``dispatcher`` (a :func:`jit_cached` kernel) holds
    machine code for its current source and this numba (for the argument types ``sig``,
    if given): a first call then loads it instead of compiling.  ``False`` when that
    cannot be told."""
    try:
        index = dispatcher._cache._cache_file._load_index()
    except Exception:  # noqa: BLE001 - numba's internals moved: assume a compile
        return False
    return bool(index) if sig is None else any(key[0] == tuple(sig) for key in index)


def _signature(args) -> tuple:
    from numba import typeof
    return tuple(typeof(a) for a in args)


@contextlib.contextmanager
def _compile_lock(dispatcher, wait: bool):
    """An exclusive lock (``fcntl.flock``) on a file beside ``dispatcher``'s disk cache:
    yields ``True`` while held (or where no lock can be taken: no ``fcntl``, a read-only
    folder), ``False`` when another process holds it and ``wait`` is false."""
    try:
        import fcntl
        folder = dispatcher._cache._cache_path
        os.makedirs(folder, exist_ok=True)
        fd = os.open(os.path.join(folder, f"{dispatcher.py_func.__name__}.lock"),
                     os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    except Exception:  # noqa: BLE001 - no lock here: compile as numba would
        yield True
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except BlockingIOError:
            yield False                # another process compiles it
            return
        yield True
    finally:
        os.close(fd)                   # releases the lock


def _compile(dispatcher, sig, wait: bool) -> bool:
    """Compile or load ``dispatcher`` for ``sig`` (argument types): loaded when in
    memory or on disk, else compiled under :func:`_compile_lock` (or loaded, when the
    process that held it wrote the cache meanwhile).  ``False``: another process is
    compiling it and ``wait`` is false."""
    compile_ = dispatcher._compile_alone
    if sig in dispatcher.overloads or on_disk(dispatcher, sig):
        compile_(sig)                  # loads (a stale index entry compiles)
        return True
    with _compile_lock(dispatcher, wait) as held:
        if held:
            compile_(sig)              # compiles, or loads the other process's
        return held


def one_compile_at_a_time(dispatcher):
    """Make every compile of ``dispatcher`` (a ``numba.njit(cache=True)`` kernel, from
    any call) wait for another process's compile of the same kernel and load it:
    ``dispatcher.compile`` goes through :func:`_compile` (numba's own is kept as
    ``_compile_alone``).  Returns ``dispatcher``."""
    from numba.core.sigutils import normalize_signature
    dispatcher._compile_alone = dispatcher.compile

    def compile(sig):
        _compile(dispatcher, tuple(normalize_signature(sig)[0]), wait=True)
        return dispatcher._compile_alone(sig)   # in memory now: its entry point

    dispatcher.compile = compile
    return dispatcher


def compile_once(dispatcher, args, wait: bool = True) -> bool:
    """Make ``dispatcher`` (from :func:`jit_cached`) callable on arguments typed like
    ``args`` without two processes compiling it at the same time.

    Already compiled in this process, or in numba's disk cache: loaded, ``True``.  Else
    the process takes an exclusive lock on a file beside the cache, then compiles (numba
    writes the cache) or, if another process compiled it meanwhile, loads it.  With
    ``wait=False`` a lock held by another process returns ``False`` at once: the caller
    goes on with the bit-identical Python path and asks again later.

    Parameters
    ----------
    dispatcher : numba dispatcher
        From :func:`jit_cached` (:func:`one_compile_at_a_time`).
    args : tuple
        Arguments of a call (their numba types make the signature compiled).
    wait : bool
        Wait for another process's compile (``True``) or return ``False``.

    Returns
    -------
    bool
        Whether the kernel is compiled for ``args`` now.
    """
    return _compile(dispatcher, _signature(args), wait)


def table_coefficients(alpha_eff_rad, mach, alpha_grid, mach_grid, alpha_inv, mach_inv, cd, cl,
                       xcp):
    """:meth:`AeroTable.coefficients` on the table's arrays: the cell found with
    ``searchsorted(side="right") - 1`` (``bisect_right - 1``), then :func:`bilinear_cell`."""
    return bilinear_cell(np.searchsorted(alpha_grid, alpha_eff_rad, side="right") - 1,
                         np.searchsorted(mach_grid, mach, side="right") - 1, alpha_eff_rad,
                         mach, alpha_grid, mach_grid, alpha_inv, mach_inv, cd, cl, xcp)
