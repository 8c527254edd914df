"""Environment models: standard atmosphere, gravity field and wind (paper Sec. II.A-II.B).

Sub-modules (imported explicitly, so that ``import rlvstab.environment`` stays cheap):

- :mod:`rlvstab.environment.atmosphere` -- US Standard Atmosphere 1976 (``ussa1976``) and
  the pre-computed :class:`~rlvstab.environment.atmosphere.AtmosphereTable` for the hot path.
- :mod:`rlvstab.environment.gravity` -- EGM2008 spherical harmonics to degree/order 120
  (Eq. 5), the J2 field and a point mass.
- :mod:`rlvstab.environment.wind` -- horizontal wind components (north, east) fed to
  Eq. (6): none, constant, altitude profile and Dryden gusts (MIL-F-8785C / MIL-HDBK-1797),
  the last in :mod:`rlvstab.environment.dryden`.
"""

from __future__ import annotations

__all__ = ["atmosphere", "dryden", "gravity", "wind"]
