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

__all__ = ["BoosterBody", "BoosterInput", "booster_6dof"]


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
        evaluation): ``(mass_kg, J, F_i, M_b)``."""
        env = self.env
        W = env.omega
        (thrust, tvc_y, tvc_z, fin1, fin2, fin3, fin4, thr_y, thr_z, (wex, wey, wez),
         (grx, gry, grz), payload, coefficients) = u
        rx, ry, rz, vx, vy, vz, q1, q2, q3, q4 = x[:10]
        ang = W * t
        c, sn = math.cos(ang), math.sin(ang)
        # air-relative velocity, Eq. (11), in ECI then body
        vax = vx + W * ry - (c * wex - sn * wey)
        vay = vy - W * rx - (sn * wex + c * wey)
        vaz = vz - wez
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = quat_to_dcm_scalar(q1, q2, q3, q4)
        ub = c00 * vax + c01 * vay + c02 * vaz
        vb = c10 * vax + c11 * vay + c12 * vaz
        wb = c20 * vax + c21 * vay + c22 * vaz
        mass, xcg, ja, jn = self._mm(x[13], payload)
        h = altitude_fast(c * rx + sn * ry, -sn * rx + c * ry, rz, env.a_m, env.b_m)
        v2 = ub * ub + vb * vb + wb * wb
        if h < env.h_aero_max_m and v2 > 0.0:
            rho, a_snd = env.density_sound(h)
            qd = 0.5 * rho * v2
            cd, cl, xcp = coefficients(aero_angles(ub, vb, wb)[2], math.sqrt(v2) / a_snd)
        else:
            qd, cd, cl, xcp = 0.0, 0.0, 0.0, xcg
        fx, fy, fz, mx, my, mz = self._booster(cd, cl, xcp, qd, ub, vb, wb, xcg, thrust,
                                               tvc_y, tvc_z, fin1, fin2, fin3, fin4, thr_y,
                                               thr_z)
        return (mass, (ja, jn, jn),
                (c00 * fx + c10 * fy + c20 * fz + mass * (c * grx - sn * gry),
                 c01 * fx + c11 * fy + c21 * fz + mass * (sn * grx + c * gry),
                 c02 * fx + c12 * fy + c22 * fz + mass * grz),
                (mx, my, mz))

    def extra_derivatives(self, t, x, u):
        """Propellant depletion, Eq. (26)."""
        return (-u.thrust_n * self.env.inv_isp_g0,)


def booster_6dof(vehicle, env) -> RigidBody6DOF:
    """The booster's 6-DOF system: :class:`RigidBody6DOF` with :class:`BoosterBody` and J2
    gravity (the mission's GM, radius and J2) in ECI."""
    gm, r_ref, j2 = env.gm, env.radius_m, env.j2

    def field(x, y, z):
        return j2_acceleration_ecef(x, y, z, gm, r_ref, j2)

    return RigidBody6DOF(BoosterBody(vehicle, env), EciGravity(field, env.omega),
                         extra_state_names=("propellant_kg",))
