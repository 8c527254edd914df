"""Gravitational acceleration in ECEF: EGM2008 spherical harmonics (Eq. 5), J2, point mass.

All models return the *gravitational* acceleration (no centrifugal term: the equations of
motion are written in ECI, Eq. 7) in ECEF coordinates, m/s^2, for an ECEF position in m.

- :class:`EGM2008` -- spherical-harmonic expansion of the Earth Gravitational Model 2008
  (Pavlis et al., JGR 2012, tide-free, fully normalised coefficients) truncated at a
  configurable degree and order (at most 120, the paper's choice), evaluated by the
  `brahe <https://pypi.org/project/brahe/>`_ library (Clenshaw summation).
  ``EGM2008(2, 0)`` is the J2 field.
- :class:`J2Gravity` -- closed-form J2 field with EGM2008's GM, reference radius and
  ``C20`` (``J2 = -sqrt(5) C20``), equal to ``EGM2008(2, 0)`` to round-off.
- :class:`PointMassGravity` -- ``-GM r / |r|^3``.
- :func:`j2_acceleration_ecef` -- the J2 field on plain floats (hot path).

Cost per evaluation (this machine class, see ``benchmarks/bench_environment.py``):
EGM2008 degree/order 120 about 80-140 us, 20 about 5 us, J2 scalar about 0.5 us.

Hot-path scheme for the mission simulation: evaluate the full field once per 10 Hz step
at the step's start ``r_k`` and hold the residual ``EGM2008(r_k) - J2(r_k)``
(:meth:`EGM2008.residual_ecef`), adding the analytic J2 field at each RK4 stage.  Measured
in the benchmark along 2 km/s tracks at 0-80 km: the hold costs at most 1.7e-6 m/s^2
(rms 3.3e-7) over 0.1 s and 1.7e-5 (rms 3.3e-6) over 1 s, against 4.9e-4 for holding
the whole field over 0.1 s; on a 200 s ballistic arc at 10 Hz it moves the end point by
about 1 mm (J2 alone instead of EGM2008: 5 m; point mass: 300 m).
"""

from __future__ import annotations

import functools
import math
import operator

import numpy as np

from rlvstab.errors import ConfigError

__all__ = [
    "GM_EGM2008_M3PS2",
    "R_EGM2008_M",
    "C20_EGM2008",
    "J2_EGM2008",
    "MAX_DEGREE",
    "EGM2008",
    "J2Gravity",
    "PointMassGravity",
    "j2_acceleration_ecef",
]

#: EGM2008 constants (Pavlis et al. 2012; as shipped by brahe's EGM2008_120 model).
GM_EGM2008_M3PS2 = 3.986004415e14
R_EGM2008_M = 6_378_136.3
C20_EGM2008 = -4.84165143790815e-4          # fully normalised, tide-free
J2_EGM2008 = -math.sqrt(5.0) * C20_EGM2008  # un-normalised J2 = 1.0826e-3
MAX_DEGREE = 120

_K_J2 = 1.5 * J2_EGM2008 * GM_EGM2008_M3PS2 * R_EGM2008_M ** 2


@functools.lru_cache(maxsize=1)
def _egm2008_model():
    """brahe's EGM2008 degree/order-120 model, loaded once (about 0.1 s) and cached."""
    import brahe  # imported lazily (heavy)
    return brahe.GravityModel.from_model_type(brahe.GravityModelType.EGM2008_120)


def j2_acceleration_ecef(x: float, y: float, z: float, gm_m3ps2: float = GM_EGM2008_M3PS2,
                         radius_m: float = R_EGM2008_M, j2: float = J2_EGM2008
                         ) -> tuple[float, float, float]:
    """J2 gravitational acceleration at an ECEF position, plain floats: the one owner.

    ``g = -GM r/r^3 - (3/2) J2 GM R^2 / r^5 [x (1 - 5 z^2/r^2), y (1 - 5 z^2/r^2),
    z (3 - 5 z^2/r^2)]`` (Eq. 5 truncated at degree 2, order 0).  Every flight loop calls
    this (the EGM2008 residual is added to it, held over a step).

    Parameters
    ----------
    x, y, z : float
        ECEF position, m.
    gm_m3ps2, radius_m, j2 : float, optional
        Gravitational parameter, reference radius and un-normalised J2 (default EGM2008's;
        ``j2 = 0`` gives the point-mass field).

    Returns
    -------
    tuple of float
        ``(gx, gy, gz)`` in ECEF, m/s^2.  About 0.5 us a call.
    """
    r2 = x * x + y * y + z * z
    mu_r3 = gm_m3ps2 / (r2 * math.sqrt(r2))
    k = 1.5 * j2 * radius_m * radius_m / r2
    zr2 = z * z / r2
    fxy = mu_r3 * (1.0 + k * (1.0 - 5.0 * zr2))
    return -fxy * x, -fxy * y, -mu_r3 * (1.0 + k * (3.0 - 5.0 * zr2)) * z


def _as_positions(r_ecef_m) -> tuple[np.ndarray, bool]:
    r = np.asarray(r_ecef_m, dtype=float)
    if r.ndim not in (1, 2) or r.shape[-1] != 3:
        raise ConfigError("ECEF position must have shape (3,) or (N, 3), m",
                          key="r_ecef_m", value=r.shape)
    if not np.all(np.isfinite(r)):
        raise ConfigError("ECEF position must be finite", key="r_ecef_m",
                          value=r[~np.isfinite(r)].ravel()[0])
    if np.any(np.einsum("...i,...i->...", r, r) == 0.0):
        raise ConfigError("gravity is undefined at the Earth's centre (r = 0)",
                          key="r_ecef_m", value=0.0)
    return r, r.ndim == 1


class PointMassGravity:
    """Point-mass field ``-GM r / |r|^3`` with EGM2008's GM (speed studies)."""

    gm_m3ps2 = GM_EGM2008_M3PS2

    def acceleration_ecef(self, r_ecef_m) -> np.ndarray:
        """Gravitational acceleration, m/s^2, shape (3,) or (N, 3) like the input."""
        r, _ = _as_positions(r_ecef_m)
        rn = np.linalg.norm(r, axis=-1, keepdims=True)
        return -GM_EGM2008_M3PS2 * r / rn ** 3

    def acceleration_xyz(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """Plain-float version of :meth:`acceleration_ecef`."""
        r2 = x * x + y * y + z * z
        c = -GM_EGM2008_M3PS2 / (r2 * math.sqrt(r2))
        return c * x, c * y, c * z

    def __repr__(self) -> str:
        return "PointMassGravity()"


class J2Gravity:
    """Closed-form J2 field (EGM2008 GM, radius and C20); equals ``EGM2008(2, 0)``."""

    gm_m3ps2 = GM_EGM2008_M3PS2
    radius_m = R_EGM2008_M
    j2 = J2_EGM2008

    def acceleration_ecef(self, r_ecef_m) -> np.ndarray:
        """Gravitational acceleration, m/s^2, shape (3,) or (N, 3) like the input."""
        r, single = _as_positions(r_ecef_m)
        if single:
            return np.array(j2_acceleration_ecef(float(r[0]), float(r[1]), float(r[2])))
        x, y, z = r[..., 0], r[..., 1], r[..., 2]
        r2 = x * x + y * y + z * z
        inv_r3 = r2 ** -1.5
        zz = 5.0 * z * z / r2
        k = _K_J2 * inv_r3 / r2
        c = -GM_EGM2008_M3PS2 * inv_r3 - k * (1.0 - zz)
        cz = -GM_EGM2008_M3PS2 * inv_r3 - k * (3.0 - zz)
        return np.stack([c * x, c * y, cz * z], axis=-1)

    @staticmethod
    def acceleration_xyz(x: float, y: float, z: float) -> tuple[float, float, float]:
        """Plain-float version (same as :func:`j2_acceleration_ecef`)."""
        return j2_acceleration_ecef(x, y, z)

    def __repr__(self) -> str:
        return "J2Gravity()"


def _check_degree_order(degree, order) -> tuple[int, int]:
    values = []
    for name, value in (("degree", degree), ("order", order)):
        if isinstance(value, bool):
            raise ConfigError("must be an integer", key=f"gravity.{name}", value=value)
        try:
            values.append(operator.index(value))
        except TypeError:
            raise ConfigError("must be an integer", key=f"gravity.{name}",
                              value=value) from None
    n, m = values
    if not 0 <= n <= MAX_DEGREE:
        raise ConfigError(f"EGM2008 degree must be an integer in 0..{MAX_DEGREE} "
                          "(2 with order 0 is the J2 field)", key="gravity.degree", value=n)
    if not 0 <= m <= n:
        raise ConfigError(f"EGM2008 order must be an integer in 0..degree ({n})",
                          key="gravity.order", value=m)
    return n, m


class EGM2008:
    """EGM2008 spherical-harmonic gravity, truncated at ``degree`` and ``order`` (Eq. 5).

    Parameters
    ----------
    degree : int, default 120
        Maximum degree n, 0..120 (0 is a point mass, 2 with order 0 the J2 field).
    order : int, default 120
        Maximum order m, 0..degree.

    Raises
    ------
    ConfigError
        If degree or order is not an integer in range, or order > degree.

    Notes
    -----
    The coefficient set (brahe ``GravityModelType.EGM2008_120``) is loaded once per process
    and shared by all instances.  One evaluation costs about 80-140 us at 120 x 120 and
    about 5 us at 20 x 20 (Clenshaw summation in compiled code).
    """

    def __init__(self, degree: int = 120, order: int = 120):
        self.degree, self.order = _check_degree_order(degree, order)
        self._model = _egm2008_model()
        self._eval = self._model.compute_spherical_harmonics
        self.gm_m3ps2 = float(self._model.gm)
        self.radius_m = float(self._model.radius)

    def __repr__(self) -> str:
        return f"EGM2008(degree={self.degree}, order={self.order})"

    def __reduce__(self):
        # the brahe model object cannot be pickled: rebuild from (degree, order), so that
        # instances travel to Monte-Carlo worker processes (the model reloads once there)
        return (type(self), (self.degree, self.order))

    def acceleration_ecef(self, r_ecef_m) -> np.ndarray:
        """Gravitational acceleration (no centrifugal term), m/s^2.

        Parameters
        ----------
        r_ecef_m : array_like, shape (3,) or (N, 3)
            ECEF position(s), m.

        Returns
        -------
        numpy.ndarray
            Acceleration in ECEF, same shape as the input.
        """
        r, single = _as_positions(r_ecef_m)
        n, m, f = self.degree, self.order, self._eval
        if single:
            return np.asarray(f(np.ascontiguousarray(r), n, m), dtype=float)
        out = np.empty_like(r)
        for i, ri in enumerate(np.ascontiguousarray(r)):
            out[i] = f(ri, n, m)
        return out

    def acceleration_xyz(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """Plain-float version of :meth:`acceleration_ecef` (no validation)."""
        g = self._eval(np.array((x, y, z)), self.degree, self.order)
        return float(g[0]), float(g[1]), float(g[2])

    def residual_ecef(self, r_ecef_m) -> np.ndarray:
        """``EGM2008(degree, order) - J2``: the part of the field held over a step.

        Same shapes as :meth:`acceleration_ecef`, m/s^2.  The simulation adds
        :func:`j2_acceleration_ecef` at each integrator stage to this value computed once
        at the step start.
        """
        return self.acceleration_ecef(r_ecef_m) - J2Gravity().acceleration_ecef(r_ecef_m)

    def residual_xyz(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """Plain-float version of :meth:`residual_ecef`."""
        g = self._eval(np.array((x, y, z)), self.degree, self.order)
        jx, jy, jz = j2_acceleration_ecef(x, y, z)
        return float(g[0]) - jx, float(g[1]) - jy, float(g[2]) - jz
