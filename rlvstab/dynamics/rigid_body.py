"""Generic rigid-body 6-DOF equations of motion in ECI, Eqs. (7)-(9).

State vector (plain Python sequence of floats)::

    x = [r_i (3, m), v_i (3, m/s), q_b_i (4, scalar last), w_b (3, rad/s), extra...]

with ``w_b`` the body angular velocity relative to ECI in body axes.  Derivatives:

* ``dr_i/dt = v_i``
* ``dv_i/dt = g_i(t, r_i) + F_i / m``                            (Eq. 7, gravity via Eq. 5)
* ``dq_b_i/dt = 1/2 Xi(q) w_b``                                   (Eq. 9)
* ``dw_b/dt = J^-1 (M_b - w_b x J w_b)``                          (Eq. 8)
* ``d extra/dt = model.extra_derivatives(t, x, u)``               (e.g. propellant mass)

The vehicle is plugged in as a :class:`RigidBodyModel` (mass properties, forces and
moments); gravity as an object with ``acceleration_i(t, x, y, z)``, built from an ECEF
gravity field by :class:`EciGravity` (Eq. 5).  Everything on the hot path works on floats.
As in the paper, ``dm/dt`` and ``dJ/dt`` terms (jet damping, "tail-wags-dog") are
neglected.
"""

from __future__ import annotations

import math
from typing import Protocol, Sequence, runtime_checkable

import numpy as np

from rlvstab.errors import ConfigError
from rlvstab.frames import OMEGA_EARTH_RADPS

__all__ = [
    "STATE_NAMES", "N_RIGID_STATES", "QUATERNION_INDEX",
    "RigidBodyModel", "GravityModel", "EciGravity", "NoGravity",
    "RigidBody6DOF", "inverse_3x3", "eci_acceleration", "euler_rates_diagonal",
    "rigid_body_rates",
]

#: Names of the 13 rigid-body states, in order (SI units in the suffix).
STATE_NAMES = (
    "r_i_x_m", "r_i_y_m", "r_i_z_m",
    "v_i_x_mps", "v_i_y_mps", "v_i_z_mps",
    "q1", "q2", "q3", "q4",
    "w_b_x_radps", "w_b_y_radps", "w_b_z_radps",
)
N_RIGID_STATES = 13
#: Index of ``q1`` in the state vector (the engine renormalises ``x[6:10]``).
QUATERNION_INDEX = 6


@runtime_checkable
class RigidBodyModel(Protocol):
    """What a vehicle provides to :class:`RigidBody6DOF`.

    ``x`` is the full state (sequence of floats, layout in the module docstring) and
    ``u`` the input held constant over the integration step (whatever the controller
    returned, possibly ``None``).  An optional method
    ``extra_derivatives(t, x, u) -> sequence of float`` gives the derivatives of the
    states appended after the 13 rigid-body ones.
    """

    def mass_inertia(self, t: float, x: Sequence[float]):
        """Return ``(mass_kg, J_kgm2)`` (called with ``(t, x, u)`` when the model has
        ``mass_inertia_uses_input = True``; with ``inertia_is_diagonal = True`` the body
        axes are principal and ``J_kgm2`` is the three moments).  A model may also provide
        ``mass_forces_moments(t, x, u) -> (mass_kg, J_kgm2, F_i, M_b)``, both in one pass,
        which the dynamics then use instead.

        ``J_kgm2`` is the inertia tensor about the centre of mass in body axes, either a
        3x3 (nested sequence or array) or a length-3 sequence of principal moments (then
        the body axes are principal).  Returning the *same object* on successive calls
        lets the dynamics reuse its inverse.
        """
        ...

    def forces_moments(self, t: float, x: Sequence[float], u):
        """Return ``(F_i, M_b)``: non-gravitational force in ECI (N) and moment about the
        centre of mass in body axes (N m), each a length-3 sequence of floats."""
        ...


class GravityModel(Protocol):
    """Gravitational acceleration in ECI coordinates (floats in, floats out)."""

    def acceleration_i(self, t: float, x: float, y: float, z: float
                       ) -> tuple[float, float, float]:
        """Acceleration at ECI position ``(x, y, z)`` m and time ``t`` s, m/s^2."""
        ...


class NoGravity:
    """Zero gravity (for torque-free and closed-form tests)."""

    def acceleration_i(self, t, x, y, z):
        """Zero acceleration."""
        return 0.0, 0.0, 0.0


class EciGravity:
    """ECI gravitational acceleration from an ECEF field, Eq. (5).

    ``g_i(t) = C_e_i(t)^T g_e(C_e_i(t) r_i)`` with ``C_e_i`` of Eq. (1).

    Parameters
    ----------
    field : object or callable
        Either a callable ``(x_e, y_e, z_e) -> (gx, gy, gz)`` on floats (e.g.
        ``rlvstab.environment.gravity.j2_acceleration_ecef``), an object with a scalar
        method ``acceleration_xyz(x, y, z)``, or an object with
        ``acceleration_ecef(r_ecef_m) -> ndarray`` (e.g. ``EGM2008(120, 120)``).
    omega_radps : float
        Earth rotation rate, rad/s.
    field_args : tuple
        Extra arguments of a callable ``field`` after the position (e.g. GM, R, J2).
    """

    def __init__(self, field, omega_radps: float = OMEGA_EARTH_RADPS, field_args=()):
        self.field = field
        self.field_args = tuple(field_args)
        self.omega_radps = float(omega_radps)
        if hasattr(field, "acceleration_xyz"):
            self._g_e = field.acceleration_xyz
        elif hasattr(field, "acceleration_ecef"):
            vec = field.acceleration_ecef

            def _g_e(x, y, z):
                g = vec(np.array((x, y, z)))
                return float(g[0]), float(g[1]), float(g[2])
            self._g_e = _g_e
        elif callable(field):
            self._g_e = field
        else:
            raise ConfigError("gravity field must be callable (x, y, z) -> (gx, gy, gz) or "
                              "have acceleration_xyz / acceleration_ecef",
                              key="gravity", value=type(field).__name__)

    def acceleration_i(self, t: float, x: float, y: float, z: float
                       ) -> tuple[float, float, float]:
        """Gravitational acceleration in ECI at time ``t`` (Eq. 5), m/s^2."""
        return eci_acceleration(self._g_e, self.field_args, t, x, y, z, self.omega_radps)

    def __repr__(self) -> str:
        return f"EciGravity({self.field!r})"


def eci_acceleration(field, field_args, t, x, y, z, omega_radps):
    """``C_e_i(t)^T g_e(C_e_i(t) r_i)``, Eq. (5), with ``g_e = field(x_e, y_e, z_e,
    *field_args)``; plain floats (also compiled by the closed loop), m/s^2."""
    ang = omega_radps * t
    c = math.cos(ang)
    s = math.sin(ang)
    gx, gy, gz = field(c * x + s * y, -s * x + c * y, z, *field_args)
    return c * gx - s * gy, s * gx + c * gy, gz


def euler_rates_diagonal(mx, my, mz, jx, jy, jz, wx, wy, wz):
    """Eq. (8) with ``J = diag(jx, jy, jz)``: ``J^-1 (M - w x J w)`` component-wise."""
    return ((mx - (jz - jy) * wy * wz) / jx,
            (my - (jx - jz) * wz * wx) / jy,
            (mz - (jy - jx) * wx * wy) / jz)


def rigid_body_rates(vx, vy, vz, q1, q2, q3, q4, wx, wy, wz, gx, gy, gz, fx, fy, fz, inv_m,
                     dwx, dwy, dwz) -> list:
    """The 13 rigid-body derivatives: ``dr = v``, Eq. (7) ``dv = g + F/m``, Eq. (9)
    ``dq = 1/2 Xi(q) w`` and the given ``dw`` (Eq. 8); plain floats, a list."""
    return [vx, vy, vz,
            gx + fx * inv_m, gy + fy * inv_m, gz + fz * inv_m,                 # Eq. (7)
            0.5 * (q4 * wx - q3 * wy + q2 * wz),                               # Eq. (9)
            0.5 * (q3 * wx + q4 * wy - q1 * wz),
            0.5 * (-q2 * wx + q1 * wy + q4 * wz),
            0.5 * (-q1 * wx - q2 * wy - q3 * wz),
            dwx, dwy, dwz]


def inverse_3x3(J) -> tuple[tuple[float, float, float], ...]:
    """Inverse of a 3x3 matrix on floats (cofactors); raises ConfigError if singular."""
    (a, b, c), (d, e, f), (g, h, i) = ((float(v) for v in row) for row in J)
    A = e * i - f * h
    B = -(d * i - f * g)
    C = d * h - e * g
    det = a * A + b * B + c * C
    if not math.isfinite(det) or abs(det) <= 1e-300:
        raise ConfigError("inertia tensor is singular", key="J_kgm2", value=det)
    k = 1.0 / det
    return ((A * k, -(b * i - c * h) * k, (b * f - c * e) * k),
            (B * k, (a * i - c * g) * k, -(a * f - c * d) * k),
            (C * k, -(a * h - b * g) * k, (a * e - b * d) * k))


class RigidBody6DOF:
    """Equations of motion (7)-(9) of a generic rigid body; an engine ``system``.

    Parameters
    ----------
    model : RigidBodyModel
        Mass properties, forces and moments (and optionally extra-state derivatives).
    gravity : GravityModel or None
        ECI gravity (e.g. ``EciGravity(J2Gravity())``); ``None`` means no gravity.
    extra_state_names : sequence of str
        Names of the states appended after the 13 rigid-body states (their count is the
        length); ``model.extra_derivatives`` must return that many values.
    max_position_m, max_rate_radps : float
        Divergence bounds on ``|r_i|`` and ``|w_b|`` checked by the engine after each step.

    Notes
    -----
    ``derivatives(t, x, u)`` returns a list of floats; attributes ``state_names``,
    ``quaternion_index`` and ``norm_bounds`` tell the engine how to label, renormalise
    and check the state.
    """

    quaternion_index = QUATERNION_INDEX

    def __init__(self, model: RigidBodyModel, gravity: GravityModel | None = None,
                 extra_state_names: Sequence[str] = (), max_position_m: float = 1.0e9,
                 max_rate_radps: float = 1.0e3):
        self.model = model
        self.gravity = gravity if gravity is not None else NoGravity()
        self.extra_state_names = tuple(extra_state_names)
        self.n_extra = len(self.extra_state_names)
        self.state_names = STATE_NAMES + self.extra_state_names
        if self.n_extra and not hasattr(model, "extra_derivatives"):
            raise ConfigError("the model has extra states but no extra_derivatives method",
                              key="extra_state_names", value=self.extra_state_names)
        self.norm_bounds = (("|r_i| (position)", (0, 1, 2), float(max_position_m)),
                            ("|w_b| (angular rate)", (10, 11, 12), float(max_rate_radps)))
        self._mass_inertia = model.mass_inertia
        #: a model may need the held input for its mass (e.g. a payload attached)
        self._mass_uses_input = bool(getattr(model, "mass_inertia_uses_input", False))
        #: principal axes: J returned as three moments, Euler's equations directly
        self._diagonal = bool(getattr(model, "inertia_is_diagonal", False))
        self._forces_moments = model.forces_moments
        #: optional one-pass ``mass_forces_moments(t, x, u) -> (m, J, F_i, M_b)``
        self._fused = getattr(model, "mass_forces_moments", None)
        self._extra = getattr(model, "extra_derivatives", None) if self.n_extra else None
        self._g = self.gravity.acceleration_i
        self._J_obj = None
        self._J = None
        self._Jinv = None

    @property
    def n_states(self) -> int:
        """Length of the state vector."""
        return N_RIGID_STATES + self.n_extra

    def initial_state(self, r_i, v_i, q_b_i, w_b, extra: Sequence[float] = ()) -> list:
        """Assemble a state vector (list of floats) from its parts."""
        x = [float(v) for v in (*r_i, *v_i, *q_b_i, *w_b, *extra)]
        if len(x) != self.n_states:
            raise ConfigError(f"state must have {self.n_states} components",
                              key="x0", value=len(x))
        return x

    def _inertia(self, J):
        if J is self._J_obj:
            return self._J, self._Jinv
        if len(J) == 3 and not hasattr(J[0], "__len__"):
            jx, jy, jz = float(J[0]), float(J[1]), float(J[2])
            Jm = ((jx, 0.0, 0.0), (0.0, jy, 0.0), (0.0, 0.0, jz))
        else:
            Jm = tuple(tuple(float(v) for v in row) for row in J)
        self._J_obj, self._J, self._Jinv = J, Jm, inverse_3x3(Jm)
        return self._J, self._Jinv

    def derivatives(self, t: float, x: Sequence[float], u=None) -> list:
        """State derivative, Eqs. (7)-(9).

        Parameters
        ----------
        t : float
            Time, s.
        x : sequence of float
            State (module docstring).
        u : object
            Input held over the step, passed to the model.

        Returns
        -------
        list of float
            ``dx/dt``.
        """
        rx, ry, rz, vx, vy, vz, q1, q2, q3, q4, wx, wy, wz = x[:13]
        if self._fused is not None:
            m, J, F, M = self._fused(t, x, u)
        else:
            m, J = self._mass_inertia(t, x, u) if self._mass_uses_input else \
                self._mass_inertia(t, x)
            F, M = self._forces_moments(t, x, u)
        gx, gy, gz = self._g(t, rx, ry, rz)
        im = 1.0 / m
        if self._diagonal:
            jx, jy, jz = J
            dw = euler_rates_diagonal(M[0], M[1], M[2], jx, jy, jz, wx, wy, wz)
        else:
            (j00, j01, j02), (j10, j11, j12), (j20, j21, j22) = (
                self._J if J is self._J_obj else self._inertia(J)[0])
            (i00, i01, i02), (i10, i11, i12), (i20, i21, i22) = self._Jinv
            # Eq. (8): J^-1 (M - w x J w)
            hx = j00 * wx + j01 * wy + j02 * wz
            hy = j10 * wx + j11 * wy + j12 * wz
            hz = j20 * wx + j21 * wy + j22 * wz
            tx = M[0] - (wy * hz - wz * hy)
            ty = M[1] - (wz * hx - wx * hz)
            tz = M[2] - (wx * hy - wy * hx)
            dw = (i00 * tx + i01 * ty + i02 * tz,
                  i10 * tx + i11 * ty + i12 * tz,
                  i20 * tx + i21 * ty + i22 * tz)
        d = rigid_body_rates(vx, vy, vz, q1, q2, q3, q4, wx, wy, wz, gx, gy, gz, F[0], F[1],
                             F[2], im, dw[0], dw[1], dw[2])
        if self._extra is not None:
            d.extend(self._extra(t, x, u))
        return d

    # ------------------------------------------------------------ derived quantities
    def angular_momentum_i(self, t: float, x: Sequence[float]) -> np.ndarray:
        """Angular momentum about the centre of mass in ECI, ``C_b_i^T J w_b`` (kg m^2/s)."""
        from rlvstab.frames import quat_to_dcm
        _, J = self._mass_inertia(t, x)
        Jm, _ = self._inertia(J)
        w = np.asarray(x[10:13], dtype=float)
        return quat_to_dcm(np.asarray(x[6:10], dtype=float)).T @ (np.asarray(Jm) @ w)

    def rotational_energy(self, t: float, x: Sequence[float]) -> float:
        """Rotational kinetic energy ``1/2 w_b . J w_b``, J."""
        _, J = self._mass_inertia(t, x)
        Jm, _ = self._inertia(J)
        w = np.asarray(x[10:13], dtype=float)
        return 0.5 * float(w @ (np.asarray(Jm) @ w))

