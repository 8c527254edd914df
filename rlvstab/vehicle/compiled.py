"""Helpers of the numba-compiled hot paths, shared by every layer that compiles one.

- :func:`numba_available`: whether numba can be imported (the compiled paths are optional),
- :func:`jit_cached`: ``numba.njit(cache=True)`` with the cache in a folder named after the
  source of every function the compiled one calls (numba itself checks only the compiled
  function's own file),
- :func:`table_coefficients`: :meth:`~rlvstab.vehicle.aerodynamics.AeroTable.coefficients`
  on the table's arrays (the cell by ``searchsorted``, then the one formula
  :func:`~rlvstab.vehicle.aerodynamics.bilinear_cell`).

Used by :mod:`rlvstab.missions.booster_kernel` (the closed loop's 6-DOF step),
:mod:`rlvstab.missions.translational_kernel` (the perfect-attitude step) and
:mod:`rlvstab.guidance.convex.follower_kernel` (the convex follower's command); they lived
in the booster kernel until the follower, a lower layer, needed them.
"""

from __future__ import annotations

import hashlib
import inspect
from pathlib import Path

import numpy as np

from rlvstab.vehicle.aerodynamics import bilinear_cell

__all__ = ["numba_available", "source_digest", "jit_cached", "table_coefficients"]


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
    writable."""
    import numba
    from numba.core import config
    saved = config.CACHE_DIR
    config.CACHE_DIR = str(Path(__file__).resolve().parent / "__pycache__"
                           / f"numba-{source_digest(functions)}")
    try:
        return numba.njit(cache=True)(fn)
    finally:
        config.CACHE_DIR = saved


def table_coefficients(alpha_eff_rad, mach, alpha_grid, mach_grid, alpha_inv, mach_inv, cd, cl,
                       xcp):
    """:meth:`AeroTable.coefficients` on the table's arrays: the cell found with
    ``searchsorted(side="right") - 1`` (``bisect_right - 1``), then :func:`bilinear_cell`."""
    return bilinear_cell(np.searchsorted(alpha_grid, alpha_eff_rad, side="right") - 1,
                         np.searchsorted(mach_grid, mach, side="right") - 1, alpha_eff_rad,
                         mach, alpha_grid, mach_grid, alpha_inv, mach_inv, cd, cl, xcp)
