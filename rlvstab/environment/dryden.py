"""Dryden gusts: north and east components of the turbulent air-mass velocity (Eq. 6 input).

Dryden model (modelling choices)
--------------------------------
Two uncorrelated horizontal components (paper, Eq. 6 and Sec. II.B):

- **north** uses the *longitudinal* form ``H_u(s) = sigma_u sqrt(2 L_u / (pi V)) /
  (1 + L_u s / V)`` (first order);
- **east** uses the *lateral* form ``H_v(s) = sigma_v sqrt(L_v / (pi V))
  (1 + sqrt(3) L_v s / V) / (1 + L_v s / V)^2`` (second order), with MIL-F-8785C's
  ``L_v = L_u``.  MIL-HDBK-1797 writes the same filter with ``2 L_v`` in place of ``L_v``
  and ``L_v = L_u / 2``: the two are identical.  Its autocorrelation is
  ``sigma_v^2 exp(-xi) (1 - xi / 2)``, ``xi = V tau / L_v``.

Intensity ``sigma`` and scale length ``L`` against altitude above ground ``h``:

- ``h >= 2000 ft``: ``L_u = L_v = 1750 ft`` (533.4 m); ``sigma_u = sigma_v`` from the
  MIL-F-8785C Fig. 7 high-altitude table (:data:`HIGH_ALTITUDE_SIGMA_FPS`, probability of
  exceedance 1e-2 light, 1e-3 moderate, 1e-5 severe), linear in altitude between rows;
- ``h <= 1000 ft``: low-altitude model, ``W20 = 15 / 30 / 45 kt``, ``sigma_w = 0.1 W20``,
  ``sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4``,
  ``L_u = L_v = h / (0.177 + 0.000823 h)^1.2`` (ft); ``h`` is floored at 10 ft (the
  formulas vanish at the ground);
- ``1000 < h < 2000 ft``: ``sigma`` and ``L`` linearly interpolated between the two
  models' values at 1000 ft and 2000 ft (MIL-F-8785C 3.7.3);
- above 80 000 ft (outside the standard's table): ``sigma`` tapers linearly from the
  80 000 ft value to zero at 100 000 ft and is zero above.  At those altitudes the dynamic
  pressure of the booster is tiny, so the choice does not matter for the loads.

Time discretisation (exact for piecewise-constant ``V`` and ``L``): the filters run on
unit-variance states, the output is ``sigma(h) * state``, so a change of altitude rescales
the gust immediately and the state stays stationary.  With ``u = V dt / L``:

- north: ``x' = a x + sqrt(1 - a^2) n``, ``a = exp(-u)``;
- east: the double pole is a cascade of two first-order states whose exact discrete
  transition and process-noise covariance are evaluated in closed form (series below
  ``u = 0.05`` to avoid cancellation), drawn by a 2 x 2 Cholesky factor.

The airspeed is floored at 1 m/s (Taylor's frozen-turbulence hypothesis degenerates at
zero airspeed: the gust then freezes).  Initial states are drawn from the stationary
distribution, so a record is stationary from its first sample.

Random numbers: ``numpy.random.Generator(PCG64(SeedSequence(seed)))``, three standard
normals per step (north, east 1, east 2), drawn in blocks.  The same seed and call sequence
give the same gusts, and :func:`dryden_series` equals stepping :class:`DrydenWind` at a fixed
altitude and airspeed.
"""

from __future__ import annotations

import bisect
import math
import operator

import numpy as np

from rlvstab.environment.checks import finite_float as _finite_float
from rlvstab.environment.checks import positive_float as _positive
from rlvstab.errors import ConfigError

__all__ = ["DRYDEN_LEVELS", "HIGH_ALTITUDE_SIGMA_FPS", "DrydenWind", "dryden_parameters",
           "dryden_series"]

FT_M = 0.3048
KT_MPS = 1852.0 / 3600.0

#: Allowed Dryden turbulence levels.
DRYDEN_LEVELS = ("light", "moderate", "severe")

#: MIL-F-8785C (1980), Sec. 3.7.2.2, Figure 7 "Turbulence severity and exceedance
#: probability": horizontal gust r.m.s. intensity sigma_u = sigma_v (ft/s) against altitude
#: (ft) for probabilities of exceedance 1e-2 (light), 1e-3 (moderate), 1e-5 (severe).
#: Published standard table (as reproduced in MIL-HDBK-1797 App. A), not a tunable.
HIGH_ALTITUDE_FT = (500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0,
                    55000.0, 65000.0, 75000.0, 80000.0)
HIGH_ALTITUDE_SIGMA_FPS = {
    "light": (6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0),
    "moderate": (8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0),
    "severe": (15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1),
}
#: Low-altitude model wind speed at 20 ft, kt (MIL-F-8785C 3.7.3: light/moderate/severe).
W20_KT = {"light": 15.0, "moderate": 30.0, "severe": 45.0}

L_HIGH_FT = 1750.0          # scale length above 2000 ft (533.4 m)
H_LOW_TOP_FT = 1000.0       # top of the low-altitude model
H_HIGH_BASE_FT = 2000.0     # bottom of the medium/high-altitude model
H_MIN_FT = 10.0             # floor of the low-altitude formulas
H_TABLE_TOP_FT = 80_000.0   # top of the MIL table
H_TAPER_TOP_FT = 100_000.0  # sigma reaches zero here (modelling choice)
V_MIN_MPS = 1.0             # airspeed floor of the filters
SERIES_U_MAX = 0.05         # below this u the lateral covariance uses its Taylor series

_SQRT2 = math.sqrt(2.0)
_SQRT3 = math.sqrt(3.0)
_C_S1 = _SQRT3 / _SQRT2            # east output = sigma (C_S1 s1 + C_S2 s2), unit variance
_C_S2 = (1.0 - _SQRT3) / 2.0


def _level(level) -> str:
    name = str(level).strip().lower() if isinstance(level, str) else None
    if name not in DRYDEN_LEVELS:
        raise ConfigError("unknown Dryden turbulence level; allowed: "
                          + ", ".join(DRYDEN_LEVELS), key="wind.level", value=level)
    return name


def _seed(seed) -> int:
    if isinstance(seed, bool):
        raise ConfigError("seed must be a non-negative integer", key="wind.seed", value=seed)
    try:
        s = operator.index(seed)
    except TypeError:
        raise ConfigError("seed must be a non-negative integer", key="wind.seed",
                          value=seed) from None
    if s < 0:
        raise ConfigError("seed must be a non-negative integer", key="wind.seed", value=seed)
    return s


# ----------------------------------------------------------------------------------------
# Dryden gusts
# ----------------------------------------------------------------------------------------
def _low_altitude_ft(level: str, h_ft: float) -> tuple[float, float]:
    """(sigma_u, L_u) in ft/s and ft of the low-altitude model (h in ft, floored)."""
    h = max(h_ft, H_MIN_FT)
    d = 0.177 + 0.000823 * h
    sigma_w = 0.1 * W20_KT[level] * KT_MPS / FT_M
    return sigma_w / d ** 0.4, h / d ** 1.2


def _high_altitude_sigma_ft(level: str, h_ft: float) -> float:
    """sigma_u = sigma_v (ft/s) of the medium/high-altitude model at h (ft >= 2000)."""
    table = HIGH_ALTITUDE_SIGMA_FPS[level]
    if h_ft >= H_TABLE_TOP_FT:
        if h_ft >= H_TAPER_TOP_FT:
            return 0.0
        return table[-1] * (H_TAPER_TOP_FT - h_ft) / (H_TAPER_TOP_FT - H_TABLE_TOP_FT)
    alt = HIGH_ALTITUDE_FT
    i = bisect.bisect_right(alt, h_ft)
    if i == 0:
        return table[0]
    f = (h_ft - alt[i - 1]) / (alt[i] - alt[i - 1])
    return table[i - 1] + f * (table[i] - table[i - 1])


def _sigma_length_m(level: str, altitude_m: float) -> tuple[float, float]:
    """(sigma_u = sigma_v in m/s, L_u = L_v in m) at an altitude above ground (m)."""
    h_ft = altitude_m / FT_M
    if h_ft <= H_LOW_TOP_FT:
        s, L = _low_altitude_ft(level, h_ft)
    elif h_ft >= H_HIGH_BASE_FT:
        s, L = _high_altitude_sigma_ft(level, h_ft), L_HIGH_FT
    else:
        s0, l0 = _low_altitude_ft(level, H_LOW_TOP_FT)
        s1 = _high_altitude_sigma_ft(level, H_HIGH_BASE_FT)
        f = (h_ft - H_LOW_TOP_FT) / (H_HIGH_BASE_FT - H_LOW_TOP_FT)
        s, L = s0 + f * (s1 - s0), l0 + f * (L_HIGH_FT - l0)
    return s * FT_M, L * FT_M


def dryden_parameters(level: str, altitude_m: float) -> dict[str, float]:
    """Dryden intensities and scale lengths at an altitude above ground.

    Parameters
    ----------
    level : {"light", "moderate", "severe"}
        Turbulence level.
    altitude_m : float
        Altitude above ground level, m.

    Returns
    -------
    dict
        ``sigma_u_mps``, ``sigma_v_mps`` (north and east r.m.s. gust, equal),
        ``length_u_m``, ``length_v_m`` (scale lengths in the MIL-F-8785C forms, equal).

    Raises
    ------
    ConfigError
        For an unknown level or a non-finite altitude.
    """
    name = _level(level)
    h = _finite_float(altitude_m, "altitude_m")
    s, L = _sigma_length_m(name, h)
    return {"sigma_u_mps": s, "sigma_v_mps": s, "length_u_m": L, "length_v_m": L}


def _lateral_factors(u: float) -> tuple[float, float, float, float]:
    """(e, l11, l21, l22) of the exact unit-variance lateral (double-pole) step.

    Transition ``s1' = e s1 + l11 n1``, ``s2' = e (sqrt(2) u s1 + s2) + l21 n1 + l22 n2``
    with ``e = exp(-u)``; ``[[l11, 0], [l21, l22]]`` is the Cholesky factor of the process
    noise covariance ``Q11 = 1 - E``, ``Q12 = (1 - E (1 + 2u)) / sqrt(2)``,
    ``Q22 = 1 - E (1 + 2u + 2u^2)``, ``E = exp(-2u)``.
    """
    e = math.exp(-u)
    if u < SERIES_U_MAX:
        q11 = u * (2 + u * (-2 + u * (4 / 3 + u * (-2 / 3 + u * (4 / 15 + u * (
            -4 / 45 + u * 8 / 315))))))
        q12 = u * u * (2 + u * (-8 / 3 + u * (2 + u * (-16 / 15 + u * (4 / 9 + u * (
            -16 / 105 + u * 2 / 45)))))) / _SQRT2
        det = u ** 4 * (2 / 3 + u * (-4 / 3 + u * (64 / 45 + u * (-16 / 15 + u * (
            22 / 35 + u * (-292 / 945 + u * 1864 / 14175))))))
    else:
        big_e = e * e
        q11 = 1.0 - big_e
        q12 = (1.0 - big_e * (1.0 + 2.0 * u)) / _SQRT2
        q22 = 1.0 - big_e * (1.0 + 2.0 * u + 2.0 * u * u)
        det = q11 * q22 - q12 * q12
    l11 = math.sqrt(q11)
    return e, l11, q12 / l11, math.sqrt(max(det, 0.0) / q11)


class DrydenWind:
    """Dryden gusts (north: longitudinal form, east: lateral form), seeded, ZOH in time.

    Parameters
    ----------
    level : {"light", "moderate", "severe"}
        Turbulence level (MIL-F-8785C probability of exceedance 1e-2, 1e-3, 1e-5).
    seed : int
        Non-negative seed of ``numpy.random.SeedSequence``.
    dt_s : float
        Gust update step, s (the simulation step, 0.1 s in the paper).
    block_size : int, optional
        Number of steps of random numbers drawn at once (speed only; does not change
        the gusts).

    Notes
    -----
    ``wind_ne(t, h, V)`` holds the gust over ``[k dt, (k + 1) dt)`` with
    ``k = floor(t / dt + 1e-6)``: a call in a new interval advances the filters one step
    per interval crossed, using the ``h`` (above ground) and ``V`` of that call; calls
    inside the current interval (RK4 stages) return the held value; a call in an earlier
    interval returns the value recorded for it.  See the module docstring for the model.

    Raises
    ------
    ConfigError
        Unknown level (the message lists the allowed ones), bad seed or step.
    """

    def __init__(self, level: str, seed: int, dt_s: float, block_size: int = 4096):
        self.level = _level(level)
        self.seed = _seed(seed)
        self.dt_s = _positive(dt_s, "wind.dt_s")
        self._inv_dt = 1.0 / self.dt_s
        self._block = max(1, operator.index(block_size))
        self.reset()

    def __repr__(self) -> str:
        return f"DrydenWind(level={self.level!r}, seed={self.seed}, dt_s={self.dt_s})"

    def reset(self) -> None:
        """Restart the record: same seed, same gusts again."""
        self._rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(self.seed)))
        self._buf: list[float] = []
        self._pos = 0
        self._k = -1
        self._history: list[tuple[float, float]] = []
        self._x = self._s1 = self._s2 = 0.0
        self._out = (0.0, 0.0)

    def _normals(self) -> tuple[float, float, float]:
        p = self._pos
        if p + 3 > len(self._buf):
            self._buf = self._rng.standard_normal(3 * self._block).tolist()
            p = 0
        b = self._buf
        self._pos = p + 3
        return b[p], b[p + 1], b[p + 2]

    def _advance(self, altitude_m: float, airspeed_mps: float) -> None:
        sigma, length = _sigma_length_m(self.level, altitude_m)
        n1, n2, n3 = self._normals()
        if self._k < 0:  # stationary initial state
            self._x = n1
            self._s1 = n2
            self._s2 = (n2 + n3) / _SQRT2
        else:
            v = airspeed_mps if airspeed_mps > V_MIN_MPS else V_MIN_MPS
            u = v * self.dt_s / length
            a = math.exp(-u)
            self._x = a * self._x + math.sqrt(1.0 - a * a) * n1
            e, l11, l21, l22 = _lateral_factors(u)
            s1 = self._s1
            self._s1 = e * s1 + l11 * n2
            self._s2 = e * (_SQRT2 * u * s1 + self._s2) + l21 * n2 + l22 * n3
        self._k += 1
        self._out = (sigma * self._x, sigma * (_C_S1 * self._s1 + _C_S2 * self._s2))
        self._history.append(self._out)

    def wind_ne(self, t_s: float, altitude_m: float, airspeed_mps: float
                ) -> tuple[float, float]:
        """Gust north and east components at time ``t_s``, m/s (plain floats).

        Parameters
        ----------
        t_s : float
            Simulation time, s.
        altitude_m : float
            Altitude above ground level, m.
        airspeed_mps : float
            Airspeed, m/s (schedules the filters, Taylor's hypothesis).
        """
        k = int(math.floor(t_s * self._inv_dt + 1e-6))
        if k == self._k:
            return self._out
        if k < 0:
            k = 0
        if k > self._k:
            while self._k < k:
                self._advance(altitude_m, airspeed_mps)
            return self._out
        return self._history[k]


def dryden_series(level: str, altitude_m: float, airspeed_mps: float, dt_s: float,
                  n_steps: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Dryden gust record at a fixed altitude and airspeed.

    Parameters
    ----------
    level, altitude_m : str, float
        Turbulence level and altitude above ground, m, as in :func:`dryden_parameters`.
    airspeed_mps : float
        Airspeed, m/s (floored at 1 m/s).
    dt_s : float
        Sample step, s.
    n_steps : int
        Number of samples (>= 1).
    seed : int
        Non-negative seed.

    Returns
    -------
    (north_mps, east_mps) : tuple of numpy.ndarray
        Gust velocity components, shape ``(n_steps,)``: sample ``k`` is the gust over
        ``[k dt, (k + 1) dt)``, identical to stepping ``DrydenWind(level, seed, dt_s)``.

    Raises
    ------
    ConfigError
        For an unknown level or invalid numbers.
    """
    from scipy.signal import lfilter

    name = _level(level)
    h = _finite_float(altitude_m, "altitude_m")
    v = max(_finite_float(airspeed_mps, "airspeed_mps"), V_MIN_MPS)
    dt = _positive(dt_s, "dt_s")
    if isinstance(n_steps, bool):
        raise ConfigError("must be a positive integer", key="n_steps", value=n_steps)
    try:
        n = operator.index(n_steps)
    except TypeError:
        raise ConfigError("must be a positive integer", key="n_steps", value=n_steps) from None
    if n < 1:
        raise ConfigError("must be a positive integer", key="n_steps", value=n_steps)
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(_seed(seed))))
    w = rng.standard_normal(3 * n).reshape(n, 3)
    sigma, length = _sigma_length_m(name, h)
    u = v * dt / length
    a = math.exp(-u)
    x = np.empty(n)
    s1 = np.empty(n)
    s2 = np.empty(n)
    x[0] = w[0, 0]
    s1[0] = w[0, 1]
    s2[0] = (w[0, 1] + w[0, 2]) / _SQRT2
    if n > 1:
        x[1:] = lfilter([math.sqrt(1.0 - a * a)], [1.0, -a], w[1:, 0], zi=[a * x[0]])[0]
        e, l11, l21, l22 = _lateral_factors(u)
        s1[1:] = lfilter([l11], [1.0, -e], w[1:, 1], zi=[e * s1[0]])[0]
        drive = e * _SQRT2 * u * s1[:-1] + l21 * w[1:, 1] + l22 * w[1:, 2]
        s2[1:] = lfilter([1.0], [1.0, -e], drive, zi=[e * s2[0]])[0]
    return sigma * x, sigma * (_C_S1 * s1 + _C_S2 * s2)
