"""US Standard Atmosphere 1976: density, pressure, temperature and speed of sound.

Two interfaces:

- :func:`ussa1976` -- exact model, vectorised (numpy), for analysis and for building tables.
- :class:`AtmosphereTable` -- the same model pre-computed on a fine altitude grid, with a
  fast scalar lookup :meth:`AtmosphereTable.density_sound` (plain Python floats, well under
  a microsecond) for the simulation hot path, and a vectorised :meth:`~AtmosphereTable.
  properties`.  :func:`default_table` returns a cached module-level table.

Altitude is **geometric** altitude above mean sea level, m (the 1976 tables' ``Z``).

Model by altitude band
----------------------
``-5 km <= Z <= 81 km``
    The `ambiance <https://pypi.org/project/ambiance/>`_ package (ICAO 1993 standard
    atmosphere, identical to the US Standard Atmosphere 1976 in this range; COESA,
    *U.S. Standard Atmosphere, 1976*, NOAA-S/T 76-1562, NASA-TM-X-74335, 1976).
``81 km < Z <= 86 km``
    The 1976 layer equations continued from ambiance's state at 81 km: the seventh layer
    (geopotential 71 to 84.852 km') has the molecular-scale temperature lapse rate
    ``L = -2.0 K/km'``, ``T = T81 + L (H - H81)`` and ``p = p81 (T / T81)^(-g0 / (R L))``,
    ``rho = p / (R T)``, ``a = sqrt(gamma R T)``, with ``H = r0 Z / (r0 + Z)``
    (``r0 = 6 356 766 m``).  The mean molecular weight is held at its sea-level value,
    so ``T`` here is the molecular-scale temperature ``T_M``; the tabulated kinetic
    temperature differs by ``M/M0 - 1 <= 4.2e-4`` (0.08 K at 86 km), density and pressure
    are unaffected (they depend on ``T_M`` only).  Continuous in value at 81 km.
``Z > 86 km``
    Isothermal extension at ``T86 = 186.946 K``: ``p = p86 exp(-g0 (H - H86) / (R T86))``
    (the hydrostatic equation with the local scale height ``R T86 / g(Z)``, written in
    geopotential altitude), ``rho = p / (R T86)``, speed of sound held at ``a(86 km)``.
    Density stays positive and strictly decreasing.  This is a modelling choice, *not*
    the 1976 thermosphere (whose temperature rises again above 91 km): against the 1976
    tabulated density it is within 0.1 % at 90 km, 3.4 % high at 100 km and 24 % low at
    120 km (3.417e-6, 5.797e-7, 1.696e-8 kg/m^3 against 3.416e-6, 5.604e-7, 2.222e-8).
    The booster's apogee is about 75 km, so it only matters for off-nominal cases.
``Z < -5 km``
    Clamped to -5 km (the bottom of ambiance's range).  A vehicle below the ground is
    detected by the simulation, not here.

Non-finite altitudes raise :class:`~rlvstab.errors.ConfigError`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from rlvstab.errors import ConfigError

__all__ = [
    "AtmosphereProperties",
    "ussa1976",
    "AtmosphereTable",
    "grid_density_sound",
    "isothermal_top",
    "default_table",
    "Z_MIN_M",
    "Z_AMBIANCE_MAX_M",
    "Z_LAYERS_MAX_M",
]

# --- Constants of the 1976 standard (COESA 1976, Table 2; identical in ambiance) ----------
G0_MPS2 = 9.80665                 # standard gravity, m/s^2
R_AIR_JPKGK = 287.05287           # specific gas constant of air (R* / M0), J/(kg K)
GAMMA_AIR = 1.4                   # ratio of specific heats
R0_M = 6_356_766.0                # effective Earth radius for geopotential altitude, m
LAPSE_71_TO_84KM_KPM = -2.0e-3    # molecular-scale temperature gradient, layer 7, K/m'

Z_MIN_M = -5_000.0                # below this the altitude is clamped
Z_AMBIANCE_MAX_M = 81_000.0       # top of the band computed by ambiance
Z_LAYERS_MAX_M = 86_000.0         # top of the 1976 layer equations (84.852 km')


def _geopotential_m(z_m):
    """Geopotential altitude H (m') from geometric altitude Z (m), COESA 1976 Eq. (18)."""
    return R0_M * z_m / (R0_M + z_m)


def _ambiance_state(z_m: np.ndarray):
    from ambiance import Atmosphere  # imported lazily (docs/model-costs.md), not on hot path
    atm = Atmosphere(z_m)
    return atm.temperature, atm.pressure


@functools.lru_cache(maxsize=1)
def _anchor_states():
    """(H81, T81, p81, H86, T86, p86): states at 81 km (ambiance) and 86 km (layer 7)."""
    t81, p81 = (float(x[0]) for x in _ambiance_state(np.array([Z_AMBIANCE_MAX_M])))
    h81 = _geopotential_m(Z_AMBIANCE_MAX_M)
    h86 = _geopotential_m(Z_LAYERS_MAX_M)
    t86 = t81 + LAPSE_71_TO_84KM_KPM * (h86 - h81)
    p86 = p81 * (t86 / t81) ** (-G0_MPS2 / (R_AIR_JPKGK * LAPSE_71_TO_84KM_KPM))
    return h81, t81, p81, h86, t86, p86


@dataclass(frozen=True)
class AtmosphereProperties:
    """Standard-atmosphere state at one or more altitudes (arrays of the input's shape).

    Attributes
    ----------
    altitude_m : numpy.ndarray
        Geometric altitude asked for, m (before clamping).
    density : numpy.ndarray
        Air density, kg/m^3.
    pressure : numpy.ndarray
        Static pressure, Pa.
    temperature : numpy.ndarray
        Temperature, K (molecular-scale temperature above 80 km, see module notes).
    speed_of_sound : numpy.ndarray
        Speed of sound ``sqrt(gamma R T)``, m/s.
    """

    altitude_m: np.ndarray
    density: np.ndarray
    pressure: np.ndarray
    temperature: np.ndarray
    speed_of_sound: np.ndarray


def _check_finite(z: np.ndarray, name: str = "altitude_m") -> None:
    if not np.all(np.isfinite(z)):
        bad = z[~np.isfinite(z)].ravel()[0]
        raise ConfigError("altitude must be a finite number (m); -5 km is the lowest "
                          "altitude modelled, lower values are clamped", key=name, value=bad)


def ussa1976(altitude_m) -> AtmosphereProperties:
    """US Standard Atmosphere 1976 at geometric altitude(s), with the extension above 81 km.

    Parameters
    ----------
    altitude_m : float or array_like
        Geometric altitude above mean sea level, m.  Any shape.

    Returns
    -------
    AtmosphereProperties
        ``density`` (kg/m^3), ``pressure`` (Pa), ``temperature`` (K),
        ``speed_of_sound`` (m/s), numpy arrays of the input's shape (0-d for a scalar).

    Raises
    ------
    ConfigError
        If any altitude is NaN or infinite.

    Notes
    -----
    See the module docstring for the behaviour above 81 km (1976 layer 7 continued to
    86 km, then isothermal) and below -5 km (clamped).  ambiance builds an object per call,
    which is slow for scalars (``docs/model-costs.md``); use :class:`AtmosphereTable` in
    loops.
    """
    z_in = np.asarray(altitude_m, dtype=float)
    _check_finite(z_in)
    z = np.clip(z_in.ravel(), Z_MIN_M, None)
    temperature = np.empty_like(z)
    pressure = np.empty_like(z)

    low = z <= Z_AMBIANCE_MAX_M
    if np.any(low):
        t, p = _ambiance_state(z[low])
        temperature[low] = t
        pressure[low] = p

    high = ~low
    if np.any(high):
        h81, t81, p81, h86, t86, p86 = _anchor_states()
        zh = z[high]
        hh = _geopotential_m(zh)
        layer7 = zh <= Z_LAYERS_MAX_M
        t_hi = np.where(layer7, t81 + LAPSE_71_TO_84KM_KPM * (np.minimum(hh, h86) - h81), t86)
        exponent = -G0_MPS2 / (R_AIR_JPKGK * LAPSE_71_TO_84KM_KPM)
        p_layer7 = p81 * (t_hi / t81) ** exponent
        p_iso = p86 * np.exp(-G0_MPS2 * (hh - h86) / (R_AIR_JPKGK * t86))
        temperature[high] = t_hi
        pressure[high] = np.where(layer7, p_layer7, p_iso)

    density = pressure / (R_AIR_JPKGK * temperature)
    speed = np.sqrt(GAMMA_AIR * R_AIR_JPKGK * temperature)
    shape = z_in.shape
    return AtmosphereProperties(altitude_m=z_in.copy(), density=density.reshape(shape),
                                pressure=pressure.reshape(shape),
                                temperature=temperature.reshape(shape),
                                speed_of_sound=speed.reshape(shape))


class AtmosphereTable:
    """:func:`ussa1976` pre-computed on a uniform grid, with fast interpolation.

    Log-density and log-pressure are interpolated linearly (exact for an isothermal layer,
    where they are linear in geopotential altitude), temperature and speed of sound
    linearly.  With the default 10 m step the density error against :func:`ussa1976` is
    below 3e-7 relative inside the layers and at most 3e-5 in the one grid cell that holds
    a temperature kink (tropopause); speed of sound within 1.3e-5 (unit test: 1e-4).

    Parameters
    ----------
    z_min_m, z_max_m : float
        Grid range, geometric altitude, m.  Below ``z_min_m`` the lowest row is returned
        (the model itself clamps at -5 km); above ``z_max_m`` the isothermal extension is
        evaluated in closed form (so the table stays valid to any altitude).
    step_m : float
        Grid step, m.

    Notes
    -----
    :meth:`density_sound` is the hot-path lookup, about three orders of magnitude cheaper
    than a scalar :func:`ussa1976` (measured costs: ``docs/model-costs.md``).
    """

    def __init__(self, z_min_m: float = Z_MIN_M, z_max_m: float = 120_000.0,
                 step_m: float = 10.0):
        for name, value in (("z_min_m", z_min_m), ("z_max_m", z_max_m), ("step_m", step_m)):
            if not math.isfinite(value):
                raise ConfigError("must be a finite number", key=name, value=value)
        if step_m <= 0.0 or z_max_m <= z_min_m or z_max_m < Z_LAYERS_MAX_M:
            raise ConfigError("need step_m > 0 and z_min_m < z_max_m, with z_max_m >= 86 km "
                              "(the top of the 1976 layer equations)", key="z_max_m",
                              value=(z_min_m, z_max_m, step_m))
        n = int(math.ceil((z_max_m - z_min_m) / step_m)) + 1
        self.z_min_m = float(z_min_m)
        self.step_m = float(step_m)
        self.z_max_m = self.z_min_m + (n - 1) * self.step_m
        self.altitude_m = self.z_min_m + self.step_m * np.arange(n)
        props = ussa1976(self.altitude_m)
        self._ln_rho = np.log(props.density)
        self._ln_p = np.log(props.pressure)
        self._temperature = props.temperature
        self._sound = props.speed_of_sound
        # plain Python lists for the scalar path (list indexing beats numpy item access)
        self._n_last = n - 1
        self._inv_step = 1.0 / self.step_m
        self._lr = self._ln_rho.tolist()
        self._dlr = np.diff(self._ln_rho).tolist() + [0.0]
        self._a = self._sound.tolist()
        self._da = np.diff(self._sound).tolist() + [0.0]
        self._lp = self._ln_p.tolist()
        self._dlp = np.diff(self._ln_p).tolist() + [0.0]
        _, _, _, self._h86, self._t86, self._p86 = _anchor_states()
        self._a86 = math.sqrt(GAMMA_AIR * R_AIR_JPKGK * self._t86)
        self._k_iso = G0_MPS2 / (R_AIR_JPKGK * self._t86)
        self._rho86 = self._p86 / (R_AIR_JPKGK * self._t86)
        self._top = (self._a86, self._k_iso, self._h86, self._rho86, self._p86)
        self._scalar_args = (self.z_min_m, self._inv_step, self._n_last, self._lr, self._dlr,
                             self._a, self._da, self._top)
        self._kernel_args = (self.z_min_m, self._inv_step, self._n_last,
                             *(np.array(v, dtype=float) for v in (self._lr, self._dlr,
                                                                  self._a, self._da)),
                             self._top)

    # ---- fast scalar path -----------------------------------------------------------------
    def density_sound(self, altitude_m: float) -> tuple[float, float]:
        """Density (kg/m^3) and speed of sound (m/s) at one geometric altitude (m).

        Plain-float hot-path version without validation: a NaN altitude returns NaN
        (caught by the simulation's divergence check), +inf returns zero density.
        :func:`grid_density_sound` on this table's lists.
        """
        return grid_density_sound(altitude_m, *self._scalar_args)

    def kernel_args(self) -> tuple:
        """The arguments of :func:`grid_density_sound` after the altitude, as numpy arrays
        (the same values as the lists of the scalar path), for compiled callers."""
        return self._kernel_args

    def density_sound_pressure(self, altitude_m: float) -> tuple[float, float, float]:
        """Density (kg/m^3), speed of sound (m/s) and pressure (Pa), plain floats."""
        x = (altitude_m - self.z_min_m) * self._inv_step
        if x <= 0.0:
            return math.exp(self._lr[0]), self._a[0], math.exp(self._lp[0])
        if not x < self._n_last:   # at or past the top row, +inf or NaN
            return self._above_top(altitude_m)
        i = int(x)
        f = x - i
        return (math.exp(self._lr[i] + f * self._dlr[i]), self._a[i] + f * self._da[i],
                math.exp(self._lp[i] + f * self._dlp[i]))

    def _above_top(self, altitude_m: float) -> tuple[float, float, float]:
        return isothermal_top(altitude_m, *self._top)

    # ---- vectorised path ------------------------------------------------------------------
    def properties(self, altitude_m) -> AtmosphereProperties:
        """Vectorised table lookup, same result type as :func:`ussa1976`.

        Parameters
        ----------
        altitude_m : float or array_like
            Geometric altitude, m.

        Raises
        ------
        ConfigError
            If any altitude is NaN or infinite.
        """
        z_in = np.asarray(altitude_m, dtype=float)
        _check_finite(z_in)
        z = z_in.ravel()
        grid = self.altitude_m
        ln_rho = np.interp(z, grid, self._ln_rho)
        ln_p = np.interp(z, grid, self._ln_p)
        temperature = np.interp(z, grid, self._temperature)
        sound = np.interp(z, grid, self._sound)
        top = z > self.z_max_m
        if np.any(top):
            exact = ussa1976(z[top])
            ln_rho[top] = np.log(exact.density)
            ln_p[top] = np.log(exact.pressure)
            temperature[top] = exact.temperature
            sound[top] = exact.speed_of_sound
        shape = z_in.shape
        return AtmosphereProperties(altitude_m=z_in.copy(),
                                    density=np.exp(ln_rho).reshape(shape),
                                    pressure=np.exp(ln_p).reshape(shape),
                                    temperature=temperature.reshape(shape),
                                    speed_of_sound=sound.reshape(shape))


def isothermal_top(altitude_m, a86_mps, k_iso_pm, h86_m, rho86_kgpm3, p86_pa):
    """Density, speed of sound and pressure above 86 km: the isothermal extension.

    ``rho = rho_86 exp(-k (H - H_86))`` (likewise the pressure) with the geopotential
    altitude ``H = R0 z / (R0 + z)`` and ``k = g0 / (R T_86)``; the speed of sound is held.
    NaN propagates; +inf is vacuum.  Plain floats (also compiled by the closed loop).
    """
    if not math.isfinite(altitude_m):
        if altitude_m > 0.0:
            return 0.0, a86_mps, 0.0
        return math.nan, math.nan, math.nan
    h = R0_M * altitude_m / (R0_M + altitude_m)
    decay = math.exp(-k_iso_pm * (h - h86_m))
    return rho86_kgpm3 * decay, a86_mps, p86_pa * decay


def grid_density_sound(altitude_m, z_min_m, inv_step, n_last, ln_rho, d_ln_rho, sound,
                       d_sound, top):
    """Density and speed of sound from the uniform grid of :class:`AtmosphereTable`.

    Linear in log-density and in the speed of sound within a cell, the lowest row below
    the grid, :func:`isothermal_top` (``top`` its constants) at or above the last row and
    for NaN.  ``ln_rho``, ``sound`` and their forward differences ``d_*`` are lists (the
    scalar path) or numpy arrays (compiled callers): the one formula for both.
    """
    x = (altitude_m - z_min_m) * inv_step
    if x <= 0.0:
        return math.exp(ln_rho[0]), sound[0]
    if not x < n_last:   # at or past the top row, +inf or NaN
        rho, a_snd, _ = isothermal_top(altitude_m, top[0], top[1], top[2], top[3], top[4])
        return rho, a_snd
    i = int(x)
    f = x - i
    return math.exp(ln_rho[i] + f * d_ln_rho[i]), sound[i] + f * d_sound[i]


@functools.lru_cache(maxsize=1)
def default_table() -> AtmosphereTable:
    """The module-level :class:`AtmosphereTable` (-5 km to 120 km, 10 m), built once.

    Built on the first call (cost in ``docs/model-costs.md``); later calls return the same
    object.  It is a constant of the model (no inputs, so the memo cannot go stale); callers
    must not modify it.
    """
    return AtmosphereTable()

