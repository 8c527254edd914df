"""The booster as a :class:`~rlvstab.dynamics.rigid_body.RigidBody6DOF` model (Sec. II).

:class:`BoosterBody` gives the verified 6-DOF equations (7)-(9) the booster's mass
properties (Eqs. 37-46, :func:`rlvstab.vehicle.mass.mass_model`), its body forces and
moments (aerodynamics Eqs. 10-16 with the angles of :mod:`rlvstab.vehicle.angles`, TVC,
fins and cold-gas thrusters, :func:`rlvstab.vehicle.actuators.make_booster_model`) and
the propellant depletion Eq. (26).  Gravity is :func:`rlvstab.environment.gravity.
j2_acceleration_ecef` through :class:`~rlvstab.dynamics.rigid_body.EciGravity` plus the
held EGM2008 residual (an input, held over the step like every other).

Held input ``u`` (:class:`BoosterInput`): thrust, TVC, fin and thruster commands, the wind
(ECEF, Eq. 6), the gravity residual (ECEF), whether the payload is attached and the
aerodynamic coefficients of the active configuration.  State: the 13 rigid-body states
(ECI) and the propellant mass.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from rlvstab.dynamics.rigid_body import EciGravity, RigidBody6DOF
from rlvstab.dynamics.translational import altitude_fast
from rlvstab.environment.gravity import j2_acceleration_ecef
from rlvstab.frames import quat_to_dcm_scalar
from rlvstab.vehicle.actuators import make_booster_model
from rlvstab.vehicle.angles import aero_angles
from rlvstab.vehicle.mass import mass_model

__all__ = ["BoosterBody", "BoosterInput", "booster_6dof", "booster_mass_forces_moments",
           "propellant_rate"]


class BoosterInput(NamedTuple):
    """Inputs of the booster held over a step (zero-order hold)."""

    thrust_n: float
    tvc_y_rad: float
    tvc_z_rad: float
    fin_1_rad: float
    fin_2_rad: float
    fin_3_rad: float
    fin_4_rad: float
    thr_y: float
    thr_z: float
    wind_e: tuple
    g_res_e: tuple
    payload: bool
    aero_coefficients: object


class BoosterBody:
    """Mass properties, forces and moments of the booster for :class:`RigidBody6DOF`.

    Parameters
    ----------
    vehicle : Vehicle
        Vehicle data.
    env : rlvstab.dynamics.translational.Environment
        Earth rotation, atmosphere, ellipsoid, Isp.
    """

    mass_inertia_uses_input = True
    inertia_is_diagonal = True

    def __init__(self, vehicle, env):
        self.env = env
        self._mm = mass_model(vehicle)
        self._booster = make_booster_model(vehicle, apply_limits=True)

    def mass_inertia(self, t, x, u):
        """``(mass_kg, (J_A, J_N, J_N))`` for the propellant left and the payload flag."""
        mass, _, ja, jn = self._mm(x[13], u[11])
        return mass, (ja, jn, jn)

    def forces_moments(self, t, x, u):
        """``(F_i, M_b)``: body forces rotated to ECI (plus ``m`` times the held gravity
        residual), moments about the CG in body axes."""
        return self.mass_forces_moments(t, x, u)[2:]

    def mass_forces_moments(self, t, x, u):
        """:meth:`mass_inertia` and :meth:`forces_moments` in one pass (one mass-model
        evaluation): ``(mass_kg, J, F_i, M_b)``; :func:`booster_mass_forces_moments`."""
        env = self.env
        (thrust, tvc_y, tvc_z, fin1, fin2, fin3, fin4, thr_y, thr_z, (wex, wey, wez),
         (grx, gry, grz), payload, coefficients) = u
        return booster_mass_forces_moments(
            t, x, thrust, tvc_y, tvc_z, fin1, fin2, fin3, fin4, thr_y, thr_z, wex, wey, wez,
            grx, gry, grz, payload, env.omega, env.a_m, env.b_m, env.h_aero_max_m,
            env.density_sound, (), coefficients, (), self._mm, (), self._booster, ())

    def extra_derivatives(self, t, x, u):
        """Propellant depletion, Eq. (26)."""
        return (propellant_rate(u.thrust_n, self.env.inv_isp_g0),)


def propellant_rate(thrust_n, inv_isp_g0):
    """Propellant mass rate ``dm/dt = -T / (I_sp g0)``, Eq. (26), kg/s."""
    return -thrust_n * inv_isp_g0


def booster_mass_forces_moments(t, x, thrust, tvc_y, tvc_z, fin1, fin2, fin3, fin4, thr_y,
                                thr_z, wex, wey, wez, grx, gry, grz, payload, omega, a_m, b_m,
                                h_aero_max_m, density_sound, density_args, coefficients,
                                coefficient_args, mass_fn, mass_args, body_fn, body_args):
    """Mass, inertia, ECI force and body moment of the booster at one state.

    The air-relative velocity of Eq. (11) in body axes, the dynamic pressure (Eq. 10), the
    aerodynamic coefficients at (alpha_eff, Mach) and the body forces and moments of the
    effectors, the force rotated to ECI plus ``m`` times the held gravity residual.  Each
    model is a function called as ``fn(inputs..., *args)``: ``density_sound(h)``,
    ``coefficients(alpha_eff, mach)``, ``mass_fn(m_prop, payload)`` (:func:`rlvstab.
    vehicle.mass.mass_point`'s contract) and ``body_fn(cd, cl, x_cp, q, u_b, v_b, w_b,
    x_cg, thrust, commands...)`` (:func:`rlvstab.vehicle.actuators.booster_body_point`'s).
    Plain floats: the Python path passes the bound models with empty ``*_args``, the
    compiled closed loop the same functions' compiled forms with their table arrays.

    Returns
    -------
    ``(mass_kg, (J_A, J_N, J_N), F_i, M_b)``
    """
    W = omega
    rx, ry, rz, vx, vy, vz = x[0], x[1], x[2], x[3], x[4], x[5]
    ang = W * t
    c, sn = math.cos(ang), math.sin(ang)
    # air-relative velocity, Eq. (11), in ECI then body
    vax = vx + W * ry - (c * wex - sn * wey)
    vay = vy - W * rx - (sn * wex + c * wey)
    vaz = vz - wez
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = quat_to_dcm_scalar(x[6], x[7], x[8], x[9])
    ub = c00 * vax + c01 * vay + c02 * vaz
    vb = c10 * vax + c11 * vay + c12 * vaz
    wb = c20 * vax + c21 * vay + c22 * vaz
    mass, xcg, ja, jn = mass_fn(x[13], payload, *mass_args)
    h = altitude_fast(c * rx + sn * ry, -sn * rx + c * ry, rz, a_m, b_m)
    v2 = ub * ub + vb * vb + wb * wb
    if h < h_aero_max_m and v2 > 0.0:
        rho, a_snd = density_sound(h, *density_args)
        qd = 0.5 * rho * v2
        cd, cl, xcp = coefficients(aero_angles(ub, vb, wb)[2], math.sqrt(v2) / a_snd,
                                   *coefficient_args)
    else:
        qd, cd, cl, xcp = 0.0, 0.0, 0.0, xcg
    fx, fy, fz, mx, my, mz = body_fn(cd, cl, xcp, qd, ub, vb, wb, xcg, thrust, tvc_y, tvc_z,
                                     fin1, fin2, fin3, fin4, thr_y, thr_z, *body_args)
    return (mass, (ja, jn, jn),
            (c00 * fx + c10 * fy + c20 * fz + mass * (c * grx - sn * gry),
             c01 * fx + c11 * fy + c21 * fz + mass * (sn * grx + c * gry),
             c02 * fx + c12 * fy + c22 * fz + mass * grz),
            (mx, my, mz))


def booster_6dof(vehicle, env) -> RigidBody6DOF:
    """The booster's 6-DOF system: :class:`RigidBody6DOF` with :class:`BoosterBody` and J2
    gravity (the mission's GM, radius and J2) in ECI."""
    field_args = (env.gm, env.radius_m, env.j2)
    return RigidBody6DOF(BoosterBody(vehicle, env),
                         EciGravity(j2_acceleration_ecef, env.omega, field_args=field_args),
                         extra_state_names=("propellant_kg",))
