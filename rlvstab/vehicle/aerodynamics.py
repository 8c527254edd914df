"""Aerodynamics of the booster: tables and Eqs. (10)-(20) of the paper (Sec. II.C).

Sign convention (team contract):

* tables give C_D, C_L and x_CP against the effective angle of attack alpha_eff in
  [0, pi] (Eq. 14) and Mach; body-axis coefficients are
  C_N = C_L cos(a) + C_D sin(a) (Eq. 19) and C_A = C_D cos(a) - C_L sin(a);
* body force F_b = -Q S_ref [C_A, C_N v_y / v_perp, C_N v_z / v_perp], with
  v_perp = sqrt(v_y^2 + v_z^2) of the body-frame air-relative velocity (C_N >= 0 opposes
  the crossflow); equivalent to Eqs. (13) and (15);
* moment (Eq. 16) M_b = (x_CP - x_CG) e_x x F_b, stations x from the first-stage base
  (0.66 m above the nozzle exit), positive towards the nose.

The hot-path functions take and return plain Python floats; the ``*_array`` methods are
the vectorised versions for analysis.  Only :func:`load_aero_table` (and
:func:`default_tables`, which calls it) reads files.
"""

from __future__ import annotations

import csv
import math
from bisect import bisect_right
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import NamedTuple

import numpy as np

from rlvstab.errors import ConfigError
from rlvstab.vehicle.angles import aero_angles  # noqa: F401  (re-exported, Eqs. 12, 14)
from rlvstab.vehicle.angles import alpha_first_quadrant

__all__ = [
    "AeroTable", "AeroTables", "COLUMNS", "bilinear_cell", "load_aero_table", "default_tables",
    "dynamic_pressure", "aero_angles", "aero_force_body", "aero_moment_body",
    "heat_flux_sutton_graves", "q_alpha",
]

#: Columns of an aerodynamic table file (long format, one row per grid point).
COLUMNS = ("alpha_deg", "mach", "cd", "cl", "xcp_m")

_PI = math.pi
_GRID_TOL = 1e-9
_SCALAR_TYPES = (float, int)


def _is_scalar(x) -> bool:
    """True for a Python or numpy scalar (or 0-d array)."""
    return type(x) in _SCALAR_TYPES or np.ndim(x) == 0


# --------------------------------------------------------------------------------------
# Table
# --------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class AeroTable:
    """Aerodynamic coefficients against alpha_eff and Mach (paper Sec. II.C, Figs. 2-3).

    Bilinear interpolation; Mach is clamped to the table range and alpha_eff to
    [0, pi].  x_CP at 0 and 180 deg is whatever the table holds (the shipped tables
    extrapolate it linearly from the adjacent interval, as the paper does).

    Parameters
    ----------
    alpha_rad : ndarray, shape (n_a,)
        Strictly increasing effective angles of attack, rad, from 0 to pi.
    mach : ndarray, shape (n_m,)
        Strictly increasing Mach numbers (n_m >= 1).
    cd, cl : ndarray, shape (n_a, n_m)
        Drag and lift coefficients (Eq. 13) on S_ref.
    xcp_m : ndarray, shape (n_a, n_m)
        Centre of pressure, m from the first-stage base (Eq. 16).
    name : str, optional
        Label (file name), for messages.
    """

    alpha_rad: np.ndarray
    mach: np.ndarray
    cd: np.ndarray
    cl: np.ndarray
    xcp_m: np.ndarray
    name: str = ""

    def __post_init__(self):
        arrays = {}
        for key in ("alpha_rad", "mach", "cd", "cl", "xcp_m"):
            arr = np.array(getattr(self, key), dtype=float)
            arr.flags.writeable = False
            arrays[key] = arr
            object.__setattr__(self, key, arr)
        a, m = arrays["alpha_rad"], arrays["mach"]
        if a.ndim != 1 or a.size < 2 or np.any(np.diff(a) <= 0.0):
            raise ValueError("alpha_rad must be 1-D, strictly increasing, with >= 2 values")
        if m.ndim != 1 or m.size < 1 or np.any(np.diff(m) <= 0.0):
            raise ValueError("mach must be 1-D, strictly increasing, with >= 1 value")
        for key in ("cd", "cl", "xcp_m"):
            if arrays[key].shape != (a.size, m.size):
                raise ValueError(f"{key} must have shape ({a.size}, {m.size}), got "
                                 f"{arrays[key].shape}")
        # Plain-Python copies for the fast scalar path (a single Mach column is duplicated
        # so that every lookup has a cell).
        m_list = m.tolist()
        cd, cl, xcp = (arrays[k].tolist() for k in ("cd", "cl", "xcp_m"))
        if len(m_list) == 1:
            m_list = [m_list[0], m_list[0] + 1.0]
            cd, cl, xcp = ([[r[0], r[0]] for r in t] for t in (cd, cl, xcp))
        a_list = a.tolist()
        set_ = object.__setattr__
        set_(self, "_a", a_list)
        set_(self, "_m", m_list)
        set_(self, "_a_inv", [1.0 / (a_list[i + 1] - a_list[i]) for i in range(len(a_list) - 1)])
        set_(self, "_m_inv", [1.0 / (m_list[j + 1] - m_list[j]) for j in range(len(m_list) - 1)])
        set_(self, "_a_lo", a_list[0])
        set_(self, "_a_hi", a_list[-1])
        set_(self, "_m_lo", m_list[0])
        set_(self, "_m_hi", m_list[-1])
        set_(self, "_a_np", np.asarray(a_list))
        set_(self, "_m_np", np.asarray(m_list))
        set_(self, "_cube", np.array([cd, cl, xcp], dtype=float))
        set_(self, "_scalar_args", (a_list, m_list, self._a_inv, self._m_inv, cd, cl, xcp))
        set_(self, "_kernel_args", tuple(np.array(v, dtype=float) for v in self._scalar_args))

    # ---- fast scalar path -------------------------------------------------------------
    def coefficients(self, alpha_eff_rad: float, mach: float) -> tuple[float, float, float]:
        """Drag, lift and centre of pressure at one point (bilinear, hot path).

        Parameters
        ----------
        alpha_eff_rad : float
            Effective angle of attack (Eq. 14), rad; clamped to the table range [0, pi].
        mach : float
            Mach number; clamped to the table range.

        Returns
        -------
        cd, cl, xcp_m : float
            C_D, C_L (Eq. 13) and x_CP in m from the first-stage base (Eq. 16).
        """
        # (bisect_right - 1 is -1 below the grid and past the last cell at or above its end)
        return bilinear_cell(bisect_right(self._a, alpha_eff_rad) - 1,
                             bisect_right(self._m, mach) - 1, alpha_eff_rad, mach,
                             *self._scalar_args)

    def kernel_args(self) -> tuple:
        """The arguments of :func:`bilinear_cell` after the point, as numpy arrays (the
        same values as the lists of :meth:`coefficients`), for compiled callers."""
        return self._kernel_args

    # ---- vectorised ----------------------------------------------------------------------
    def _interpolate(self, tables, alpha_eff_rad, mach) -> list:
        """Bilinear interpolation of each ``(n_a, n_m)`` array of ``tables`` (on the grid
        of the fast path, a single Mach column duplicated) at the broadcast points,
        alpha_eff and Mach clamped to the table range."""
        a, m = np.broadcast_arrays(np.asarray(alpha_eff_rad, dtype=float),
                                   np.asarray(mach, dtype=float))
        a_tab = self._a_np
        m_tab = self._m_np
        ac = np.clip(a, a_tab[0], a_tab[-1])
        mc = np.clip(m, m_tab[0], m_tab[-1])
        i = np.clip(np.searchsorted(a_tab, ac, side="right") - 1, 0, a_tab.size - 2)
        j = np.clip(np.searchsorted(m_tab, mc, side="right") - 1, 0, m_tab.size - 2)
        ta = (ac - a_tab[i]) / (a_tab[i + 1] - a_tab[i])
        tm = (mc - m_tab[j]) / (m_tab[j + 1] - m_tab[j])
        return [t[i, j] * (1 - ta) * (1 - tm) + t[i, j + 1] * (1 - ta) * tm
                + t[i + 1, j] * ta * (1 - tm) + t[i + 1, j + 1] * ta * tm for t in tables]

    def coefficients_array(self, alpha_eff_rad, mach):
        """Vectorised :meth:`coefficients` (broadcasting arrays).

        Parameters
        ----------
        alpha_eff_rad : array_like
            Effective angles of attack, rad (clamped to [0, pi]).
        mach : array_like
            Mach numbers (clamped to the table range).

        Returns
        -------
        cd, cl, xcp_m : ndarray
            Arrays of the broadcast shape.
        """
        out = self._interpolate(self._cube, alpha_eff_rad, mach)
        return out[0], out[1], out[2]

    def c_n(self, alpha_eff_rad, mach):
        """Normal-force coefficient C_N = C_L cos(a) + C_D sin(a) (Eq. 19).

        Parameters
        ----------
        alpha_eff_rad, mach : float or array_like
            Effective angle of attack (rad) and Mach number.

        Returns
        -------
        float or ndarray
            C_N (>= 0 opposes the crossflow); a float for scalar input.
        """
        if _is_scalar(alpha_eff_rad) and _is_scalar(mach):
            a = min(max(float(alpha_eff_rad), 0.0), _PI)
            cd, cl, _ = self.coefficients(a, float(mach))
            return cl * math.cos(a) + cd * math.sin(a)
        cd, cl, _ = self.coefficients_array(alpha_eff_rad, mach)
        a = np.clip(np.asarray(alpha_eff_rad, dtype=float), 0.0, _PI)
        return cl * np.cos(a) + cd * np.sin(a)

    def c_n_alpha(self, alpha_eff_rad, mach, step_rad: float = math.radians(0.25)):
        """Normal-load gradient C_N_alpha = dC_N/dalpha, per rad (Eqs. 17-19).

        Central difference of :meth:`c_n` over +-``step_rad`` (one-sided at 0 and pi, where
        C_N, odd about both ends in the pitch plane, gives the pitch-plane slope).  Near
        180 deg C_N_alpha < 0 (C_N falls to 0 at pi), so that mu_alpha of Eq. (17) is
        positive (unstable) there when x_CP < x_CG.

        Parameters
        ----------
        alpha_eff_rad, mach : float or array_like
            Effective angle of attack (rad) and Mach number.
        step_rad : float, optional
            Half-width of the difference, rad.

        Returns
        -------
        float or ndarray
            dC_N/dalpha, 1/rad.
        """
        if _is_scalar(alpha_eff_rad) and _is_scalar(mach):  # fast scalar path
            a = min(max(float(alpha_eff_rad), 0.0), _PI)
            lo = a - step_rad if a - step_rad > 0.0 else 0.0
            hi = a + step_rad if a + step_rad < _PI else _PI
            m = float(mach)
            return (self.c_n(hi, m) - self.c_n(lo, m)) / (hi - lo)
        a = np.clip(np.asarray(alpha_eff_rad, dtype=float), 0.0, _PI)
        lo = np.maximum(a - step_rad, 0.0)
        hi = np.minimum(a + step_rad, _PI)
        d = (np.asarray(self.c_n(hi, mach)) - np.asarray(self.c_n(lo, mach))) / (hi - lo)
        return float(d) if np.ndim(d) == 0 else d

    def c_n_alpha_knots(self, alpha_eff_rad, mach):
        """Continuous normal-load gradient dC_N/dalpha for linear design, per rad (Eq. 19).

        The table's C_N (Eq. 19 at the grid points) is a sampling of a smooth curve; the
        slope of its piecewise-linear interpolant, which :meth:`c_n_alpha` differences over
        +-0.25 deg, jumps at every alpha knot.  Here the slope is estimated at each knot
        ``a_i`` by the three-point formula (exact for a quadratic C_N, also on an uneven
        grid)::

            C_N'(a_i) = (h_+ s_- + h_- s_+) / (h_- + h_+),

        with ``s_-, s_+`` the slopes and ``h_-, h_+`` the widths of the intervals on either
        side, and the slope of the end interval at 0 and pi (second-order there because
        C_N is odd about both ends in the pitch plane); between knots, and in Mach, the
        knot slopes are interpolated bilinearly, so the gradient is continuous in alpha
        and Mach.  Used for the gain design of Eq. (52) (mu_alpha of Eq. 17); the flight
        paths do not call it.

        Parameters
        ----------
        alpha_eff_rad, mach : float or array_like
            Effective angle of attack (rad, clamped to [0, pi]) and Mach number (clamped
            to the table range).

        Returns
        -------
        float or ndarray
            dC_N/dalpha, 1/rad; a float for scalar input.
        """
        a_tab = self._a_np
        cd, cl = self._cube[0], self._cube[1]
        ca, sa = np.cos(a_tab)[:, None], np.sin(a_tab)[:, None]
        cn = cl * ca + cd * sa                                    # (n_a, n_m), Eq. (19)
        h = np.diff(a_tab)[:, None]
        s = np.diff(cn, axis=0) / h                               # interval slopes
        knot = np.empty_like(cn)
        knot[0], knot[-1] = s[0], s[-1]
        knot[1:-1] = (h[1:] * s[:-1] + h[:-1] * s[1:]) / (h[:-1] + h[1:])
        d = self._interpolate((knot,), alpha_eff_rad, mach)[0]
        return float(d) if np.ndim(d) == 0 else d


class AeroTables(NamedTuple):
    """The two configurations' tables (paper Figs. 2 and 3)."""

    full_vehicle: AeroTable
    first_stage: AeroTable


# --------------------------------------------------------------------------------------
# Loader
# --------------------------------------------------------------------------------------
def _number(text, src, row, col):
    try:
        x = float(text)
    except (TypeError, ValueError):
        raise ConfigError(f"row {row}: value {text!r} is not a number; allowed: a finite "
                          "decimal number", source=src, key=col, value=text) from None
    if not math.isfinite(x):
        raise ConfigError(f"row {row}: value {text!r} is not finite; allowed: a finite number",
                          source=src, key=col, value=text)
    return x


def load_aero_table(path) -> AeroTable:
    """Read and validate an aerodynamic table file (paper Sec. II.C).

    Format: CSV with the header ``alpha_deg, mach, cd, cl, xcp_m`` (any column order), one
    row per grid point, sorted by alpha then Mach; the grid must be complete (every Mach
    at every alpha), alpha must run from 0 to 180 deg, Mach >= 0, C_D >= 0, all values
    finite.  x_CP is in m from the first-stage base.

    Parameters
    ----------
    path : str or Path
        CSV file.

    Returns
    -------
    AeroTable

    Raises
    ------
    ConfigError
        Naming the file, the column/row, the value and what is allowed.
    """
    p = Path(path)
    src = str(p)
    if not p.is_file():
        raise ConfigError("aero table file not found; allowed: an existing CSV file with "
                          "columns " + ", ".join(COLUMNS), source=src)
    try:
        with p.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read aero table ({exc}); allowed: a UTF-8 CSV file",
                          source=src) from None
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise ConfigError("aero table is empty; allowed: a header " + ", ".join(COLUMNS)
                          + " and one row per grid point", source=src)
    header = [c.strip() for c in rows[0]]
    missing = [c for c in COLUMNS if c not in header]
    extra = [c for c in header if c not in COLUMNS]
    if missing or extra or len(header) != len(set(header)):
        what = []
        if missing:
            what.append("missing " + ", ".join(missing))
        if extra:
            what.append("unexpected " + ", ".join(repr(c) for c in extra))
        if len(header) != len(set(header)):
            what.append("duplicated column")
        raise ConfigError(f"bad header ({'; '.join(what)}); allowed: exactly the columns "
                          + ", ".join(COLUMNS), source=src, key="header", value=",".join(header))
    idx = [header.index(c) for c in COLUMNS]
    data = []
    for n, r in enumerate(rows[1:], start=2):
        if len(r) != len(header):
            raise ConfigError(f"row {n} has {len(r)} fields; allowed: {len(header)} "
                              f"({', '.join(header)})", source=src, key=f"row {n}",
                              value=",".join(r))
        data.append([_number(r[k].strip(), src, n, COLUMNS[c]) for c, k in enumerate(idx)])
    if len(data) < 2:
        raise ConfigError("aero table has fewer than 2 data rows; allowed: a complete grid "
                          "with alpha from 0 to 180 deg", source=src)
    # Monotonic, duplicate-free ordering: alpha non-decreasing, Mach increasing per alpha.
    alphas = []
    blocks = {}
    for n, (a, m, cd, cl, x) in enumerate(data, start=2):
        if not 0.0 <= a <= 180.0 + _GRID_TOL:
            raise ConfigError(f"row {n}: alpha {a:g} deg outside [0, 180]; allowed: 0 to 180 "
                              "deg", source=src, key="alpha_deg", value=a)
        if m < 0.0:
            raise ConfigError(f"row {n}: negative Mach {m:g}; allowed: >= 0", source=src,
                              key="mach", value=m)
        if cd < 0.0:
            raise ConfigError(f"row {n}: negative drag coefficient {cd:g}; allowed: cd >= 0",
                              source=src, key="cd", value=cd)
        if alphas and a < alphas[-1]:
            raise ConfigError(f"row {n}: alpha {a:g} deg after {alphas[-1]:g} deg; allowed: "
                              "rows sorted by alpha (non-decreasing), then by Mach",
                              source=src, key="alpha_deg", value=a)
        if not alphas or a > alphas[-1]:
            alphas.append(a)
            blocks[a] = []
        block = blocks[a]
        if block and m <= block[-1][0]:
            kind = "duplicate" if m == block[-1][0] else "decreasing"
            raise ConfigError(f"row {n}: {kind} Mach {m:g} at alpha {a:g} deg (previous "
                              f"{block[-1][0]:g}); allowed: strictly increasing Mach within "
                              "each alpha", source=src, key="mach", value=m)
        block.append((m, cd, cl, x))
    machs_first = [b[0] for b in blocks[alphas[0]]]
    for a in alphas:
        ms = [b[0] for b in blocks[a]]
        if ms != machs_first:
            raise ConfigError(f"incomplete grid: alpha {a:g} deg has Mach {ms} but alpha "
                              f"{alphas[0]:g} deg has {machs_first}; allowed: the same Mach "
                              "values at every alpha", source=src, key="mach", value=a)
    if abs(alphas[0]) > _GRID_TOL or abs(alphas[-1] - 180.0) > _GRID_TOL:
        raise ConfigError(f"alpha covers {alphas[0]:g} to {alphas[-1]:g} deg; allowed: a grid "
                          "from 0 to 180 deg (alpha_eff is in [0, 180] deg, Eq. 14)",
                          source=src, key="alpha_deg", value=f"{alphas[0]:g}..{alphas[-1]:g}")
    cube = np.array([[b[1:] for b in blocks[a]] for a in alphas])  # (n_a, n_m, 3)
    return AeroTable(alpha_rad=np.radians(alphas), mach=np.array(machs_first),
                     cd=cube[:, :, 0], cl=cube[:, :, 1], xcp_m=cube[:, :, 2], name=p.name)


def default_tables() -> AeroTables:
    """The shipped reconstructed tables (``rlvstab/data/aero/*.csv``, package data).

    Returns
    -------
    AeroTables
        ``(full_vehicle, first_stage)``; see ``rlvstab/data/SOURCES_aero.md``.
    """
    base = resources.files("rlvstab") / "data" / "aero"
    out = []
    for name in ("full_vehicle.csv", "first_stage.csv"):
        with resources.as_file(base / name) as p:
            out.append(load_aero_table(p))
    return AeroTables(*out)


# --------------------------------------------------------------------------------------
# Physics (hot path, plain floats)
# --------------------------------------------------------------------------------------
def bilinear_cell(i: int, j: int, alpha_eff_rad: float, mach: float, alpha_grid, mach_grid,
                  alpha_inv, mach_inv, cd, cl, xcp) -> tuple[float, float, float]:
    """Bilinear interpolation of the three tables in cell ``(i, j)``: the one formula.

    ``i``, ``j`` are the grid indices found for alpha_eff and Mach (``bisect_right - 1``:
    -1 below the grid, the last index at or above its end); outside the grid the nearest
    edge value is taken (the point is clamped).  The tables are lists of rows (the scalar
    path of :class:`AeroTable`) or 2-D numpy arrays (compiled callers), ``*_inv`` the
    reciprocal cell widths.

    Returns
    -------
    cd, cl, xcp_m : float
    """
    last = len(alpha_grid) - 2
    ta = 0.0 if i < 0 else (1.0 if i > last else (alpha_eff_rad - alpha_grid[i]) * alpha_inv[i])
    i = 0 if i < 0 else (last if i > last else i)
    last = len(mach_grid) - 2
    tm = 0.0 if j < 0 else (1.0 if j > last else (mach - mach_grid[j]) * mach_inv[j])
    j = 0 if j < 0 else (last if j > last else j)
    cd0, cl0, xc0 = cd[i], cl[i], xcp[i]
    cd1, cl1, xc1 = cd[i + 1], cl[i + 1], xcp[i + 1]
    j1 = j + 1
    ua = 1.0 - ta
    um = 1.0 - tm
    w00 = ua * um
    w01 = ua * tm
    w10 = ta * um
    w11 = ta * tm
    return (cd0[j] * w00 + cd0[j1] * w01 + cd1[j] * w10 + cd1[j1] * w11,
            cl0[j] * w00 + cl0[j1] * w01 + cl1[j] * w10 + cl1[j1] * w11,
            xc0[j] * w00 + xc0[j1] * w01 + xc1[j] * w10 + xc1[j1] * w11)


def dynamic_pressure(rho: float, speed: float) -> float:
    """Dynamic pressure Q = rho |v_air|^2 / 2, Pa (Eq. 10).

    Parameters
    ----------
    rho : float
        Air density, kg/m^3.
    speed : float
        Air-relative speed |v_air|, m/s.

    Returns
    -------
    float
        Q, Pa.
    """
    return 0.5 * rho * speed * speed


def aero_force_body(q: float, s_ref: float, cd: float, cl: float, alpha_eff: float,
                    vx: float, vy: float, vz: float) -> tuple[float, float, float]:
    """Aerodynamic force in the body frame (Eqs. 13 and 15, contract sign convention).

    F_b = -Q S_ref [C_A, C_N v_y/v_perp, C_N v_z/v_perp] with C_A = C_D cos(a) - C_L sin(a),
    C_N = C_L cos(a) + C_D sin(a) (Eq. 19): drag along -v_air, lift normal to it in the
    plane of x_b and v_air.  For v_perp = 0 the normal force is zero.

    Parameters
    ----------
    q : float
        Dynamic pressure, Pa (Eq. 10).
    s_ref : float
        Reference area, m^2.
    cd, cl : float
        Table coefficients at (alpha_eff, M).
    alpha_eff : float
        Effective angle of attack, rad (Eq. 14).
    vx, vy, vz : float
        Body-frame air-relative velocity, m/s (only its direction is used).

    Returns
    -------
    fx, fy, fz : float
        Body-frame force, N.
    """
    ca_ = math.cos(alpha_eff)
    sa_ = math.sin(alpha_eff)
    qs = q * s_ref
    fx = -qs * (cd * ca_ - cl * sa_)
    v_perp = math.sqrt(vy * vy + vz * vz)
    if v_perp > 0.0:
        k = -qs * (cl * ca_ + cd * sa_) / v_perp
        return fx, k * vy, k * vz
    return fx, 0.0, 0.0


def aero_moment_body(x_cp: float, x_cg: float, fx: float, fy: float,
                     fz: float) -> tuple[float, float, float]:
    """Aerodynamic moment about the CG, body frame (Eq. 16).

    M_b = [(x_CP - x_CG) e_x] x F_b = (0, -(x_CP - x_CG) F_z, (x_CP - x_CG) F_y).

    Parameters
    ----------
    x_cp, x_cg : float
        Stations of the CP and CG from the first-stage base, m (positive towards the nose).
    fx, fy, fz : float
        Body-frame aerodynamic force, N.

    Returns
    -------
    mx, my, mz : float
        Moment, N m.
    """
    d = x_cp - x_cg
    return 0.0, -d * fz, d * fy


def heat_flux_sutton_graves(rho: float, speed: float, r_ref: float, k_h: float) -> float:
    """Stagnation-point heat flux Q_H = k_H sqrt(rho/R_ref) |v_air|^3 (Eq. 20), W/m^2.

    With k_H ~ 1.74e-4 (SI) the result is in W/m^2; the paper's Table 4 labels its values
    kW/cm^2, a typo for kW/m^2.

    Parameters
    ----------
    rho : float
        Air density, kg/m^3 (negative values are treated as 0).
    speed : float
        Air-relative speed, m/s.
    r_ref : float
        Nose radius, m.
    k_h : float
        Sutton-Graves constant, SI.

    Returns
    -------
    float
        Heat flux, W/m^2.
    """
    if rho <= 0.0:
        return 0.0
    s = abs(speed)
    return k_h * math.sqrt(rho / r_ref) * s * s * s


def q_alpha(q, alpha_eff):
    """Load indicator Q_alpha = Q alpha_eff, alpha_eff reduced to the first quadrant.

    Paper Sec. II.C (after Eq. 19): "alpha_eff must always be reduced to the first
    quadrant", i.e. min(alpha_eff, pi - alpha_eff)
    (:func:`rlvstab.vehicle.angles.alpha_first_quadrant`), so that base-first flight near
    180 deg counts as a small angle.  The one owner: floats give a float, arrays an array.

    Parameters
    ----------
    q : float or ndarray
        Dynamic pressure, Pa.
    alpha_eff : float or ndarray
        Effective angle of attack, rad, in [0, pi].

    Returns
    -------
    float or ndarray
        Q alpha, Pa rad.
    """
    return q * alpha_first_quadrant(alpha_eff)
