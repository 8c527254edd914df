"""The booster's body-frame force/moment model, the brackets of Eqs. (7)-(8) (Secs. II.C-II.F).

Sums the aerodynamic force and moment (:mod:`rlvstab.vehicle.aerodynamics`, Eqs. 13-16) and
the three effectors, each in its own module:

- TVC, Eqs. (21), (23), (24): :mod:`rlvstab.vehicle.tvc`;
- fins, Eqs. (27)-(32), the fin term and mu_f: :mod:`rlvstab.vehicle.fins`;
- cold-gas thrusters, Eqs. (34)-(36): :mod:`rlvstab.vehicle.thrusters`;
- the axis convention (forces on the axis, ``(x - x_cg) e_x x F``) and the symmetric limit
  :func:`saturate`: :mod:`rlvstab.vehicle.axis`.

:func:`booster_forces_moments_body` is the readable model built from those functions;
:func:`make_booster_model` is a fused closure of the same equations for the right-hand side
(tested equal).  Every limit is applied by :func:`saturate` (symmetric) when
``apply_limits`` is true.  The effector functions are re-exported here, so
``from rlvstab.vehicle.actuators import mu_f`` keeps working.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

from rlvstab.vehicle.aerodynamics import aero_force_body, aero_moment_body
from rlvstab.vehicle.angles import aero_angles
from rlvstab.vehicle.axis import Vec3, axis_moment, saturate
from rlvstab.vehicle.fins import (fin_forces_body, fin_normal_coefficient, fins_force_moment_body,
                                  mu_f, pitch_fin_force_body, yaw_fin_force_body, yaw_fin_pair)
from rlvstab.vehicle.thrusters import (mu_t, thruster_force_body, thruster_moment_body,
                                       thruster_positions_b)
from rlvstab.vehicle.tvc import mu_c, tvc_force_body, tvc_moment_body

__all__ = [
    "saturate", "axis_moment",
    "tvc_force_body", "tvc_moment_body",
    "fin_normal_coefficient", "pitch_fin_force_body", "yaw_fin_force_body",
    "fin_forces_body", "fins_force_moment_body", "yaw_fin_pair",
    "thruster_force_body", "thruster_positions_b", "thruster_moment_body",
    "mu_c", "mu_f", "mu_t",
    "booster_forces_moments_body", "make_booster_model", "booster_body_point",
]

_sin, _cos, _sqrt, _atan2, _asin = math.sin, math.cos, math.sqrt, math.atan2, math.asin


def booster_forces_moments_body(vehicle, cd: float, cl: float, x_cp_m: float, q_pa: float,
                                v_air_b: Sequence[float], x_cg_m: float, thrust_n: float,
                                tvc_rad: Sequence[float] = (0.0, 0.0),
                                fin_rad: Sequence[float] = (0.0, 0.0, 0.0, 0.0),
                                thruster_cmd: Sequence[float] = (0.0, 0.0),
                                apply_limits: bool = True) -> tuple[Vec3, Vec3]:
    """Total body-frame force and moment of the booster, the brackets of Eqs. (7)-(8).

    F_b = F_aero + F_TVC + F_fins + F_thr and M_b = M_aero + M_TVC + M_fins + M_thr, all in
    body axes (rotate F_b to ECI with C_b_i^T for Eq. 7; add -omega x J omega for Eq. 8).
    The aerodynamic part uses :mod:`rlvstab.vehicle.aerodynamics` (``aero_angles``,
    ``aero_force_body``, ``aero_moment_body``, Eqs. 12-16 in the contract's body-axis form).

    Parameters
    ----------
    vehicle : rlvstab.config.schema.Vehicle
        Vehicle data (S_ref, x_PVP, fins, thrusters, limits).
    cd, cl, x_cp_m : float
        Aerodynamic coefficients and CP station at the current (alpha_eff, Mach).
    q_pa : float
        Dynamic pressure, Pa (Eq. 10).
    v_air_b : sequence of 3 floats
        Air-relative velocity in body axes, m/s (Eq. 11); gives alpha, beta (Eq. 12).
    x_cg_m : float
        CG station, m (Eq. 42).
    thrust_n : float
        Main-engine thrust, N (not clamped: the ascent profile exceeds the recovery range).
    tvc_rad : (beta_TVC_y, beta_TVC_z)
        Nozzle deflections, rad.
    fin_rad : (beta_fin_1, .., beta_fin_4)
        Fin deflections, rad.
    thruster_cmd : (beta_thr_y, beta_thr_z)
        Normalised thruster commands.
    apply_limits : bool
        Saturate deflections and commands at ``engine.tvc_max_rad``,
        ``fins.max_deflection_rad`` and ``thrusters.max_command`` (via :func:`saturate`).

    Returns
    -------
    (force_b, moment_b)
        N and N m.
    """
    eng, fins, thr = vehicle.engine, vehicle.fins, vehicle.thrusters
    by, bz = tvc_rad
    b1, b2, b3, b4 = fin_rad
    ty, tz = thruster_cmd
    if apply_limits:
        lim = eng.tvc_max_rad
        by, bz = saturate(by, lim), saturate(bz, lim)
        lim = fins.max_deflection_rad
        b1, b2, b3, b4 = (saturate(b1, lim), saturate(b2, lim), saturate(b3, lim),
                          saturate(b4, lim))
        lim = thr.max_command
        ty, tz = saturate(ty, lim), saturate(tz, lim)

    vx, vy, vz = v_air_b
    alpha, beta, alpha_eff = aero_angles(vx, vy, vz)                       # Eqs. (12), (14)
    fa = aero_force_body(q_pa, vehicle.aero.s_ref_m2, cd, cl, alpha_eff, vx, vy, vz)  # (13)
    ma = aero_moment_body(x_cp_m, x_cg_m, *fa)                             # Eq. (16)
    ft = tvc_force_body(thrust_n, by, bz)
    mt = tvc_moment_body(ft, eng.x_pvp_m, x_cg_m)
    ff, mf = fins_force_moment_body(q_pa, alpha, beta, (b1, b2, b3, b4), fins, x_cg_m)
    fh = thruster_force_body(ty, tz, thr.thrust_n)
    mh = thruster_moment_body(ty, tz, thr.thrust_n, thr.x_thr_m, x_cg_m)
    force = tuple(fa[i] + ft[i] + ff[i] + fh[i] for i in range(3))
    moment = tuple(ma[i] + mt[i] + mf[i] + mh[i] for i in range(3))
    return force, moment


def make_booster_model(vehicle, apply_limits: bool = True) -> Callable[..., tuple]:
    """Fast closure of :func:`booster_forces_moments_body` for the right-hand side.

    Parameters
    ----------
    vehicle : rlvstab.config.schema.Vehicle
        Vehicle data folded into the closure.
    apply_limits : bool
        Saturate deflections/commands at the vehicle limits.

    Returns
    -------
    callable
        ``f(cd, cl, x_cp_m, q_pa, vx, vy, vz, x_cg_m, thrust_n, tvc_y, tvc_z, fin1, fin2,
        fin3, fin4, thr_y, thr_z) -> (fx, fy, fz, mx, my, mz)`` in body axes (N, N m);
        identical to :func:`booster_forces_moments_body` (tested).
    """
    s_ref = float(vehicle.aero.s_ref_m2)
    x_pvp = float(vehicle.engine.x_pvp_m)
    k_fin = float(vehicle.fins.area_m2) * float(vehicle.fins.c_fin_max)
    x_fin = float(vehicle.fins.x_fin_m)
    t_thr = float(vehicle.thrusters.thrust_n)
    x_thr = float(vehicle.thrusters.x_thr_m)
    big = float("inf")
    l_tvc = float(vehicle.engine.tvc_max_rad) if apply_limits else big
    l_fin = float(vehicle.fins.max_deflection_rad) if apply_limits else big
    l_thr = float(vehicle.thrusters.max_command) if apply_limits else big

    consts = (s_ref, x_pvp, k_fin, x_fin, t_thr, x_thr, l_tvc, l_fin, l_thr)

    def f(cd, cl, x_cp_m, q_pa, vx, vy, vz, x_cg_m, thrust_n, tvc_y=0.0, tvc_z=0.0,
          fin1=0.0, fin2=0.0, fin3=0.0, fin4=0.0, thr_y=0.0, thr_z=0.0):
        return booster_body_point(cd, cl, x_cp_m, q_pa, vx, vy, vz, x_cg_m, thrust_n, tvc_y,
                                  tvc_z, fin1, fin2, fin3, fin4, thr_y, thr_z, *consts)

    #: the constants after the inputs of :func:`booster_body_point` (compiled callers)
    f.kernel_args = consts
    return f


def booster_body_point(cd, cl, x_cp_m, q_pa, vx, vy, vz, x_cg_m, thrust_n, tvc_y, tvc_z,
                       fin1, fin2, fin3, fin4, thr_y, thr_z, s_ref, x_pvp, k_fin, x_fin,
                       t_thr, x_thr, l_tvc, l_fin, l_thr):
    """Body force and moment of :func:`make_booster_model` from the vehicle constants.

    ``k_fin = S_fin C_fin_max``; ``l_*`` the limits (``inf``: none).  Plain floats (also
    compiled by the closed loop); returns ``(fx, fy, fz, mx, my, mz)``.
    """
    # limits (saturate, inline): deflections and commands clipped to +-limit
    tvc_y = l_tvc if tvc_y > l_tvc else (-l_tvc if tvc_y < -l_tvc else tvc_y)
    tvc_z = l_tvc if tvc_z > l_tvc else (-l_tvc if tvc_z < -l_tvc else tvc_z)
    fin1 = l_fin if fin1 > l_fin else (-l_fin if fin1 < -l_fin else fin1)
    fin2 = l_fin if fin2 > l_fin else (-l_fin if fin2 < -l_fin else fin2)
    fin3 = l_fin if fin3 > l_fin else (-l_fin if fin3 < -l_fin else fin3)
    fin4 = l_fin if fin4 > l_fin else (-l_fin if fin4 < -l_fin else fin4)
    thr_y = l_thr if thr_y > l_thr else (-l_thr if thr_y < -l_thr else thr_y)
    thr_z = l_thr if thr_z > l_thr else (-l_thr if thr_z < -l_thr else thr_z)
    # aerodynamics (Eqs. 13-16, 19) and fin angles (Eq. 12)
    v_perp2 = vy * vy + vz * vz
    speed2 = vx * vx + v_perp2
    fx = fy = fz = 0.0
    if speed2 > 0.0:
        speed = _sqrt(speed2)
        v_perp = _sqrt(v_perp2)
        cae, sae = vx / speed, v_perp / speed
        qs = q_pa * s_ref
        fx = -qs * (cd * cae - cl * sae)
        if v_perp > 0.0:
            k = -qs * (cl * cae + cd * sae) / v_perp
            fy, fz = k * vy, k * vz
        alpha = _atan2(vz, vx)
        s = vy / speed
        beta = _asin(1.0 if s > 1.0 else (-1.0 if s < -1.0 else s))
    else:
        alpha = beta = 0.0
    d = x_cp_m - x_cg_m
    my = -d * fz
    mz = d * fy
    # TVC (Eqs. 21, 23)
    cy = _cos(tvc_y)
    tx = thrust_n * cy * _cos(tvc_z)
    ty_ = thrust_n * cy * _sin(tvc_z)
    tz_ = -thrust_n * _sin(tvc_y)
    d = x_pvp - x_cg_m
    fx += tx
    fy += ty_
    fz += tz_
    my -= d * tz_
    mz += d * ty_
    # fins (Eqs. 27-31), forces on the axis at x_fin
    qk = q_pa * k_fin
    n1 = qk * _sin(fin1 - alpha)
    n2 = qk * _sin(fin2 - alpha)
    n3 = qk * _sin(-fin3 - beta)
    n4 = qk * _sin(-fin4 - beta)
    gz = n1 * _cos(fin1) + n2 * _cos(fin2)
    gy = n3 * _cos(fin3) + n4 * _cos(fin4)
    fx += -n1 * _sin(fin1) - n2 * _sin(fin2) + n3 * _sin(fin3) + n4 * _sin(fin4)
    fy += gy
    fz += gz
    d = x_fin - x_cg_m
    my -= d * gz
    mz += d * gy
    # thrusters (Eqs. 34-35)
    hy, hz = -t_thr * thr_z, t_thr * thr_y
    d = x_thr - x_cg_m
    fy += hy
    fz += hz
    my -= d * hz
    mz += d * hy
    return fx, fy, fz, 0.0, my, mz

