"""The one flight loop: the perfect-attitude fast path is the 6-DOF with the moments
cancelled, the 6-DOF's principal-axes path is its matrix path, strategies plug in."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlvstab import frames, load_vehicle
from rlvstab.dynamics.rigid_body import EciGravity, RigidBody6DOF
from rlvstab.dynamics.translational import aero_acceleration
from rlvstab.environment.gravity import j2_acceleration_ecef
from rlvstab.missions import load_mission
from rlvstab.missions.attitude import PerfectAttitude, body_axis_e
from rlvstab.missions.flight import fly
from rlvstab.missions.guidance import CtvLaw, GuidanceCommand, MissionGuidance
from rlvstab.missions.loop import fly_mission
from rlvstab.missions.runner import build_setup, initial_state
from rlvstab.sim.engine import rk4_step


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


class _CommandedAttitudeBody:
    """6-DOF model with the attitude equal to the command and every moment cancelled:
    thrust along the commanded axis, the aerodynamic force of Eqs. (10)-(15), M = 0."""

    def __init__(self, setup, vehicle):
        self.setup, self.env = setup, setup.env
        self.m_struct = vehicle.dry.mass_kg + vehicle.payload.mass_kg

    def mass_inertia(self, t, x):
        return x[13] + self.m_struct, (1.0, 1.0, 1.0)

    def forces_moments(self, t, x, u):
        thrust, theta, psi = u
        m = x[13] + self.m_struct
        w = self.env.omega
        r_e = frames.eci_to_ecef_scalar(t, *x[0:3])
        v_rel_i = (x[3] + w * x[1], x[4] - w * x[0], x[5])       # v_i - Omega x r_i
        v_e = frames.eci_to_ecef_scalar(t, *v_rel_i)
        xb_e = body_axis_e(self.setup.C_l_e, theta, psi)
        a_e = aero_acceleration(*r_e, *v_e, *xb_e, 0.0, 0.0, 0.0, m,
                                self.setup.full_coefficients, self.env)
        f_e = [m * a + thrust * b for a, b in zip(a_e, xb_e)]
        return frames.ecef_to_eci_scalar(t, *f_e), (0.0, 0.0, 0.0)

    def extra_derivatives(self, t, x, u):
        return (-u[0] * self.env.inv_isp_g0,)


def test_perfect_attitude_equals_the_6dof_with_moments_cancelled(vehicle):
    """The translational fast path (ECEF, Coriolis and centrifugal terms) flies the same
    ascent as RigidBody6DOF (ECI, Eqs. 7-9) with attitude = command and M = 0."""
    mission = load_mission("drl")
    setup = build_setup(vehicle, mission, gravity_model="j2")
    t_meco = mission.meco_s
    rec = fly(setup, initial_state(vehicle, setup), 0.0, burn_recovery=False,
              t_stop=t_meco)
    env = setup.env
    system = RigidBody6DOF(_CommandedAttitudeBody(setup, vehicle),
                           EciGravity(lambda x, y, z: j2_acceleration_ecef(
                               x, y, z, env.gm, env.radius_m, env.j2), env.omega),
                           extra_state_names=("propellant_kg",))
    s0 = initial_state(vehicle, setup)
    r0, w = s0[:3], env.omega
    x = [*r0, -w * r0[1], w * r0[0], 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, s0[6]]
    dt, t = mission.dt_s, 0.0
    n = int(round(t_meco / dt))
    for k in range(n):
        t = k * dt
        theta, psi, thrust = mission.ascent.reference(t)
        x = rk4_step(system.derivatives, t, x, (thrust, theta, psi), dt)
    r_e = np.array(frames.eci_to_ecef_scalar(n * dt, *x[0:3]))
    assert rec.t[-1] == pytest.approx(t_meco)
    gap = np.linalg.norm(r_e - rec.state[-1, :3])
    assert gap < 1.0, gap                              # metres after 110 s and ~47 km
    assert x[13] == pytest.approx(rec.state[-1, 6], rel=1e-9)


def test_principal_axes_path_equals_the_matrix_path():
    class Body:
        def __init__(self, diagonal):
            self.inertia_is_diagonal = diagonal

        def mass_inertia(self, t, x):
            return 2.0, ((3.0, 4.0, 5.0) if self.inertia_is_diagonal else
                         ((3.0, 0.0, 0.0), (0.0, 4.0, 0.0), (0.0, 0.0, 5.0)))

        def forces_moments(self, t, x, u):
            return (1.0, -2.0, 0.5), (0.3, -0.1, 0.7)

    x = [7e6, 1e5, -2e5, 10.0, 7.5e3, 1.0, 0.1, -0.2, 0.3, math.sqrt(0.86), 0.4, -1.1,
         2.3]
    d_diag = RigidBody6DOF(Body(True)).derivatives(0.0, x)
    d_full = RigidBody6DOF(Body(False)).derivatives(0.0, x)
    np.testing.assert_allclose(d_diag, d_full, rtol=1e-14, atol=1e-15)


def test_the_loop_flies_the_strategies_it_is_given(vehicle):
    """A guidance strategy plugs into the loop: the default mission guidance with the
    CTV law of Eqs. (47)-(49) given explicitly lands like the mission's 'ctv' law."""
    import dataclasses

    from rlvstab.missions.runner import recovery_pad
    mission = load_mission("drl")
    mission = dataclasses.replace(mission, recovery=dataclasses.replace(
        mission.recovery, guidance="ctv"))
    pad, theta_end, _ = recovery_pad(vehicle, mission)
    setup = build_setup(vehicle, mission, pad=pad)
    s0 = initial_state(vehicle, setup)
    by_name, _ = fly_mission(setup, MissionGuidance(setup, True, True, theta_end, 0.0),
                             PerfectAttitude(setup), s0, 0.0)
    given = MissionGuidance(setup, True, True, theta_end, 0.0,
                            law=CtvLaw(setup, mission.recovery))
    by_object, _ = fly_mission(setup, given, PerfectAttitude(setup), s0, 0.0)
    assert by_name.outcome == by_object.outcome == "touchdown"
    np.testing.assert_array_equal(by_name.state, by_object.state)
    # the command a guidance returns: thrust magnitude and the direction in the pad frame
    cmd = GuidanceCommand(1.0, math.pi / 2, 0.0, 0)
    np.testing.assert_allclose(cmd.direction_l(), (0.0, 0.0, 1.0), atol=1e-15)
