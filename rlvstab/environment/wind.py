"""Horizontal wind: north and east components of the air-mass velocity (input to Eq. 6).

Every model has ``wind_ne(t_s, altitude_m, airspeed_mps) -> (w_north_mps, w_east_mps)``
(plain floats, the velocity the air moves *towards*) and ``reset()``.  The simulation maps
the pair into the launch-pad frame with Eq. (6) and into ECEF with ``C_e_l``.

- :class:`NoWind` -- calm air.
- :class:`ConstantWind` -- a fixed north/east wind.
- :class:`ProfileWind` -- north/east components tabulated against altitude, linear
  interpolation, end values held outside the table.
- :class:`DrydenWind` -- Dryden gusts (MIL-F-8785C Sec. 3.7, MIL-HDBK-1797 App. A),
  seeded, scheduled with altitude and airspeed.
- :class:`CombinedWind` -- the sum of several models (e.g. a profile plus gusts).

:func:`dryden_series` generates a gust record at a fixed altitude and airspeed and
:func:`dryden_parameters` returns the intensities and scale lengths used.

The Dryden model and its modelling choices are :mod:`rlvstab.environment.dryden`; its
names are re-exported here.
"""

from __future__ import annotations

import bisect

import numpy as np

from rlvstab.environment.checks import finite_float as _finite_float
from rlvstab.environment.dryden import (
    DRYDEN_LEVELS,
    HIGH_ALTITUDE_SIGMA_FPS,
    DrydenWind,
    dryden_parameters,
    dryden_series,
)
from rlvstab.errors import ConfigError

__all__ = [
    "DRYDEN_LEVELS",
    "HIGH_ALTITUDE_SIGMA_FPS",
    "NoWind",
    "ConstantWind",
    "ProfileWind",
    "DrydenWind",
    "CombinedWind",
    "dryden_parameters",
    "dryden_series",
]


# ----------------------------------------------------------------------------------------
# deterministic winds
# ----------------------------------------------------------------------------------------
class NoWind:
    """Calm air: ``(0, 0)`` everywhere."""

    def wind_ne(self, t_s: float, altitude_m: float, airspeed_mps: float
                ) -> tuple[float, float]:
        """North and east wind, m/s (always zero)."""
        return 0.0, 0.0

    def reset(self) -> None:
        """Nothing to reset."""

    def __repr__(self) -> str:
        return "NoWind()"


class ConstantWind:
    """A fixed wind: the air moves towards north at ``north_mps`` and east at ``east_mps``.

    Raises
    ------
    ConfigError
        If a component is not finite.
    """

    def __init__(self, north_mps: float, east_mps: float):
        self.north_mps = _finite_float(north_mps, "wind.north_mps")
        self.east_mps = _finite_float(east_mps, "wind.east_mps")

    def wind_ne(self, t_s: float, altitude_m: float, airspeed_mps: float
                ) -> tuple[float, float]:
        """North and east wind, m/s."""
        return self.north_mps, self.east_mps

    def reset(self) -> None:
        """Nothing to reset."""

    def __repr__(self) -> str:
        return f"ConstantWind(north_mps={self.north_mps}, east_mps={self.east_mps})"


class ProfileWind:
    """North/east wind tabulated against altitude, linearly interpolated.

    Parameters
    ----------
    altitude_m : array_like
        Strictly increasing altitudes, m (at least one).
    north_mps, east_mps : array_like
        Components at those altitudes, m/s (the air moves towards north / east).

    Outside the table the end values are held.

    Raises
    ------
    ConfigError
        If the arrays are empty, of different lengths, not finite, or the altitudes are not
        strictly increasing.
    """

    def __init__(self, altitude_m, north_mps, east_mps):
        arrays = {}
        for key, value in (("altitude_m", altitude_m), ("north_mps", north_mps),
                           ("east_mps", east_mps)):
            try:
                a = np.asarray(value, dtype=float).ravel()
            except (TypeError, ValueError):
                raise ConfigError("must be a list of numbers", key=f"wind.{key}",
                                  value=value) from None
            if a.size == 0:
                raise ConfigError("must hold at least one value", key=f"wind.{key}")
            if not np.all(np.isfinite(a)):
                raise ConfigError("values must be finite", key=f"wind.{key}",
                                  value=a[~np.isfinite(a)][0])
            arrays[key] = a
        n = arrays["altitude_m"].size
        for key in ("north_mps", "east_mps"):
            if arrays[key].size != n:
                raise ConfigError(f"must have as many values as altitude_m ({n})",
                                  key=f"wind.{key}", value=arrays[key].size)
        steps = np.diff(arrays["altitude_m"])
        if np.any(steps <= 0.0):
            i = int(np.argmax(steps <= 0.0))
            raise ConfigError("altitudes must be strictly increasing", key="wind.altitude_m",
                              value=arrays["altitude_m"][i + 1])
        self.altitude_m = arrays["altitude_m"]
        self.north_mps = arrays["north_mps"]
        self.east_mps = arrays["east_mps"]
        self._z = self.altitude_m.tolist()
        self._n = self.north_mps.tolist()
        self._e = self.east_mps.tolist()

    def wind_ne(self, t_s: float, altitude_m: float, airspeed_mps: float
                ) -> tuple[float, float]:
        """North and east wind at ``altitude_m``, m/s (plain floats)."""
        z = self._z
        i = bisect.bisect_right(z, altitude_m)
        if i == 0:
            return self._n[0], self._e[0]
        if i == len(z):
            return self._n[-1], self._e[-1]
        f = (altitude_m - z[i - 1]) / (z[i] - z[i - 1])
        n, e = self._n, self._e
        return n[i - 1] + f * (n[i] - n[i - 1]), e[i - 1] + f * (e[i] - e[i - 1])

    def wind_ne_array(self, altitude_m) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised profile: north and east wind at an array of altitudes, m/s."""
        z = np.asarray(altitude_m, dtype=float)
        return (np.interp(z, self.altitude_m, self.north_mps),
                np.interp(z, self.altitude_m, self.east_mps))

    def reset(self) -> None:
        """Nothing to reset."""

    def __repr__(self) -> str:
        return f"ProfileWind({self.altitude_m.size} altitudes)"


class CombinedWind:
    """Sum of several wind models (e.g. ``ProfileWind`` mean wind plus ``DrydenWind``)."""

    def __init__(self, *models):
        for m in models:
            if not callable(getattr(m, "wind_ne", None)):
                raise ConfigError("every component must have a wind_ne() method",
                                  key="wind", value=m)
        self.models = tuple(models)

    def wind_ne(self, t_s: float, altitude_m: float, airspeed_mps: float
                ) -> tuple[float, float]:
        """Sum of the components' north and east winds, m/s."""
        n = e = 0.0
        for m in self.models:
            dn, de = m.wind_ne(t_s, altitude_m, airspeed_mps)
            n += dn
            e += de
        return n, e

    def reset(self) -> None:
        """Reset every component."""
        for m in self.models:
            m.reset()

    def __repr__(self) -> str:
        return f"CombinedWind{self.models!r}"
