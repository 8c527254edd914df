"""Moment balance of the attitude trim under wind, Eqs. (56)-(57) (Sec. V.B).

Moment balance (Eq. 56, pitch plane, as printed)::

    S_ref (x_CP - x_CG) C_N(alpha, M)
        = T/Q (x_CG - x_PVP) sin(beta_TVC)
          + 2 S_fin (x_fin - x_CG) C_fin(beta_fin - alpha) cos(beta_fin)

It is M_aero + M_TVC + M_fins = 0 about j_B with Eqs. (16), (21)-(23), (27)-(28), (31)
divided by Q (the moment of Eq. (23) about j_B is ``-(x_CG - x_PVP) T sin(beta_TVC)``, that
of the two pitch fins ``-2 (x_fin - x_CG) Q S_fin C_fin(beta_fin - alpha) cos(beta_fin)``
and that of the body ``+(x_CP - x_CG) Q S_ref sgn(alpha) C_N(|alpha|)``).  The three terms
are kept exactly as the paper writes them; every term has units m^3.

Conventions
-----------
* ``alpha`` is the signed pitch-plane angle of attack ``atan2(v_z, v_x)`` (Eq. 12), in
  ``(-pi, pi]``; base-first flight has ``|alpha|`` near pi.  The wind perturbation of
  Eq. (57), ``tan(alpha) = tan(alpha0) - v_w / (|v_air| cos(alpha0))``, is evaluated as
  ``alpha = atan2(|v_air| sin(alpha0) - v_w, |v_air| cos(alpha0))``, which is Eq. (57)
  (``v_air,z = |v| sin(alpha0)``, ``v_air,x = |v| cos(alpha0)``) with the quadrant kept
  (``tan`` alone cannot tell nose-first from base-first).  Positive ``v_w`` is a wind
  component along +z_B of the air-mass velocity.
* ``C_N(alpha, M)`` is the signed normal-force coefficient ``sgn(alpha) c_n(|alpha|, M)``
  built from a callable ``c_n(alpha_eff_rad, mach)`` such as ``AeroTable.c_n`` (Eq. 19, tables
  in ``alpha_eff`` in [0, pi]).  ``x_CP`` is the condition's constant, or
  ``x_cp(alpha_eff_rad, mach)`` at the perturbed angle if a callable is given.
* ``C_fin(a) = C_fin_max sin(a)`` (Eq. 27), so the fin term is
  ``F (sin(2 beta_fin - alpha) - sin(alpha)) / 2`` with ``F = 2 S_fin (x_fin - x_CG) C_fin_max``:
  both the TVC deflection for a given fin deflection and the fin deflections for a given TVC
  deflection have closed forms (no iteration, no contouring).
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.analysis.trim.conditions import DEG, CNCallable, FlightCondition

__all__ = ["perturbed_alpha", "signed_c_n", "aero_term", "tvc_term", "fin_term", "trim_residual",
           "tvc_for_fin", "fin_for_tvc"]

def perturbed_alpha(alpha0_rad, airspeed_mps, wind_mps):
    """Angle of attack under a normal wind ``v_w``, Eq. (57) with the quadrant kept.

    ``alpha = atan2(|v| sin(alpha0) - v_w, |v| cos(alpha0))``, i.e.
    ``tan(alpha) = tan(alpha0) - v_w / (|v| cos(alpha0))``.
    """
    a0 = np.asarray(alpha0_rad, float)
    return np.arctan2(airspeed_mps * np.sin(a0) - np.asarray(wind_mps, float),
                      airspeed_mps * np.cos(a0))


def signed_c_n(c_n: CNCallable, alpha_rad, mach):
    """Signed pitch-plane ``C_N(alpha, M) = sgn(alpha) c_n(|alpha|, M)`` (Eq. 19 tables)."""
    a = np.asarray(alpha_rad, float)
    return np.sign(a) * np.asarray(c_n(np.abs(a), mach), float)


def _x_cp(cond: FlightCondition, x_cp: CNCallable | None, alpha):
    if x_cp is None:
        return cond.x_cp_m
    return np.asarray(x_cp(np.abs(alpha), cond.mach), float)


def aero_term(cond: FlightCondition, c_n: CNCallable, alpha_rad,
              x_cp: CNCallable | None = None):
    """Left side of Eq. (56), scaled: ``k_a S_ref (x_CP - x_CG) C_N(alpha, M)``, m^3."""
    a = np.asarray(alpha_rad, float)
    return cond.mu_alpha_scale * cond.s_ref_m2 * (_x_cp(cond, x_cp, a) - cond.x_cg_m) \
        * signed_c_n(c_n, a, cond.mach)


def tvc_term(cond: FlightCondition, tvc_rad):
    """TVC term of Eq. (56): ``T/Q (x_CG - x_PVP) sin(beta_TVC)``, m^3."""
    return cond.tvc_coefficient_m3 * np.sin(np.asarray(tvc_rad, float))


def fin_term(cond: FlightCondition, fin_rad, alpha_rad):
    """Fin term of Eq. (56), scaled:
    ``k_f 2 S_fin (x_fin - x_CG) C_fin_max sin(beta_fin - alpha) cos(beta_fin)``, m^3."""
    b = np.asarray(fin_rad, float)
    return cond.fin_coefficient_m3 * np.sin(b - alpha_rad) * np.cos(b)


def trim_residual(cond: FlightCondition, c_n: CNCallable, fin_rad, tvc_rad, wind_mps,
                  x_cp: CNCallable | None = None):
    """Residual of Eq. (56), ``aero - TVC - fin`` (m^3), broadcast over the three inputs."""
    alpha = perturbed_alpha(cond.alpha0_rad, cond.airspeed_mps, wind_mps)
    return (aero_term(cond, c_n, alpha, x_cp) - tvc_term(cond, tvc_rad)
            - fin_term(cond, fin_rad, alpha))


def _terms_scale(cond, c_n, fin, tvc, wind, x_cp=None):
    """Largest magnitude among the three terms (for relative residuals)."""
    alpha = perturbed_alpha(cond.alpha0_rad, cond.airspeed_mps, wind)
    terms = np.broadcast_arrays(aero_term(cond, c_n, alpha, x_cp), tvc_term(cond, tvc),
                                fin_term(cond, fin, alpha))
    return np.max(np.abs(np.stack(terms)), axis=0)


def tvc_for_fin(cond: FlightCondition, c_n: CNCallable, fin_rad, wind_mps,
                tvc_max_rad: float = math.pi / 2, x_cp: CNCallable | None = None):
    """TVC deflection trimming Eq. (56) for given fin deflections and winds (closed form).

    ``sin(beta_TVC) = Q/T/(x_CG - x_PVP) [aero - fin]``, principal branch; NaN where
    ``|sin| > sin(tvc_max_rad)`` (not trimmable within the TVC range) or ``T = 0``.
    """
    alpha = perturbed_alpha(cond.alpha0_rad, cond.airspeed_mps, wind_mps)
    rest = aero_term(cond, c_n, alpha, x_cp) - fin_term(cond, fin_rad, alpha)
    c = cond.tvc_coefficient_m3
    with np.errstate(divide="ignore", invalid="ignore"):
        s = rest / c if c != 0 else np.full(np.shape(rest), np.nan)
    lim = math.sin(min(tvc_max_rad, math.pi / 2))
    ok = np.abs(s) <= lim
    return np.where(ok, np.arcsin(np.clip(s, -1.0, 1.0)), np.nan)


def _fin_solutions(required_m3, alpha, fin_coef_m3, fin_max_rad):
    """All beta with ``F sin(beta - alpha) cos(beta) = required``, |beta| <= fin_max.

    Returns an array with a trailing axis of candidates (NaN where not a solution).
    """
    req = np.asarray(required_m3, float)
    alpha = np.asarray(alpha, float)
    req, alpha = np.broadcast_arrays(req, alpha)
    if fin_coef_m3 == 0:
        return np.full(req.shape + (1,), np.nan)
    s = 2.0 * req / fin_coef_m3 + np.sin(alpha)
    ok = np.abs(s) <= 1.0
    a = np.arcsin(np.clip(s, -1.0, 1.0))
    n = np.arange(-2, 3) * math.pi
    base = np.stack([(alpha + a) / 2.0, (alpha + math.pi - a) / 2.0], axis=-1)
    cand = (base[..., :, None] + n).reshape(req.shape + (10,))
    good = ok[..., None] & (np.abs(cand) <= fin_max_rad * (1 + 1e-12))
    return np.where(good, cand, np.nan)


def _smallest(cand):
    """Candidate with the smallest magnitude along the last axis (NaN if none)."""
    mag = np.where(np.isnan(cand), np.inf, np.abs(cand))
    i = np.argmin(mag, axis=-1)
    out = np.take_along_axis(cand, i[..., None], axis=-1)[..., 0]
    return out


def fin_for_tvc(cond: FlightCondition, c_n: CNCallable, tvc_rad, wind_mps,
                fin_max_rad: float = 40 * DEG, x_cp: CNCallable | None = None,
                all_solutions: bool = False):
    """Fin deflection(s) trimming Eq. (56) for given TVC deflections and winds (closed form).

    ``sin(2 beta_fin - alpha) = 2 (aero - TVC) / F + sin(alpha)``.

    Parameters
    ----------
    all_solutions : bool
        Return every solution within ``|beta_fin| <= fin_max_rad`` along a trailing axis
        (NaN-padded) instead of the one of smallest magnitude.

    Returns
    -------
    numpy.ndarray
        NaN where not trimmable within the fin range.
    """
    tvc, wind = np.broadcast_arrays(np.asarray(tvc_rad, float), np.asarray(wind_mps, float))
    alpha = perturbed_alpha(cond.alpha0_rad, cond.airspeed_mps, wind)
    req = aero_term(cond, c_n, alpha, x_cp) - tvc_term(cond, tvc)
    cand = _fin_solutions(req, alpha, cond.fin_coefficient_m3, fin_max_rad)
    return cand if all_solutions else _smallest(cand)
