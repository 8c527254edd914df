"""Attitude trim under wind, Eqs. (56)-(57), key points of Fig. 15b and the corner cases of
Fig. 16 (Sec. V.B).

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

Corner cases (Fig. 16)
----------------------
``mu_alpha_scale`` multiplies the aerodynamic term (left side) and ``mu_f_scale`` the fin term.
Because mu_alpha (Eq. 17) is the alpha-derivative of that term times Q / J_N, and mu_f (Eq. 32)
the beta_fin-derivative of the fin term times Q / J_N (at ``beta_fin = 0``), the scaled model
has exactly ``mu_alpha_scale * mu_alpha`` and ``mu_f_scale * mu_f``; it is the same as scaling
S_ref (or C_N) and S_fin (or C_fin_max) of the paper's definitions, which is how the paper
describes the perturbations ("CP and CG travel, reference area and load coefficient of the
vehicle and fins").  The TVC term is not scaled.

"Not trimmable" is a result (NaN in arrays, ``None`` in dictionaries), never an error.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from rlvstab.errors import ConfigError
from rlvstab.vehicle.angles import alpha_eff_from_angles
from rlvstab.vehicle.fins import fin_term_m3

__all__ = [
    "FlightCondition", "TrimCurves", "KeyPoints", "CornerCase", "TrimAnalysis",
    "perturbed_alpha", "signed_c_n", "aero_term", "tvc_term", "fin_term", "trim_residual",
    "tvc_for_fin", "fin_for_tvc", "trim_curves", "key_points", "corner_cases", "analyse_trim",
    "NAMED_CORNERS", "QAlphaSweep", "q_alpha_wind_sweep", "default_trim_times",
    "condition_at",
]

DEG = math.pi / 180.0

CNCallable = Callable[[np.ndarray, Any], np.ndarray]

#: The paper's two named corner cases (Fig. 16): (mu_alpha_scale, mu_f_scale) -> label.
NAMED_CORNERS = {(1.0, 0.7): "Fig. 16a: mu_f -30 %", (1.3, 1.0): "Fig. 16b: mu_alpha +30 %"}


@dataclass(frozen=True)
class FlightCondition:
    """Flight condition at one time of a trajectory, the input of Eq. (56).

    Parameters
    ----------
    t_s : float
        Time, s.
    q_pa : float
        Dynamic pressure Q, Pa (> 0).
    mach : float
        Mach number.
    alpha0_rad : float
        Simulated (no-wind) signed pitch-plane angle of attack, rad.
    airspeed_mps : float
        ``|v_air|``, m/s (> 0).
    thrust_n : float
        Thrust T_ref, N (>= 0).
    x_cg_m, x_cp_m, x_pvp_m, x_fin_m : float
        CG, centre of pressure (at alpha0; used when no x_cp callable is given), TVC pivot
        and fin stations, m.
    s_ref_m2, s_fin_m2 : float
        Reference area and area of one fin, m^2.
    c_fin_max : float
        Maximum fin normal-force coefficient (Eq. 27).
    configuration : str
        ``"first_stage"`` or ``"full_vehicle"`` (which aero table applies).
    mu_alpha_scale, mu_f_scale : float
        Multiplicative corner-case factors of mu_alpha and mu_f (see the module docstring).
    """

    t_s: float
    q_pa: float
    mach: float
    alpha0_rad: float
    airspeed_mps: float
    thrust_n: float
    x_cg_m: float
    x_cp_m: float
    x_pvp_m: float
    x_fin_m: float
    s_ref_m2: float
    s_fin_m2: float
    c_fin_max: float
    configuration: str = "first_stage"
    mu_alpha_scale: float = 1.0
    mu_f_scale: float = 1.0

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if f.name == "configuration":
                continue
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v)):
                raise ConfigError(f"must be a finite number, got {v!r}",
                                  key=f"condition.{f.name}", value=v)
        if not self.q_pa > 0:
            raise ConfigError(f"dynamic pressure is {self.q_pa:g} Pa at t = {self.t_s:g} s: "
                              "trim (Eq. 56) needs Q > 0 (choose a time in the atmosphere)",
                              key="condition.q_pa", value=self.q_pa)
        if not self.airspeed_mps > 0:
            raise ConfigError("airspeed must be > 0 m/s for Eq. (57)",
                              key="condition.airspeed_mps", value=self.airspeed_mps)
        if self.thrust_n < 0:
            raise ConfigError("thrust must be >= 0 N", key="condition.thrust_n",
                              value=self.thrust_n)
        if self.mu_alpha_scale < 0 or self.mu_f_scale < 0:
            raise ConfigError("corner scales must be >= 0", key="condition.mu_*_scale",
                              value=(self.mu_alpha_scale, self.mu_f_scale))

    @classmethod
    def from_state(cls, state: Mapping[str, Any], vehicle: Any,
                   configuration: str | None = None) -> "FlightCondition":
        """Build from one trajectory row (``Trajectory.at(t)``) and a vehicle.

        Parameters
        ----------
        state : Mapping
            Needs ``t_s, q_pa, mach, alpha_rad, speed_air_mps, thrust_n, x_cg_m, x_cp_m``;
            ``configuration`` (0 full vehicle, 1 first stage) if present.
        vehicle : object
            ``aero.s_ref_m2, fins.area_m2, fins.c_fin_max, fins.x_fin_m, engine.x_pvp_m`` (or
            an :class:`~rlvstab.analysis.effectiveness.EffectorGeometry`).
        configuration : str, optional
            Overrides the configuration read from ``state``.

        Returns
        -------
        FlightCondition
        """
        from rlvstab.analysis.effectiveness import EffectorGeometry

        g = EffectorGeometry.from_vehicle(vehicle)
        if configuration is None:
            code = state.get("configuration", 1)
            configuration = "full_vehicle" if int(round(float(code))) == 0 else "first_stage"
        return cls(t_s=float(state["t_s"]), q_pa=float(state["q_pa"]),
                   mach=float(state["mach"]), alpha0_rad=float(state["alpha_rad"]),
                   airspeed_mps=float(state["speed_air_mps"]),
                   thrust_n=float(state["thrust_n"]), x_cg_m=float(state["x_cg_m"]),
                   x_cp_m=float(state["x_cp_m"]), x_pvp_m=g.x_pvp_m, x_fin_m=g.x_fin_m,
                   s_ref_m2=g.s_ref_m2, s_fin_m2=g.s_fin_m2, c_fin_max=g.c_fin_max,
                   configuration=configuration)

    def scaled(self, mu_alpha_scale: float, mu_f_scale: float) -> "FlightCondition":
        """Copy with the corner-case factors set (absolute, not compounded)."""
        return dataclasses.replace(self, mu_alpha_scale=float(mu_alpha_scale),
                                   mu_f_scale=float(mu_f_scale))

    @property
    def tvc_coefficient_m3(self) -> float:
        """``T/Q (x_CG - x_PVP)``: the TVC term per unit sin(beta_TVC), m^3."""
        return self.thrust_n / self.q_pa * (self.x_cg_m - self.x_pvp_m)

    @property
    def fin_coefficient_m3(self) -> float:
        """``mu_f_scale 2 S_fin (x_fin - x_CG) C_fin_max`` (the fin term of Eq. 56), m^3."""
        return self.mu_f_scale * fin_term_m3(self.s_fin_m2, self.c_fin_max, self.x_fin_m,
                                             self.x_cg_m)

    def to_dict(self) -> dict:
        """The ``condition`` block of ``rlvstab trim --json`` (degrees for alpha0)."""
        return {"q_pa": self.q_pa, "mach": self.mach,
                "alpha0_deg": math.degrees(self.alpha0_rad),
                "airspeed_mps": self.airspeed_mps, "thrust_n": self.thrust_n,
                "x_cg_m": self.x_cg_m, "x_cp_m": self.x_cp_m, "x_pvp_m": self.x_pvp_m,
                "x_fin_m": self.x_fin_m, "s_ref_m2": self.s_ref_m2,
                "s_fin_m2": self.s_fin_m2, "c_fin_max": self.c_fin_max,
                "configuration": self.configuration,
                "mu_alpha_scale": self.mu_alpha_scale, "mu_f_scale": self.mu_f_scale}


# ---------------------------------------------------------------------------------------
# Terms of Eq. (56)
# ---------------------------------------------------------------------------------------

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


# ---------------------------------------------------------------------------------------
# Trim curves
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class TrimCurves:
    """Trim loci of Eq. (56) for a set of winds (Figs. 15-16).

    Parameters
    ----------
    condition : FlightCondition
    wind_mps : numpy.ndarray
        Winds, shape (n_w,).
    fin_grid_rad, tvc_grid_rad : numpy.ndarray
        Fin (n_f) and TVC (n_t) grids spanning ``+-fin_max`` and ``+-tvc_max``.
    tvc_of_fin_rad : numpy.ndarray
        (n_w, n_f): TVC trimming each fin grid value (NaN: beyond the TVC range).
    fin_of_tvc_rad : numpy.ndarray
        (n_w, n_t, k): every fin deflection trimming each TVC grid value (NaN-padded).
    residual_m3 : numpy.ndarray or None
        (n_w, n_f, n_t) residual of Eq. (56) on the full grid (for contour plots), if asked.
    """

    condition: FlightCondition
    wind_mps: np.ndarray
    fin_grid_rad: np.ndarray
    tvc_grid_rad: np.ndarray
    tvc_of_fin_rad: np.ndarray
    fin_of_tvc_rad: np.ndarray
    residual_m3: np.ndarray | None = None

    def curve(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Locus of wind ``i``: the union of both parametrisations, sorted by fin deflection.

        Returns
        -------
        (numpy.ndarray, numpy.ndarray)
            ``(fin_rad, tvc_rad)`` of the points, all inside the ranges.
        """
        f1, t1 = self.fin_grid_rad, self.tvc_of_fin_rad[i]
        k = ~np.isnan(t1)
        f2 = self.fin_of_tvc_rad[i]
        t2 = np.broadcast_to(self.tvc_grid_rad[:, None], f2.shape)
        m = ~np.isnan(f2)
        fin = np.concatenate([f1[k], f2[m]])
        tvc = np.concatenate([t1[k], t2[m]])
        order = np.lexsort((tvc, fin))
        return fin[order], tvc[order]

    def to_list(self) -> list[dict]:
        """``[{"wind_mps", "fin_deg": [...], "tvc_deg": [...]}, ...]`` (the JSON ``curves``)."""
        out = []
        for i, w in enumerate(self.wind_mps):
            f, t = self.curve(i)
            out.append({"wind_mps": float(w), "fin_deg": np.degrees(f).tolist(),
                        "tvc_deg": np.degrees(t).tolist()})
        return out


def _check_grid(wind_mps, fin_max_rad, tvc_max_rad):
    w = np.asarray(wind_mps, float).ravel()
    if w.size == 0:
        raise ConfigError("the wind grid is empty; give start:stop:step with start <= stop, "
                          "e.g. -15:45:5", source="--wind", value=list(w))
    if not np.all(np.isfinite(w)) or np.any(np.diff(w) <= 0):
        raise ConfigError("the wind grid must be finite and strictly increasing",
                          source="--wind", value=w.tolist())
    if not (0 < fin_max_rad <= math.pi / 2):
        raise ConfigError(f"fin range must be in (0, 90] deg, got "
                          f"{math.degrees(fin_max_rad):g} deg", source="--fin-max",
                          value=math.degrees(fin_max_rad))
    if not (0 < tvc_max_rad < math.pi / 2):
        raise ConfigError(f"TVC range must be in (0, 90) deg, got "
                          f"{math.degrees(tvc_max_rad):g} deg", source="--tvc-max",
                          value=math.degrees(tvc_max_rad))
    return w


def trim_curves(cond: FlightCondition, c_n: CNCallable, wind_mps,
                fin_max_rad: float = 40 * DEG, tvc_max_rad: float = 15 * DEG,
                n_fin: int = 121, n_tvc: int = 61, x_cp: CNCallable | None = None,
                residual_grid: bool = False) -> TrimCurves:
    """Trim curves of Eq. (56) over a wind grid (vectorised; closed forms, no iteration).

    Parameters
    ----------
    cond : FlightCondition
    c_n : callable
        ``c_n(alpha_eff_rad, mach)`` (e.g. ``AeroTable.c_n``), vectorised in alpha.
    wind_mps : array_like
        Winds v_w of Eq. (57), strictly increasing.
    fin_max_rad, tvc_max_rad : float
        Ranges ``|beta_fin| <= fin_max``, ``|beta_TVC| <= tvc_max`` (defaults 40 and 15 deg).
    n_fin, n_tvc : int
        Grid sizes (defaults 121 and 61).
    x_cp : callable, optional
        ``x_cp(alpha_eff_rad, mach)``; default: the condition's constant x_cp_m.
    residual_grid : bool
        Also evaluate the residual on the full n_w x n_fin x n_tvc grid.

    Returns
    -------
    TrimCurves
    """
    w = _check_grid(wind_mps, fin_max_rad, tvc_max_rad)
    fins = np.linspace(-fin_max_rad, fin_max_rad, int(n_fin))
    tvcs = np.linspace(-tvc_max_rad, tvc_max_rad, int(n_tvc))
    alpha = perturbed_alpha(cond.alpha0_rad, cond.airspeed_mps, w)          # (n_w,)
    aero = aero_term(cond, c_n, alpha, x_cp)                                # (n_w,)
    # TVC for each fin value
    rest = aero[:, None] - fin_term(cond, fins[None, :], alpha[:, None])
    c = cond.tvc_coefficient_m3
    lim = math.sin(tvc_max_rad)
    if c != 0:
        s = rest / c
        tvc_of_fin = np.where(np.abs(s) <= lim, np.arcsin(np.clip(s, -1, 1)), np.nan)
    else:
        tvc_of_fin = np.full(rest.shape, np.nan)
    # fins for each TVC value
    req = aero[:, None] - tvc_term(cond, tvcs)[None, :]
    cand = _fin_solutions(req, np.broadcast_to(alpha[:, None], req.shape),
                          cond.fin_coefficient_m3, fin_max_rad)
    keep = ~np.all(np.isnan(cand), axis=(0, 1))
    cand = cand[..., keep] if np.any(keep) else cand[..., :1]
    res = None
    if residual_grid:
        res = (aero[:, None, None] - tvc_term(cond, tvcs)[None, None, :]
               - fin_term(cond, fins[None, :, None], alpha[:, None, None]))
    return TrimCurves(condition=cond, wind_mps=w, fin_grid_rad=fins, tvc_grid_rad=tvcs,
                      tvc_of_fin_rad=tvc_of_fin, fin_of_tvc_rad=cand, residual_m3=res)


# ---------------------------------------------------------------------------------------
# Key points (Fig. 15b)
# ---------------------------------------------------------------------------------------

def _nan_to_none(x):
    if isinstance(x, float) and math.isnan(x):
        return None
    return x


@dataclass(frozen=True)
class KeyPoints:
    """Key points of a trim analysis (Fig. 15b), radians and m/s; NaN = not trimmable.

    Parameters
    ----------
    fin_only_no_wind_rad : float
        (1) fin deflection trimming with no TVC and no wind (smallest magnitude within the
        fin range).
    split_tvc_rad, split_fin_rad : float
        (2) the TVC deflection (``+-split_tvc``, the sign that needs the smaller fin
        deflection) and the fin deflection it leaves, no wind.
    max_wind_fins_only_mps : float
        (3) largest wind magnitude tolerated in both directions by the fins alone within
        ``|beta_fin| <= fin_max`` (``min`` of the ``_pos``/``_neg`` values).
    max_wind_fixed_fin_tvc_mps : float
        (4) same with the fins held at ``split_fin_rad`` and the TVC free within
        ``|beta_TVC| <= tvc_max``.
    max_wind_both_mps : float
        (5) same with fins (``fin_max``) and TVC (``tvc_max``) both free.
    max_wind_*_pos_mps, max_wind_*_neg_mps : float
        The tolerated magnitude for positive and for negative v_w separately: every wind of
        ``[0, v]`` (resp. ``[-v, 0]``) is trimmable.  Capped at ``wind_search_max_mps``.
    fin_max_rad, tvc_max_rad, fin_range_rad : float
        Authorities used for (3)-(5) and the fin range used for (1)-(2).
    wind_search_max_mps : float
        Search bound of the wind magnitudes.
    notes : tuple of str
        Remarks (e.g. a bound reached).
    """

    fin_only_no_wind_rad: float
    split_tvc_rad: float
    split_fin_rad: float
    max_wind_fins_only_mps: float
    max_wind_fixed_fin_tvc_mps: float
    max_wind_both_mps: float
    max_wind_fins_only_pos_mps: float
    max_wind_fins_only_neg_mps: float
    max_wind_fixed_fin_tvc_pos_mps: float
    max_wind_fixed_fin_tvc_neg_mps: float
    max_wind_both_pos_mps: float
    max_wind_both_neg_mps: float
    fin_max_rad: float
    tvc_max_rad: float
    fin_range_rad: float
    wind_search_max_mps: float
    notes: tuple = ()

    def to_dict(self) -> dict:
        """The ``key_points`` block of ``rlvstab trim --json`` (degrees; NaN -> None)."""
        d = {
            "fin_only_no_wind_deg": math.degrees(self.fin_only_no_wind_rad),
            "split_tvc_deg": math.degrees(self.split_tvc_rad),
            "split_fin_deg": math.degrees(self.split_fin_rad),
        }
        for f in dataclasses.fields(self):
            if f.name.startswith("max_wind"):
                d[f.name] = getattr(self, f.name)
        d.update({"fin_max_deg": math.degrees(self.fin_max_rad),
                  "tvc_max_deg": math.degrees(self.tvc_max_rad),
                  "fin_range_deg": math.degrees(self.fin_range_rad),
                  "wind_search_max_mps": self.wind_search_max_mps,
                  "notes": list(self.notes)})
        return {k: _nan_to_none(v) if isinstance(v, float) else v for k, v in d.items()}


def _fin_range_bounds(alpha, fin_coef, fin_max):
    """Min and max of the fin term over ``|beta| <= fin_max`` (closed form), m^3."""
    lo_u, hi_u = -2 * fin_max - alpha, 2 * fin_max - alpha
    s_lo, s_hi = np.sin(lo_u), np.sin(hi_u)
    g_max = np.maximum(s_lo, s_hi)
    g_min = np.minimum(s_lo, s_hi)
    # interior extrema of sin(u): maxima at pi/2 + 2k pi, minima at -pi/2 + 2k pi
    k_max = np.ceil((lo_u - math.pi / 2) / (2 * math.pi))
    g_max = np.where(math.pi / 2 + 2 * math.pi * k_max <= hi_u, 1.0, g_max)
    k_min = np.ceil((lo_u + math.pi / 2) / (2 * math.pi))
    g_min = np.where(-math.pi / 2 + 2 * math.pi * k_min <= hi_u, -1.0, g_min)
    a = 0.5 * fin_coef * (g_min - np.sin(alpha))
    b = 0.5 * fin_coef * (g_max - np.sin(alpha))
    return np.minimum(a, b), np.maximum(a, b)


def _margins(cond, c_n, x_cp, wind, split_fin, fin_max, tvc_max):
    """Trimmability margins (>= 0: trimmable) of points (3), (4), (5) at the given winds."""
    alpha = perturbed_alpha(cond.alpha0_rad, cond.airspeed_mps, wind)
    aero = aero_term(cond, c_n, alpha, x_cp)
    f_lo, f_hi = _fin_range_bounds(alpha, cond.fin_coefficient_m3, fin_max)
    t_auth = abs(cond.tvc_coefficient_m3) * math.sin(tvc_max)
    h3 = np.minimum(aero - f_lo, f_hi - aero)
    if math.isnan(split_fin):
        h4 = np.full(np.shape(aero), np.nan)
    else:
        h4 = t_auth - np.abs(aero - fin_term(cond, split_fin, alpha))
    h5 = np.minimum(aero - f_lo + t_auth, f_hi + t_auth - aero)
    return np.stack([h3, h4, h5])


def _tolerated_winds(cond, c_n, x_cp, split_fin, fin_max, tvc_max, v_max, step):
    """Tolerated wind magnitude per criterion (3, 4, 5) and per sign: array (3, 2).

    Scan ``[0, v_max]`` with ``step``, then refine the first loss of trimmability by the
    Illinois (modified regula falsi) method, vectorised over the six brackets, to 1e-9 m/s.
    """
    n = int(math.ceil(v_max / step)) + 1
    mags = np.linspace(0.0, v_max, n)
    out = np.full((3, 2), np.nan)
    lo, hi = np.zeros((3, 2)), np.ones((3, 2))
    h_lo, h_hi = np.ones((3, 2)), -np.ones((3, 2))
    todo = np.zeros((3, 2), bool)
    for j, sgn in enumerate((1.0, -1.0)):
        h = _margins(cond, c_n, x_cp, sgn * mags, split_fin, fin_max, tvc_max)   # (3, n)
        for i in range(3):
            hi_ = h[i]
            if np.isnan(hi_[0]) or hi_[0] < 0:
                continue
            bad = np.flatnonzero(~(hi_ >= 0))
            if bad.size == 0:
                out[i, j] = v_max
                continue
            k = bad[0]
            lo[i, j], hi[i, j] = mags[k - 1], mags[k]
            h_lo[i, j] = hi_[k - 1]
            h_hi[i, j] = hi_[k] if np.isfinite(hi_[k]) else -1.0
            todo[i, j] = True
    if np.any(todo):
        signs = np.array([1.0, -1.0])[None, :]
        side = np.zeros((3, 2), int)
        for it in range(100):
            # Illinois step (falls back to bisection every 8th iteration for robustness)
            den = h_lo - h_hi
            mid = np.where((den > 0) & (it % 8 != 7),
                           lo + h_lo * (hi - lo) / np.where(den > 0, den, 1.0),
                           0.5 * (lo + hi))
            mid = np.clip(mid, lo, hi)
            w = (signs * mid).ravel()                                       # (6,)
            hm = _margins(cond, c_n, x_cp, w, split_fin, fin_max, tvc_max)  # (3, 6)
            hm = np.stack([hm[i].reshape(3, 2)[i] for i in range(3)])       # (3, 2)
            ok = hm >= 0
            hm = np.where(np.isfinite(hm), hm, -1.0)
            upd_lo = todo & ok
            upd_hi = todo & ~ok
            # Illinois: halve the retained end's value when the same end is kept twice
            h_hi = np.where(upd_lo & (side == 1), 0.5 * h_hi, h_hi)
            h_lo = np.where(upd_hi & (side == -1), 0.5 * h_lo, h_lo)
            lo, h_lo = np.where(upd_lo, mid, lo), np.where(upd_lo, hm, h_lo)
            hi, h_hi = np.where(upd_hi, mid, hi), np.where(upd_hi, hm, h_hi)
            side = np.where(upd_lo, 1, np.where(upd_hi, -1, side))
            if np.all(~todo | (hi - lo < 1e-9)):
                break
        out = np.where(todo, lo, out)
    return out


def key_points(cond: FlightCondition, c_n: CNCallable, fin_max_rad: float = 30 * DEG,
               tvc_max_rad: float = 15 * DEG, split_tvc_rad: float = 10 * DEG,
               fin_range_rad: float = 40 * DEG, x_cp: CNCallable | None = None,
               wind_search_max_mps: float = 100.0, wind_step_mps: float = 0.25) -> KeyPoints:
    """Key points (1)-(5) of Fig. 15b (exact, from the closed forms + bisection in wind).

    Parameters
    ----------
    cond : FlightCondition
    c_n : callable
        ``c_n(alpha_eff_rad, mach)``.
    fin_max_rad : float
        Fin authority for (3)-(5) (``--fin-max``, default 30 deg).
    tvc_max_rad : float
        TVC authority for (4)-(5) (``--tvc-max``, default 15 deg).
    split_tvc_rad : float
        TVC deflection of the split point (2) (``--split-tvc``, default 10 deg).
    fin_range_rad : float
        Fin range searched for (1)-(2) (the plot range, default 40 deg); ``fin_max_rad`` must
        not exceed it.
    x_cp : callable, optional
        ``x_cp(alpha_eff_rad, mach)``.
    wind_search_max_mps : float
        Largest wind magnitude searched (result capped there, with a note).
    wind_step_mps : float
        Step of the scan before the bisection (features narrower than this can be missed).

    Returns
    -------
    KeyPoints
    """
    if not (0 < fin_range_rad <= math.pi / 2):
        raise ConfigError("fin range must be in (0, 90] deg", source="fin_range",
                          value=math.degrees(fin_range_rad))
    if not (0 < fin_max_rad <= fin_range_rad * (1 + 1e-12)):
        raise ConfigError(f"fin authority must be in (0, {math.degrees(fin_range_rad):g}] deg "
                          f"(the trim-curve fin range), got {math.degrees(fin_max_rad):g} deg",
                          source="--fin-max", value=math.degrees(fin_max_rad))
    if not (0 < tvc_max_rad < math.pi / 2):
        raise ConfigError(f"TVC authority must be in (0, 90) deg, got "
                          f"{math.degrees(tvc_max_rad):g} deg", source="--tvc-max",
                          value=math.degrees(tvc_max_rad))
    if not (0 <= split_tvc_rad <= tvc_max_rad * (1 + 1e-12)):
        raise ConfigError(f"split TVC deflection must be in [0, {math.degrees(tvc_max_rad):g}]"
                          f" deg (the TVC authority), got {math.degrees(split_tvc_rad):g} deg",
                          source="--split-tvc", value=math.degrees(split_tvc_rad))
    if not (wind_search_max_mps > 0 and wind_step_mps > 0):
        raise ConfigError("wind search bound and step must be > 0", source="wind_search",
                          value=(wind_search_max_mps, wind_step_mps))
    notes = []
    p1 = float(fin_for_tvc(cond, c_n, 0.0, 0.0, fin_range_rad, x_cp))
    cands = fin_for_tvc(cond, c_n, np.array([split_tvc_rad, -split_tvc_rad]), 0.0,
                        fin_range_rad, x_cp)
    mag = np.where(np.isnan(cands), np.inf, np.abs(cands))
    j = int(np.argmin(mag))
    if np.isinf(mag[j]):
        split_tvc, split_fin = math.nan, math.nan
        notes.append("split point: no fin deflection within the fin range trims with "
                     f"+-{math.degrees(split_tvc_rad):g} deg of TVC")
    else:
        split_tvc = split_tvc_rad if j == 0 else -split_tvc_rad
        split_fin = float(cands[j])
    if math.isnan(p1):
        notes.append("not trimmable by fins alone without wind within the fin range")
    tol = _tolerated_winds(cond, c_n, x_cp, split_fin, fin_max_rad, tvc_max_rad,
                           wind_search_max_mps, wind_step_mps)
    names = ("fins only", "fixed fin + TVC", "fins + TVC")
    for i in range(3):
        for j, s in enumerate(("+", "-")):
            if tol[i, j] >= wind_search_max_mps:
                notes.append(f"{names[i]}: trimmable up to the search bound "
                             f"{s}{wind_search_max_mps:g} m/s")
    both_sides = np.where(np.any(np.isnan(tol), axis=1), np.nan, np.min(tol, axis=1))
    return KeyPoints(
        fin_only_no_wind_rad=p1, split_tvc_rad=split_tvc, split_fin_rad=split_fin,
        max_wind_fins_only_mps=float(both_sides[0]),
        max_wind_fixed_fin_tvc_mps=float(both_sides[1]),
        max_wind_both_mps=float(both_sides[2]),
        max_wind_fins_only_pos_mps=float(tol[0, 0]), max_wind_fins_only_neg_mps=float(tol[0, 1]),
        max_wind_fixed_fin_tvc_pos_mps=float(tol[1, 0]),
        max_wind_fixed_fin_tvc_neg_mps=float(tol[1, 1]),
        max_wind_both_pos_mps=float(tol[2, 0]), max_wind_both_neg_mps=float(tol[2, 1]),
        fin_max_rad=float(fin_max_rad), tvc_max_rad=float(tvc_max_rad),
        fin_range_rad=float(fin_range_rad), wind_search_max_mps=float(wind_search_max_mps),
        notes=tuple(notes))


# ---------------------------------------------------------------------------------------
# Corner cases and the whole analysis
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class CornerCase:
    """Key points (and optionally curves) for one (mu_alpha, mu_f) scaling (Fig. 16)."""

    mu_alpha_scale: float
    mu_f_scale: float
    key_points: KeyPoints
    curves: TrimCurves | None = None
    label: str = ""

    def to_dict(self) -> dict:
        """``{"mu_alpha_scale", "mu_f_scale", "label", "key_points": {...}}``."""
        return {"mu_alpha_scale": self.mu_alpha_scale, "mu_f_scale": self.mu_f_scale,
                "label": self.label, "key_points": self.key_points.to_dict()}


def corner_cases(cond: FlightCondition, c_n: CNCallable, wind_mps=None,
                 scales: Sequence[float] = (0.7, 1.0, 1.3), with_curves: bool = True,
                 x_cp: CNCallable | None = None, curve_kwargs: Mapping | None = None,
                 **key_kwargs) -> list[CornerCase]:
    """Key points (and curves) on the grid ``scales x scales`` of (mu_alpha, mu_f) factors.

    The paper's two named cases (Fig. 16) are part of the default 3x3 grid and carry the
    labels of :data:`NAMED_CORNERS`.  Scales are absolute (they replace the condition's).

    Returns
    -------
    list of CornerCase
        Ordered by mu_alpha_scale, then mu_f_scale.
    """
    out = []
    for ka in scales:
        for kf in scales:
            c = cond.scaled(ka, kf)
            kp = key_points(c, c_n, x_cp=x_cp, **key_kwargs)
            cur = None
            if with_curves and wind_mps is not None:
                cur = trim_curves(c, c_n, wind_mps, x_cp=x_cp, **dict(curve_kwargs or {}))
            out.append(CornerCase(float(ka), float(kf), kp, cur,
                                  NAMED_CORNERS.get((round(ka, 6), round(kf, 6)), "")))
    return out


@dataclass(frozen=True)
class TrimAnalysis:
    """Nominal curves and key points plus the corner cases at one flight condition."""

    condition: FlightCondition
    curves: TrimCurves
    key_points: KeyPoints
    corners: tuple = ()

    def to_dict(self, include_corner_curves: bool = False) -> dict:
        """The JSON document of ``rlvstab trim --json`` (issue 6)."""
        corners = []
        for c in self.corners:
            d = c.to_dict()
            if include_corner_curves and c.curves is not None:
                d["curves"] = c.curves.to_list()
            corners.append(d)
        return {"t_s": self.condition.t_s, "condition": self.condition.to_dict(),
                "key_points": self.key_points.to_dict(), "corners": corners,
                "curves": self.curves.to_list()}


def analyse_trim(cond: FlightCondition, c_n: CNCallable, wind_mps=np.arange(-15.0, 46.0, 5.0),
                 fin_max_rad: float = 30 * DEG, tvc_max_rad: float = 15 * DEG,
                 split_tvc_rad: float = 10 * DEG, fin_range_rad: float = 40 * DEG,
                 tvc_range_rad: float = 15 * DEG, n_fin: int = 121, n_tvc: int = 61,
                 corners: bool = False, x_cp: CNCallable | None = None,
                 residual_grid: bool = False) -> TrimAnalysis:
    """Curves (ranges ``fin_range``/``tvc_range``), key points and optionally the 3x3 corners.

    Returns
    -------
    TrimAnalysis
    """
    ck = dict(fin_max_rad=fin_range_rad, tvc_max_rad=tvc_range_rad, n_fin=n_fin, n_tvc=n_tvc,
              residual_grid=residual_grid)
    kk = dict(fin_max_rad=fin_max_rad, tvc_max_rad=tvc_max_rad, split_tvc_rad=split_tvc_rad,
              fin_range_rad=fin_range_rad)
    curves = trim_curves(cond, c_n, wind_mps, x_cp=x_cp, **ck)
    kp = key_points(cond, c_n, x_cp=x_cp, **kk)
    cc = ()
    if corners:
        cc = tuple(corner_cases(cond, c_n, wind_mps, x_cp=x_cp, curve_kwargs=ck, **kk))
    return TrimAnalysis(condition=cond, curves=curves, key_points=kp, corners=cc)


# ---------------------------------------------------------------------------------------
# Trajectory helpers: Q alpha wind sweep (Fig. 14), default times, condition at a time
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class QAlphaSweep:
    """Q alpha histories under constant normal winds (Fig. 14).

    Parameters
    ----------
    t_s : numpy.ndarray
        Times, s (n_t).
    wind_mps : numpy.ndarray
        Winds (n_w).
    q_alpha_pa_rad : numpy.ndarray
        (n_w, n_t) ``Q alpha_eff`` with alpha perturbed by Eq. (57), first quadrant, Pa rad.
    launch_peak_pa_rad, recovery_peak_pa_rad : numpy.ndarray
        (n_w) peaks before / after ``split_time_s``.
    launch_peak_t_s, recovery_peak_t_s : numpy.ndarray
        (n_w) times of the peaks.
    split_time_s : float
        Time separating launch from recovery (e.g. apogee or separation).
    """

    t_s: np.ndarray
    wind_mps: np.ndarray
    q_alpha_pa_rad: np.ndarray
    launch_peak_pa_rad: np.ndarray
    launch_peak_t_s: np.ndarray
    recovery_peak_pa_rad: np.ndarray
    recovery_peak_t_s: np.ndarray
    split_time_s: float

    def to_dict(self) -> dict:
        """Peaks per wind (the histories are left out; use the arrays)."""
        return {"wind_mps": self.wind_mps.tolist(), "split_time_s": self.split_time_s,
                "launch_peak_pa_rad": self.launch_peak_pa_rad.tolist(),
                "launch_peak_t_s": self.launch_peak_t_s.tolist(),
                "recovery_peak_pa_rad": self.recovery_peak_pa_rad.tolist(),
                "recovery_peak_t_s": self.recovery_peak_t_s.tolist()}


def q_alpha_wind_sweep(t_s, q_pa, alpha_rad, airspeed_mps, wind_mps, split_time_s: float,
                       beta_rad=0.0) -> QAlphaSweep:
    """Q alpha along a trajectory for each constant normal wind (Fig. 14, Eq. 57).

    alpha is perturbed by Eq. (57) at every time; ``alpha_eff = arccos(cos(alpha) cos(beta))``
    (Eq. 14) is reduced to the first quadrant; Q is kept (the paper perturbs the angle only).

    Parameters
    ----------
    t_s, q_pa, alpha_rad, airspeed_mps : array_like
        Trajectory columns (n_t).
    wind_mps : array_like
        Winds (n_w), strictly increasing.
    split_time_s : float
        Launch peak searched at ``t < split``, recovery peak at ``t >= split``.
    beta_rad : array_like
        Sideslip column (default 0).

    Returns
    -------
    QAlphaSweep
    """
    from rlvstab.analysis.effectiveness import q_alpha

    w = _check_grid(wind_mps, 40 * DEG, 15 * DEG)
    t = np.asarray(t_s, float)
    v = np.maximum(np.asarray(airspeed_mps, float), 1e-9)
    a = perturbed_alpha(np.asarray(alpha_rad, float)[None, :], v[None, :], w[:, None])
    aeff = alpha_eff_from_angles(a, beta_rad)
    qa = q_alpha(np.asarray(q_pa, float)[None, :], aeff)
    peaks = []
    for sel in (t < split_time_s, t >= split_time_s):
        if not np.any(sel):
            peaks.append((np.full(w.size, np.nan), np.full(w.size, np.nan)))
            continue
        sub = np.where(sel[None, :], qa, -np.inf)
        i = np.argmax(sub, axis=1)
        peaks.append((qa[np.arange(w.size), i], t[i]))
    return QAlphaSweep(t_s=t, wind_mps=w, q_alpha_pa_rad=qa,
                       launch_peak_pa_rad=peaks[0][0], launch_peak_t_s=peaks[0][1],
                       recovery_peak_pa_rad=peaks[1][0], recovery_peak_t_s=peaks[1][1],
                       split_time_s=float(split_time_s))


def default_trim_times(t_s, q_alpha_pa_rad, thrust_n, events: Mapping[str, float]
                       ) -> dict:
    """The paper's two trim times (Fig. 15) found on a trajectory.

    Parameters
    ----------
    t_s, q_alpha_pa_rad, thrust_n : array_like
        Trajectory columns.
    events : Mapping[str, float]
        Mission events; ``recovery_start`` (re-ignition) is used if present, else the first
        time after ``separation`` (or ``meco``) where the thrust becomes positive.

    Returns
    -------
    dict
        ``{"reignition_s": float or None, "max_recovery_q_alpha_s": float or None}`` (the
        maximum of Q alpha after the re-ignition; the paper: 288 s and 335 s).
    """
    t = np.asarray(t_s, float)
    qa = np.asarray(q_alpha_pa_rad, float)
    th = np.asarray(thrust_n, float)
    t_re = events.get("recovery_start")
    if t_re is None:
        t0 = events.get("separation", events.get("meco", -math.inf))
        on = np.flatnonzero((t > t0) & (th > 0))
        t_re = float(t[on[0]]) if on.size and math.isfinite(t0) else None
    t_max = None
    if t_re is not None:
        sel = t >= t_re
        if np.any(sel):
            t_max = float(t[sel][np.argmax(qa[sel])])
    return {"reignition_s": None if t_re is None else float(t_re),
            "max_recovery_q_alpha_s": t_max}


def condition_at(columns: Mapping[str, Any], t_s: float, vehicle: Any,
                 q_min_pa: float = 1.0, source: str = "--t") -> FlightCondition:
    """Flight condition at time ``t_s`` of a trajectory (linear interpolation of the columns).

    Parameters
    ----------
    columns : Mapping[str, array_like]
        Trajectory columns including ``t_s`` (or ``time_s``) and those of
        :meth:`FlightCondition.from_state`.
    t_s : float
        Time, s.
    vehicle : object
        Geometry (see :meth:`FlightCondition.from_state`).
    q_min_pa : float
        Dynamic pressure below which trim is meaningless (default 1 Pa).
    source : str
        Flag named in errors.

    Raises
    ------
    ConfigError
        ``t_s`` outside the trajectory, or Q < q_min there (the message names the nearest
        time with Q >= q_min).
    """
    t = np.asarray(columns["t_s"] if "t_s" in columns else columns["time_s"], float)
    if not (math.isfinite(t_s) and t[0] <= t_s <= t[-1]):
        raise ConfigError(f"time {t_s:g} s is outside the trajectory [{t[0]:g}, {t[-1]:g}] s",
                          source=source, value=t_s)
    names = ("q_pa", "mach", "alpha_rad", "speed_air_mps", "thrust_n", "x_cg_m", "x_cp_m",
             "configuration")
    row = {"t_s": float(t_s)}
    for n in names:
        if n in columns:
            col = np.asarray(columns[n], float)
            if n == "configuration":
                row[n] = float(col[min(np.searchsorted(t, t_s), t.size - 1)])
            elif n == "alpha_rad":   # interpolate the angle without the +-pi jump
                un = np.unwrap(col)
                row[n] = float(wrap_pi(np.interp(t_s, t, un)))
            else:
                row[n] = float(np.interp(t_s, t, col))
    q = np.asarray(columns["q_pa"], float)
    if row["q_pa"] < q_min_pa:
        ok = np.flatnonzero(q >= q_min_pa)
        hint = ""
        if ok.size:
            j = ok[np.argmin(np.abs(t[ok] - t_s))]
            hint = f"; the nearest time in the atmosphere is {t[j]:.1f} s (Q = {q[j]:.0f} Pa)"
        raise ConfigError(f"dynamic pressure at t = {t_s:g} s is {row['q_pa']:.3g} Pa (< "
                          f"{q_min_pa:g} Pa): no aerodynamic moment to trim{hint}",
                          source=source, value=t_s)
    return FlightCondition.from_state(row, vehicle)


def wrap_pi(a):
    """Wrap angles to (-pi, pi]."""
    a = np.asarray(a, float)
    return np.where((a + math.pi) % (2 * math.pi) == 0, math.pi,
                    (a + math.pi) % (2 * math.pi) - math.pi)
