"""Effectiveness (load-proneness and control-authority) coefficients, Eqs. (17)-(36).

All functions are pure and vectorised: they take scalars or numpy arrays (broadcast
together) and return numpy arrays (or numpy scalars), SI units and radians.

Sign conventions
----------------
The coefficients are those of the paper's linear pitch model, Eqs. (50)-(51)::

    theta_ddot = mu_alpha' * theta + m_ctr,
    m_ctr = -(mu_c beta_TVC + mu_f beta_fin + mu_t beta_thr).

* ``mu_alpha > 0`` (Eq. 17) means aerodynamically unstable: centre of pressure ahead of
  (above, towards the nose) the CG with a positive normal-force gradient.
* ``mu_f`` (Eq. 32) changes sign after the flip-over **through the geometry of Eq. (28)
  only**: the pitch-plane angle of attack is the signed ``alpha = atan2(v_z, v_x)`` of
  Eq. (12) (not reduced to the first quadrant).  Nose-first (ascent) ``alpha ~ 0`` so
  ``alpha_fin = beta_fin - alpha ~ 0`` and ``C_fin_alpha = C_fin_max cos(alpha_fin) > 0``;
  base-first (re-entry, recovery) ``|alpha| ~ pi`` so ``cos(alpha_fin) ~ -1`` and
  ``mu_f < 0``: the fins, above the CG, become the trailing surfaces and stabilise
  (``mu_alpha' = mu_alpha + mu_f << mu_alpha``, Fig. 8a).  No explicit sign switch on the
  flight phase is applied anywhere.
* The yaw-plane fin coefficient uses Eq. (29), ``alpha_fin = -beta_fin - beta`` with the
  sideslip ``beta = asin(v_y/|v|)`` in ``[-pi/2, pi/2]``: it keeps its sign through the
  whole flight, which is exactly the paper's remark of Sec. IV.A ("there is no sign reversal
  of the fin effectiveness in the yaw channel").
* ``C_N_alpha`` is the derivative of the table's ``C_N`` (Eq. 19) with respect to
  ``alpha_eff``; the signed pitch-plane normal force ``sgn(alpha) C_N(|alpha|)`` has the same
  derivative with respect to ``alpha``, so the table's gradient is used as it is.
* ``Q alpha`` (Sec. II.C) uses ``alpha_eff`` reduced to the first quadrant,
  ``min(alpha_eff, pi - alpha_eff)`` for ``alpha_eff`` in ``[0, pi]``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from rlvstab.vehicle.aerodynamics import q_alpha             # Sec. II.C, the one owner
from rlvstab.vehicle.angles import alpha_first_quadrant      # Sec. II.C
from rlvstab.vehicle.fins import mu_f_array as mu_f          # Eq. (32), the one owner
from rlvstab.vehicle.thrusters import mu_t                   # Eq. (36), floats or arrays
from rlvstab.vehicle.tvc import mu_c                         # Eq. (24), floats or arrays

__all__ = [
    "EffectorGeometry", "EffectivenessHistory",
    "mu_alpha", "fin_angle_of_attack_pitch", "fin_angle_of_attack_yaw", "c_fin_alpha",
    "mu_f", "mu_alpha_prime", "mu_c", "mu_t", "alpha_first_quadrant", "q_alpha",
    "effectiveness_history", "c_n_alpha_history", "effectiveness_from_trajectory",
]


@dataclass(frozen=True)
class EffectorGeometry:
    """Vehicle constants entering the effectiveness coefficients.

    Parameters
    ----------
    s_ref_m2 : float
        Aerodynamic reference area S_ref, m^2 (Eq. 13).
    s_fin_m2 : float
        Area of one fin S_fin, m^2 (Eq. 28).
    c_fin_max : float
        Maximum normal fin force coefficient C_fin_bar (Eq. 27).
    x_fin_m : float
        Fin station x_fin from the first-stage base, m (Eq. 32).
    x_pvp_m : float
        TVC pivot station x_PVP, m (Eq. 24).
    thruster_thrust_n : float
        Maximum cold-gas thruster force T_thr_bar, N (Eq. 36).
    x_thr_m : float
        Thruster station x_thr, m (Eq. 36).
    """

    s_ref_m2: float
    s_fin_m2: float
    c_fin_max: float
    x_fin_m: float
    x_pvp_m: float
    thruster_thrust_n: float
    x_thr_m: float

    @classmethod
    def from_vehicle(cls, vehicle: Any) -> "EffectorGeometry":
        """Build from any object shaped like :class:`rlvstab.config.schema.Vehicle`.

        Parameters
        ----------
        vehicle : object
            Needs ``fins.area_m2, fins.c_fin_max, fins.x_fin_m, thrusters.thrust_n,
            thrusters.x_thr_m, engine.x_pvp_m, aero.s_ref_m2``.  An
            :class:`EffectorGeometry` is returned unchanged.

        Returns
        -------
        EffectorGeometry
        """
        if isinstance(vehicle, cls):
            return vehicle
        return cls(s_ref_m2=float(vehicle.aero.s_ref_m2),
                   s_fin_m2=float(vehicle.fins.area_m2),
                   c_fin_max=float(vehicle.fins.c_fin_max),
                   x_fin_m=float(vehicle.fins.x_fin_m),
                   x_pvp_m=float(vehicle.engine.x_pvp_m),
                   thruster_thrust_n=float(vehicle.thrusters.thrust_n),
                   x_thr_m=float(vehicle.thrusters.x_thr_m))


def mu_alpha(x_cp_m, x_cg_m, s_ref_m2, c_n_alpha_per_rad, q_pa, j_n_kgm2):
    """Aerodynamic load-proneness mu_alpha, Eq. (17), 1/s^2.

    ``mu_alpha = (x_CP - x_CG) S_ref C_N_alpha Q / J_N``.

    Parameters
    ----------
    x_cp_m, x_cg_m : array_like
        Centre of pressure and CG stations, m.
    s_ref_m2 : array_like
        Reference area, m^2.
    c_n_alpha_per_rad : array_like
        Normal-force gradient dC_N/dalpha (Eq. 19), 1/rad.
    q_pa : array_like
        Dynamic pressure Q (Eq. 10), Pa.
    j_n_kgm2 : array_like
        Lateral moment of inertia J_N, kg m^2.

    Returns
    -------
    numpy.ndarray
    """
    return ((np.asarray(x_cp_m, float) - x_cg_m) * s_ref_m2 * np.asarray(c_n_alpha_per_rad)
            * q_pa / j_n_kgm2)


def fin_angle_of_attack_pitch(fin_deflection_rad, alpha_rad):
    """Pitch-plane fin angle of attack ``alpha_fin = beta_fin - alpha``, Eq. (28)."""
    return np.asarray(fin_deflection_rad, float) - alpha_rad


def fin_angle_of_attack_yaw(fin_deflection_rad, beta_rad):
    """Yaw-plane fin angle of attack ``alpha_fin = -beta_fin - beta``, Eq. (29)."""
    return -np.asarray(fin_deflection_rad, float) - beta_rad


def c_fin_alpha(c_fin_max, alpha_fin_rad):
    """Normal fin force gradient ``C_fin_alpha = C_fin_max cos(alpha_fin)`` (Eqs. 27, 32)."""
    return c_fin_max * np.cos(alpha_fin_rad)


def mu_alpha_prime(mu_alpha_per_s2, mu_f_per_s2):
    """Generalised load-proneness ``mu_alpha' = mu_alpha + mu_f``, Eq. (33)."""
    return np.asarray(mu_alpha_per_s2, float) + mu_f_per_s2


@dataclass(frozen=True)
class EffectivenessHistory:
    """Effectiveness coefficients along a trajectory (Fig. 8a), all 1/s^2 except q_alpha.

    Parameters
    ----------
    t_s : numpy.ndarray
        Time, s.
    mu_alpha : numpy.ndarray
        Eq. (17).
    mu_f : numpy.ndarray
        Pitch-plane fin effectiveness, Eq. (32) with Eq. (28).
    mu_alpha_prime : numpy.ndarray
        Eq. (33), ``mu_alpha + mu_f``.
    mu_c : numpy.ndarray
        Eq. (24).
    mu_t : numpy.ndarray
        Eq. (36).
    q_alpha : numpy.ndarray
        ``Q alpha_eff`` with ``alpha_eff`` in the first quadrant, Pa rad.
    mu_f_yaw : numpy.ndarray or None
        Yaw-plane fin effectiveness, Eq. (32) with Eq. (29) (``None`` when the trajectory
        has no ``beta_rad`` column).
    c_n_alpha_per_rad : numpy.ndarray or None
        The normal-force gradient used, 1/rad.
    """

    t_s: np.ndarray
    mu_alpha: np.ndarray
    mu_f: np.ndarray
    mu_alpha_prime: np.ndarray
    mu_c: np.ndarray
    mu_t: np.ndarray
    q_alpha: np.ndarray
    mu_f_yaw: np.ndarray | None = None
    c_n_alpha_per_rad: np.ndarray | None = None

    def to_dict(self) -> dict:
        """Columns as lists (``None`` fields omitted)."""
        return {f.name: np.asarray(getattr(self, f.name)).tolist()
                for f in dataclasses.fields(self) if getattr(self, f.name) is not None}

    def to_csv(self, path) -> None:
        """Write the columns to ``path`` (CSV with a header row)."""
        d = {k: np.asarray(v, float) for k, v in self.to_dict().items()}
        names = list(d)
        np.savetxt(path, np.column_stack([d[n] for n in names]), delimiter=",",
                   header=",".join(names), comments="", fmt="%.10g")

    def signed_sqrt(self, name: str) -> np.ndarray:
        """``sqrt(|mu|) sgn(mu)`` of a coefficient, rad/s (the quantity plotted in Fig. 8a)."""
        v = np.asarray(getattr(self, name), float)
        return np.sign(v) * np.sqrt(np.abs(v))


_REQUIRED = ("t_s", "q_pa", "x_cp_m", "x_cg_m", "j_lateral_kgm2", "thrust_n", "alpha_rad",
             "alpha_eff_rad")


def effectiveness_history(columns: Mapping[str, Any], vehicle: Any, c_n_alpha_per_rad,
                          fin_deflection_rad=0.0,
                          fin_deflection_yaw_rad=0.0) -> EffectivenessHistory:
    """Effectiveness coefficients along a trajectory, Eqs. (17), (24), (32), (33), (36).

    Parameters
    ----------
    columns : Mapping[str, array_like]
        Trajectory columns (contract names): ``t_s, q_pa, x_cp_m, x_cg_m, j_lateral_kgm2,
        thrust_n, alpha_rad, alpha_eff_rad`` and optionally ``beta_rad`` (for the yaw-plane
        fin coefficient).  ``thrust_n`` is T_ref of Eq. (24).
    vehicle : object
        A :class:`EffectorGeometry` or any object with ``fins.area_m2, fins.c_fin_max,
        fins.x_fin_m, thrusters.thrust_n, thrusters.x_thr_m, engine.x_pvp_m, aero.s_ref_m2``.
    c_n_alpha_per_rad : array_like
        dC_N/dalpha along the trajectory (e.g. ``AeroTable.c_n_alpha(alpha_eff, mach)`` of
        the configuration flown at each time), 1/rad.
    fin_deflection_rad : array_like, optional
        Pitch fin deflection beta_fin,y entering alpha_fin of Eq. (28); default 0 (the
        effectiveness about undeflected fins).  Pass the simulated deflection to reproduce a
        closed-loop history.
    fin_deflection_yaw_rad : array_like, optional
        Yaw fin deflection beta_fin,z for Eq. (29); default 0.

    Returns
    -------
    EffectivenessHistory

    Raises
    ------
    rlvstab.errors.ConfigError
        A required column is missing or the arrays do not have the same length.
    """
    from rlvstab.errors import ConfigError

    missing = [c for c in _REQUIRED if c not in columns]
    if missing:
        raise ConfigError(f"trajectory lacks the column(s) {', '.join(missing)} needed by the "
                          f"effectiveness history (needs {', '.join(_REQUIRED)})",
                          key="columns", value=missing)
    geo = EffectorGeometry.from_vehicle(vehicle)
    c = {k: np.asarray(columns[k], float) for k in _REQUIRED}
    n = c["t_s"].shape
    cna = np.broadcast_to(np.asarray(c_n_alpha_per_rad, float), n)
    for k, v in c.items():
        if v.shape != n:
            raise ConfigError(f"column {k} has shape {v.shape}, expected {n} like t_s",
                              key=k, value=v.shape)
    j = c["j_lateral_kgm2"]
    m_a = mu_alpha(c["x_cp_m"], c["x_cg_m"], geo.s_ref_m2, cna, c["q_pa"], j)
    a_fin = fin_angle_of_attack_pitch(fin_deflection_rad, c["alpha_rad"])
    m_f = mu_f(geo.x_fin_m, c["x_cg_m"], c["q_pa"], geo.s_fin_m2, geo.c_fin_max, a_fin, j)
    m_f_yaw = None
    if "beta_rad" in columns:
        b_fin = fin_angle_of_attack_yaw(fin_deflection_yaw_rad,
                                        np.asarray(columns["beta_rad"], float))
        m_f_yaw = mu_f(geo.x_fin_m, c["x_cg_m"], c["q_pa"], geo.s_fin_m2, geo.c_fin_max,
                       b_fin, j)
    return EffectivenessHistory(
        t_s=c["t_s"].copy(), mu_alpha=m_a, mu_f=m_f, mu_alpha_prime=mu_alpha_prime(m_a, m_f),
        mu_c=mu_c(c["x_cg_m"], geo.x_pvp_m, c["thrust_n"], j),
        mu_t=mu_t(geo.x_thr_m, c["x_cg_m"], geo.thruster_thrust_n, j),
        q_alpha=q_alpha(c["q_pa"], c["alpha_eff_rad"]),
        mu_f_yaw=m_f_yaw, c_n_alpha_per_rad=np.array(cna))


def c_n_alpha_history(columns: Mapping[str, Any], vehicle: Any) -> np.ndarray:
    """dC_N/dalpha along a trajectory from the vehicle's aero tables (Eq. 19), 1/rad.

    Parameters
    ----------
    columns : Mapping[str, array_like]
        ``alpha_eff_rad``, ``mach`` and optionally ``configuration`` (0 full vehicle,
        1 first stage; default 1 everywhere).
    vehicle : object
        With ``aero.full_vehicle`` and ``aero.first_stage`` tables exposing
        ``c_n_alpha(alpha_eff_rad, mach)`` (vectorised).

    Returns
    -------
    numpy.ndarray
    """
    a = np.asarray(columns["alpha_eff_rad"], float)
    m = np.asarray(columns["mach"], float)
    conf = np.asarray(columns.get("configuration", np.ones(a.shape)), float)
    full = np.round(conf) == 0
    out = np.empty(a.shape)
    if np.any(full):
        out[full] = vehicle.aero.full_vehicle.c_n_alpha(a[full], m[full])
    if np.any(~full):
        out[~full] = vehicle.aero.first_stage.c_n_alpha(a[~full], m[~full])
    return out


def effectiveness_from_trajectory(trajectory: Any, vehicle: Any, fin_deflection_rad=0.0,
                                  fin_deflection_yaw_rad=0.0) -> EffectivenessHistory:
    """:func:`effectiveness_history` of a :class:`~rlvstab.sim.trajectory.Trajectory`.

    ``C_N_alpha`` comes from the vehicle's tables (:func:`c_n_alpha_history`); fin
    deflections as in :func:`effectiveness_history` (e.g. the closed-loop columns).
    """
    cols = dict(trajectory.columns)
    cols.setdefault("t_s", np.asarray(trajectory.time_s, float))
    return effectiveness_history(cols, vehicle, c_n_alpha_history(cols, vehicle),
                                 fin_deflection_rad, fin_deflection_yaw_rad)
