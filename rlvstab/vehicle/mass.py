"""Mass, CG and inertia of the booster from the tank levels, paper Sec. II.G, Eqs. (37)-(46).

Model (paper): fuel and oxidizer are end-burning cylinders of radius r_tk in tanks whose
bottoms are at h_tk,fuel and h_tk,oxid above the stage base; both drain in proportion to the
normalised propellant mass eta (Eq. 38), so each level is h_# = eta d_tk,# (Eq. 40).  The dry
stage and the payload (the upper stages) are rigid bodies of Table 2; the payload's mass and
inertia are dropped at separation.  The CG lies on the axis and the inertia tensor is
diag(J_A, J_N, J_N) about the vehicle CG.

Two interfaces:

- :func:`mass_properties` - readable, vectorised over propellant-mass arrays (analysis);
- :func:`mass_model` - a closure over the vehicle's constants returning plain floats, for
  the right-hand side of the equations of motion (about 1 us a call).
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np

__all__ = ["MassProperties", "mass_properties", "mass_model", "mass_point"]


class MassProperties(NamedTuple):
    """Mass properties about the vehicle CG.

    Attributes
    ----------
    mass_kg : float or ndarray
        Total mass m, Eq. (37).
    x_cg_m : float or ndarray
        CG station above the stage base, Eq. (42).
    j_axial_kgm2 : float or ndarray
        Axial moment of inertia J_A, Eq. (43).
    j_lateral_kgm2 : float or ndarray
        Lateral moment of inertia J_N about the vehicle CG, Eqs. (44)-(46).
    eta : float or ndarray
        Normalised propellant mass m_prop / m_prop(0), Eq. (38).
    """

    mass_kg: float | np.ndarray
    x_cg_m: float | np.ndarray
    j_axial_kgm2: float | np.ndarray
    j_lateral_kgm2: float | np.ndarray
    eta: float | np.ndarray


def mass_properties(vehicle, propellant_mass_kg, payload_attached: bool = True) -> MassProperties:
    """Mass, CG and inertia for given propellant mass(es), Eqs. (37)-(46).

    Parameters
    ----------
    vehicle : rlvstab.config.schema.Vehicle
        Vehicle configuration (tanks, dry and payload data).
    propellant_mass_kg : float or array_like
        Remaining propellant m_prop = m_fuel + m_oxid, kg, in [0, m_prop(0)].
    payload_attached : bool or array_like of bool
        ``True`` before separation; ``False`` sets m_PL, J_A,PL and J_N,PL to 0.

    Returns
    -------
    MassProperties
        Floats for scalar input, arrays (broadcast shape) otherwise.

    Raises
    ------
    ValueError
        If a propellant mass is not finite, negative or above the initial load by more than
        1e-9 m_prop(0) (smaller excursions are round-off and are clipped).
    """
    tk, dry, pl = vehicle.tanks, vehicle.dry, vehicle.payload
    m_prop0 = tk.fuel_mass_kg + tk.oxidizer_mass_kg
    m_prop = np.asarray(propellant_mass_kg, dtype=float)
    tol = 1e-9 * m_prop0          # round-off of an integrator at burn-out / start
    if np.any(~np.isfinite(m_prop)) or np.any(m_prop < -tol) or np.any(m_prop > m_prop0 + tol):
        raise ValueError(f"propellant_mass_kg must be finite and in [0, {m_prop0:g}] kg, "
                         f"got {propellant_mass_kg!r}")
    m_prop = np.clip(m_prop, 0.0, m_prop0)
    attached = np.asarray(payload_attached, dtype=float)

    eta = m_prop / m_prop0                                   # Eq. (38)
    m_fuel = eta * tk.fuel_mass_kg                           # Eq. (39)
    m_oxid = eta * tk.oxidizer_mass_kg
    h_fuel = eta * tk.fuel_tank_depth_m                      # Eq. (40)
    h_oxid = eta * tk.oxidizer_tank_depth_m
    m_pl = attached * pl.mass_kg

    m = m_prop + dry.mass_kg + m_pl                          # Eq. (37)
    x_fuel = tk.fuel_tank_height_m + 0.5 * h_fuel            # CG of each propellant column
    x_oxid = tk.oxidizer_tank_height_m + 0.5 * h_oxid
    x_cg = (m_fuel * x_fuel + m_oxid * x_oxid + dry.mass_kg * dry.cg_height_m
            + m_pl * pl.cg_height_m) / m                     # Eq. (42)

    r2 = tk.radius_m ** 2
    j_a = 0.5 * m_prop * r2 + dry.moi_axial_kgm2 + attached * pl.moi_axial_kgm2  # Eq. (43)
    j_n_fuel = m_fuel * (3.0 * r2 + h_fuel ** 2) / 12.0      # Eq. (44)
    j_n_oxid = m_oxid * (3.0 * r2 + h_oxid ** 2) / 12.0      # Eq. (45)
    j_n = (j_n_fuel + j_n_oxid + dry.moi_lateral_kgm2 + attached * pl.moi_lateral_kgm2
           + m_fuel * (x_fuel - x_cg) ** 2 + m_oxid * (x_oxid - x_cg) ** 2
           + dry.mass_kg * (dry.cg_height_m - x_cg) ** 2
           + m_pl * (pl.cg_height_m - x_cg) ** 2)            # Eq. (46)

    if m.ndim == 0:
        return MassProperties(float(m), float(x_cg), float(j_a), float(j_n), float(eta))
    return MassProperties(m, x_cg, j_a, j_n, eta)


def mass_model(vehicle) -> Callable[[float, bool], tuple[float, float, float, float]]:
    """Fast scalar closure of Eqs. (37)-(46) for the equations of motion.

    Parameters
    ----------
    vehicle : rlvstab.config.schema.Vehicle
        Vehicle configuration; its constants are folded into the closure.

    Returns
    -------
    callable
        ``f(propellant_mass_kg: float, payload_attached: bool) -> (mass_kg, x_cg_m,
        j_axial_kgm2, j_lateral_kgm2)``, plain floats.  The propellant mass is clamped to
        [0, m_prop(0)] (an integrator sub-step may overshoot burn-out by a few grams); use
        :func:`mass_properties` for checked, vectorised evaluation.

    Notes
    -----
    With eta = m_prop / m_prop(0) every propellant term is a polynomial in eta, so the closure
    pre-computes the coefficients:
    sum m_# x_# = eta (A1 + A2 eta), with A1 = sum m_#0 h_tk,#, A2 = sum m_#0 d_#/2;
    sum [J_N,# + m_# x_#^2] = eta (B0 + B1 eta + B2 eta^2), with
    B0 = sum m_#0 (r^2/4 + h_tk,#^2), B1 = sum m_#0 h_tk,# d_#,
    B2 = sum m_#0 d_#^2 (1/12 + 1/4); then J_N about the CG follows from the parallel axis
    theorem as J_N = sum (J_own + m x^2) - m x_cg^2, algebraically identical to Eq. (46).
    """
    tk, dry, pl = vehicle.tanks, vehicle.dry, vehicle.payload
    mf0, mo0 = float(tk.fuel_mass_kg), float(tk.oxidizer_mass_kg)
    m_prop0 = mf0 + mo0
    hf, ho = float(tk.fuel_tank_height_m), float(tk.oxidizer_tank_height_m)
    df, do = float(tk.fuel_tank_depth_m), float(tk.oxidizer_tank_depth_m)
    r2 = float(tk.radius_m) ** 2
    inv_m0 = 1.0 / m_prop0
    a1 = mf0 * hf + mo0 * ho
    a2 = 0.5 * (mf0 * df + mo0 * do)
    b0 = (mf0 + mo0) * 0.25 * r2 + mf0 * hf * hf + mo0 * ho * ho
    b1 = mf0 * hf * df + mo0 * ho * do
    b2 = (mf0 * df * df + mo0 * do * do) * (1.0 / 12.0 + 0.25)
    half_r2 = 0.5 * r2
    # Rigid parts: mass, first moment, axial MoI, second moment about the base.
    md, xd = float(dry.mass_kg), float(dry.cg_height_m)
    mp, xp = float(pl.mass_kg), float(pl.cg_height_m)
    rig_off = (md, md * xd, float(dry.moi_axial_kgm2),
               float(dry.moi_lateral_kgm2) + md * xd * xd)
    rig_on = (md + mp, md * xd + mp * xp, float(dry.moi_axial_kgm2) + float(pl.moi_axial_kgm2),
              rig_off[3] + float(pl.moi_lateral_kgm2) + mp * xp * xp)

    consts = (m_prop0, inv_m0, a1, a2, b0, b1, b2, half_r2, rig_on, rig_off)

    def f(propellant_mass_kg: float, payload_attached: bool = True):
        return mass_point(propellant_mass_kg, payload_attached, *consts)

    #: the constants after the two inputs of :func:`mass_point` (for compiled callers)
    f.kernel_args = consts
    return f


def mass_point(propellant_mass_kg, payload_attached, m_prop0, inv_m0, a1, a2, b0, b1, b2,
               half_r2, rig_on, rig_off):
    """Eqs. (37)-(46) at one point from the pre-computed coefficients of :func:`mass_model`.

    Returns ``(mass_kg, x_cg_m, j_axial_kgm2, j_lateral_kgm2)``; the propellant mass is
    clamped to [0, m_prop(0)].  Plain floats (also compiled by the closed loop).
    """
    m_prop = propellant_mass_kg
    if m_prop < 0.0:
        m_prop = 0.0
    elif m_prop > m_prop0:
        m_prop = m_prop0
    eta = m_prop * inv_m0
    rm, rs, rja, rjn = rig_on if payload_attached else rig_off
    m = m_prop + rm
    x_cg = (eta * (a1 + a2 * eta) + rs) / m
    j_a = half_r2 * m_prop + rja
    j_n = eta * (b0 + eta * (b1 + eta * b2)) + rjn - m * x_cg * x_cg
    return m, x_cg, j_a, j_n
