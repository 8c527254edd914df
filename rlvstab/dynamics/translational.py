"""Translational dynamics under perfect attitude control (Sec. V.A), fast scalar path.

Under perfect attitude control the attitude equals its command and all moments cancel, so
only Eq. (7) and the mass depletion Eq. (26) are integrated.  Eq. (7) is written in ECI; we
integrate the same motion in the Earth-fixed (ECEF) frame, where the pad frames, the
atmosphere and the wind are fixed:

    dr_e/dt = v_e
    dv_e/dt = g_e(r_e) + (F_aero,e + T x_b,e) / m - 2 Omega x v_e - Omega x (Omega x r_e)
    dm_prop/dt = -T / (Isp g0)

which is Eq. (7) transformed by Eq. (1) (``v_e`` is the Earth-relative velocity of Eq. (2)).
The aerodynamic force is Eqs. (10)-(15) with the total-angle-of-attack formulation
(Eq. 14): drag along ``-v_air`` and lift in the plane of ``x_b`` and ``v_air``, i.e.
``F = -Q S_ref (C_A x_b + C_N n)`` with ``n`` the unit crossflow direction.

Everything here works on plain Python floats: one right-hand side costs ~10 us.  The
integrator is :func:`rlvstab.sim.engine.rk4_step` (the one RK4).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from rlvstab.environment.gravity import j2_acceleration_ecef
from rlvstab.units import G0_MPS2
from rlvstab.vehicle.angles import aero_angles

__all__ = ["Environment", "TranslationalDynamics", "TranslationalInput", "aero_acceleration",
           "aero_acceleration_point", "altitude_fast", "translational_rates"]

class Environment:
    """Everything the right-hand side needs besides the state and the held inputs.

    Parameters
    ----------
    gm : float
        Gravitational parameter, m^3/s^2.
    radius_m : float
        Reference radius of the J2 term, m.
    j2 : float
        Un-normalised J2 (0 for a point-mass field).
    omega_radps : float
        Earth rotation rate (0 for a non-rotating Earth).
    density_sound : callable
        ``h_m -> (rho, a)``, fast scalar atmosphere.
    a_m, b_m : float
        Semi-major / semi-minor axes used for the altitude above the ellipsoid.
    s_ref_m2 : float
        Aerodynamic reference area.
    isp_s : float
        Specific impulse, s (Eq. 26).
    aero_on : bool
        Switch the aerodynamic force off (drag-free studies).
    """

    __slots__ = ("gm", "radius_m", "j2", "omega", "density_sound", "a_m", "b_m", "s_ref",
                 "inv_isp_g0", "aero_on", "h_aero_max_m")

    def __init__(self, gm, radius_m, j2, omega_radps, density_sound, a_m, b_m, s_ref_m2,
                 isp_s, aero_on=True, h_aero_max_m=150e3):
        self.gm = gm
        self.radius_m = radius_m
        self.j2 = j2
        self.omega = omega_radps
        self.density_sound = density_sound
        self.a_m = a_m
        self.b_m = b_m
        self.s_ref = s_ref_m2
        self.inv_isp_g0 = 1.0 / (isp_s * G0_MPS2)
        self.aero_on = aero_on
        self.h_aero_max_m = h_aero_max_m

    def kernel_consts(self) -> tuple:
        """The constants of :func:`translational_rates`: ``(gm, radius_m, j2, omega, a_m,
        b_m, h_aero_max_m, s_ref, inv_isp_g0, aero_on)`` (floats and the bool)."""
        return (float(self.gm), float(self.radius_m), float(self.j2), float(self.omega),
                float(self.a_m), float(self.b_m), float(self.h_aero_max_m),
                float(self.s_ref), float(self.inv_isp_g0), bool(self.aero_on))


def altitude_fast(x, y, z, a_m, b_m):
    """Height above the ellipsoid along the geocentric radius, m.

    Differs from the geodetic height by less than 1 m below 150 km (second order in the
    deflection of the vertical); used for the atmosphere only.
    """
    rxy2 = x * x + y * y
    r2 = rxy2 + z * z
    r = math.sqrt(r2)
    # ellipsoid radius at the geocentric latitude of the point
    re = a_m * b_m / math.sqrt(b_m * b_m * rxy2 / r2 + a_m * a_m * z * z / r2)
    return r - re


def aero_acceleration(x, y, z, vx, vy, vz, xbx, xby, xbz, wx, wy, wz, mass_kg,
                      aero_coefficients, env):
    """Aerodynamic acceleration in ECEF, Eqs. (10)-(15) (total-angle-of-attack form).

    ``F = -Q S_ref (C_A x_b + C_N n)``, with ``C_A``, ``C_N`` from the table's ``C_D``,
    ``C_L`` at ``alpha_eff`` (inverse of Eq. 19) and ``n`` the unit crossflow direction:
    :func:`aero_acceleration_point` with the models of ``env``.

    Returns
    -------
    tuple of float
        Acceleration (m/s^2) in ECEF.
    """
    return aero_acceleration_point(x, y, z, vx, vy, vz, xbx, xby, xbz, wx, wy, wz, mass_kg,
                                   env.a_m, env.b_m, env.h_aero_max_m, env.s_ref,
                                   env.density_sound, (), aero_coefficients, ())


def aero_acceleration_point(x, y, z, vx, vy, vz, xbx, xby, xbz, wx, wy, wz, mass_kg, a_m,
                            b_m, h_aero_max_m, s_ref_m2, density_sound, density_args,
                            coefficients, coefficient_args):
    """:func:`aero_acceleration` on plain floats and model functions, Eqs. (10)-(15).

    Each model is called as ``fn(inputs..., *args)``: ``density_sound(h)`` and
    ``coefficients(alpha_eff, mach)``.  The Python path passes the bound models with empty
    ``*_args``; the compiled perfect-attitude step (:mod:`rlvstab.missions.
    translational_kernel`) the same functions' compiled forms with their table arrays.
    """
    h = altitude_fast(x, y, z, a_m, b_m)
    if h >= h_aero_max_m:
        return 0.0, 0.0, 0.0
    rho, a_snd = density_sound(h, *density_args)
    vax = vx - wx
    vay = vy - wy
    vaz = vz - wz
    v2 = vax * vax + vay * vay + vaz * vaz
    if v2 <= 0.0:
        return 0.0, 0.0, 0.0
    v = math.sqrt(v2)
    u = vax * xbx + vay * xby + vaz * xbz       # axial component of v_air
    px = vax - u * xbx
    py = vay - u * xby
    pz = vaz - u * xbz
    vp = math.sqrt(px * px + py * py + pz * pz)  # crossflow speed
    # alpha_eff of Eq. (14) from the axial and crossflow components (vehicle.angles)
    cd, cl, _ = coefficients(aero_angles(u, vp, 0.0)[2], v / a_snd, *coefficient_args)
    ca_ = u / v
    sa_ = vp / v
    c_a = cd * ca_ - cl * sa_
    c_n = cl * ca_ + cd * sa_
    qs_m = 0.5 * rho * v2 * s_ref_m2 / mass_kg
    ax = -qs_m * c_a * xbx
    ay = -qs_m * c_a * xby
    az = -qs_m * c_a * xbz
    if vp > 1e-12:
        f = qs_m * c_n / vp
        ax -= f * px
        ay -= f * py
        az -= f * pz
    return ax, ay, az


def translational_rates(s, thrust, xbx, xby, xbz, wx, wy, wz, grx, gry, grz, m_struct, consts,
                        density_sound, density_args, coefficients, coefficient_args):
    """Right-hand side of the perfect-attitude equations (module docstring) on plain floats.

    Eq. (7) in ECEF (J2 gravity of Eq. 5 plus the held residual, Coriolis and centrifugal
    terms, thrust along ``x_b``, :func:`aero_acceleration_point`) and Eq. (26).

    Parameters
    ----------
    s : sequence of float
        ``(x, y, z, vx, vy, vz, m_prop)``: ECEF position, Earth-relative velocity,
        propellant mass.
    thrust, xbx, xby, xbz, wx, wy, wz, grx, gry, grz, m_struct : float
        The held inputs of :class:`TranslationalInput`, unpacked.
    consts : tuple
        :meth:`Environment.kernel_consts`: ``(gm, radius_m, j2, omega, a_m, b_m,
        h_aero_max_m, s_ref, inv_isp_g0, aero_on)``.
    density_sound, density_args, coefficients, coefficient_args
        As for :func:`aero_acceleration_point`.

    Returns
    -------
    tuple of float
        ``(dx, dy, dz, dvx, dvy, dvz, dm_prop)``.
    """
    gm, radius_m, j2, w, a_m, b_m, h_max, s_ref, inv_isp_g0, aero_on = consts
    x, y, z, vx, vy, vz, mprop = s[0], s[1], s[2], s[3], s[4], s[5], s[6]
    # gravity: J2 analytic (Eq. 5 truncated) + held high-order residual
    gx, gy, gz = j2_acceleration_ecef(x, y, z, gm, radius_m, j2)
    ax = gx + grx
    ay = gy + gry
    az = gz + grz
    m = mprop + m_struct
    # rotating frame terms
    if w != 0.0:
        ax += 2.0 * w * vy + w * w * x
        ay += -2.0 * w * vx + w * w * y
    # thrust along the body axis (perfect attitude, TVC centred)
    if thrust != 0.0:
        tm = thrust / m
        ax += tm * xbx
        ay += tm * xby
        az += tm * xbz
    # aerodynamics, Eqs. (10)-(15)
    if aero_on:
        fx, fy, fz = aero_acceleration_point(x, y, z, vx, vy, vz, xbx, xby, xbz, wx, wy, wz, m,
                                             a_m, b_m, h_max, s_ref, density_sound,
                                             density_args, coefficients, coefficient_args)
        ax += fx
        ay += fy
        az += fz
    return vx, vy, vz, ax, ay, az, -thrust * inv_isp_g0


class TranslationalInput(NamedTuple):
    """Inputs held over a step (zero-order hold) of the perfect-attitude equations.

    Attributes
    ----------
    thrust_n : float
        Thrust magnitude, N.
    x_b_e : tuple of float
        Body x axis (thrust direction, TVC centred) in ECEF, unit vector.
    wind_e : tuple of float
        Wind (air-mass velocity) in ECEF, m/s (Eq. 6).
    g_res_e : tuple of float
        Gravity residual (full field minus J2), m/s^2.
    m_struct_kg : float
        Dry plus attached payload mass, kg (Eq. 37).
    aero_coefficients : callable
        ``(alpha_eff_rad, mach) -> (cd, cl, xcp_m)`` of the active configuration.
    """

    thrust_n: float
    x_b_e: tuple
    wind_e: tuple
    g_res_e: tuple
    m_struct_kg: float
    aero_coefficients: object


class TranslationalDynamics:
    """Right-hand side of the perfect-attitude equations (module docstring), engine form.

    ``derivatives(t, x, u)`` with ``x = (x, y, z, vx, vy, vz, m_prop)`` (ECEF position,
    Earth-relative velocity, propellant mass) and ``u`` a :class:`TranslationalInput`;
    integrated by :func:`rlvstab.sim.engine.rk4_step` like every other system.

    Parameters
    ----------
    env : Environment
        Constants and models.
    """

    __slots__ = ("env", "_consts")

    def __init__(self, env: Environment):
        self.env = env
        self._consts = env.kernel_consts()   # the environment is not changed after set-up

    def derivatives(self, t, s, u):
        """``(dx, dy, dz, dvx, dvy, dvz, dm_prop)``; ``t`` unused (autonomous in ECEF):
        :func:`translational_rates` with the models of the environment."""
        thrust, (xbx, xby, xbz), (wx, wy, wz), (grx, gry, grz), m_struct, coeffs = u
        return translational_rates(s, thrust, xbx, xby, xbz, wx, wy, wz, grx, gry, grz,
                                   m_struct, self._consts, self.env.density_sound, (), coeffs,
                                   ())
