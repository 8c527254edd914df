"""Perfect attitude control (Sec. V.A) as an attitude mode of the flight loop.

The attitude equals the guidance command and all moments cancel, so only the
translational equations are integrated (:class:`rlvstab.dynamics.translational.
TranslationalDynamics`, Eq. 7 in ECEF with Eq. 26): the fast path of the 6-DOF of
:class:`rlvstab.dynamics.rigid_body.RigidBody6DOF` with the moments cancelled (tested
equal along the ascent in ``tests/unit/test_flight_loop.py``).
"""

from __future__ import annotations

import math

from rlvstab.dynamics.translational import TranslationalDynamics, TranslationalInput
from rlvstab.missions.guidance import translational_step
from rlvstab.missions.translational_kernel import (compiled_translational_step,
                                                   count_python_steps, use_compiled)

__all__ = ["PerfectAttitude", "body_axis_e"]


def body_axis_e(C_l_e, theta, psi):
    """Body x axis in ECEF for pad-relative pitch/yaw (``x_b`` row of ``C_b_l``)."""
    ct = math.cos(theta)
    xl = (ct * math.cos(psi), ct * math.sin(psi), math.sin(theta))
    C = C_l_e
    return (C[0][0] * xl[0] + C[1][0] * xl[1] + C[2][0] * xl[2],
            C[0][1] * xl[0] + C[1][1] * xl[1] + C[2][1] * xl[2],
            C[0][2] * xl[0] + C[1][2] * xl[1] + C[2][2] * xl[2])


class PerfectAttitude:
    """Attitude = command, moments cancelled: the translational plant (ECEF, 7 states).

    Parameters
    ----------
    setup : FlightSetup
        Models and mission (step ``mission.dt_s``, finer in the terminal window).
    compiled : bool, optional
        Use the numba-compiled step (:mod:`rlvstab.missions.translational_kernel`; the
        same numbers): default when numba is loaded or the process has flown enough Python
        steps (:func:`~rlvstab.missions.translational_kernel.use_compiled`); ``False``:
        the Python step; ``True``: the compiled one where numba and the models allow.
    """

    name = "perfect"
    state_names = ("x", "y", "z", "vx", "vy", "vz", "propellant")
    refine_terminal_step = True

    def __init__(self, setup, compiled: bool | None = None):
        self.setup = setup
        self.step_s = setup.mission.dt_s
        dynamics = TranslationalDynamics(setup.env)
        self._f = dynamics.derivatives
        if compiled is None:
            compiled = use_compiled()
        self._kernel = compiled_translational_step(dynamics) if compiled else None

    def m_struct_kg(self, stage_only: bool) -> float:
        """Dry mass plus the payload while attached, kg (Eq. 37)."""
        st = self.setup
        return st.m_dry_kg + (0.0 if stage_only else st.m_payload_kg)

    def ecef(self, t, x):
        """The plant state is the ECEF state."""
        return x

    def mass_kg(self, x, stage_only):
        """Vehicle mass, kg."""
        return x[6] + self.m_struct_kg(stage_only)

    def control(self, t, x, x_e, command, wind_e, g_res, stage_only, coefficients):
        """Held input of the step: the thrust along the commanded axis."""
        thrust, theta, psi, _ = command
        xb = body_axis_e(self.setup.C_l_e, theta, psi)
        u = TranslationalInput(thrust, xb, wind_e, g_res, self.m_struct_kg(stage_only),
                               coefficients)
        return u, thrust, theta, psi, None

    def step(self, t, x, dt, u):
        """One RK4 step of the translational equations."""
        if self._kernel is not None:
            return self._kernel(t, x, dt, u)
        return translational_step(self._f, t, x, dt, u)

    def interpolate(self, x0, x1, frac, x_e):
        """State at a fraction of the step: the loop's Hermite interpolation."""
        return x_e

    def finish(self, record, states, rows):
        """No extra columns (counts the Python steps flown, :func:`use_compiled`)."""
        if self._kernel is None:
            count_python_steps(len(record.t))
        return
