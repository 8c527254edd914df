"""CTV guidance, Eqs. (47)-(49): the energy-optimal solution of a point mass in uniform gravity."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rlvstab.errors import ConfigError
from rlvstab.guidance.ctv import ctv_acceleration, ctv_acceleration_xyz, thrust_direction_angles

G = np.array([0.0, 0.0, -9.81])


def optimal_linear_control(r0, v0, g, T):
    """Closed-form minimum-energy control a(t) = p + q t reaching r = v = 0 at T.

    From v(T) = v0 + g T + p T + q T^2/2 = 0 and
    r(T) = r0 + v0 T + g T^2/2 + p T^2/2 + q T^3/6 = 0.
    """
    A = np.array([[T, T * T / 2.0], [T * T / 2.0, T ** 3 / 6.0]])
    p = np.empty(3)
    q = np.empty(3)
    for k in range(3):
        b = -np.array([v0[k] + g[k] * T, r0[k] + v0[k] * T + 0.5 * g[k] * T * T])
        p[k], q[k] = np.linalg.solve(A, b)
    return p, q


def test_initial_command_equals_energy_optimal_control():
    r0, v0, T = np.array([800.0, -300.0, 2500.0]), np.array([-40.0, 10.0, -150.0]), 40.0
    p, _ = optimal_linear_control(r0, v0, G, T)
    np.testing.assert_allclose(ctv_acceleration(r0, v0, G, T), p, rtol=1e-12, atol=1e-12)


def test_closed_loop_follows_the_open_loop_optimum_and_lands():
    """Fed back at every instant, CTV reproduces the linear-in-time optimal control."""
    r, v, T = np.array([500.0, 200.0, 3000.0]), np.array([30.0, -20.0, -200.0]), 30.0
    p, q = optimal_linear_control(r, v, G, T)
    dt, t = 1e-3, 0.0
    while T - t > 0.05:
        a = ctv_acceleration(r, v, G, T - t)
        # zero-order hold over dt = 1 ms perturbs the plan by O(dt)
        np.testing.assert_allclose(a, p + q * t, rtol=2e-3, atol=2e-3)
        # exact integration of the held acceleration over the step
        r = r + v * dt + 0.5 * (a + G) * dt * dt
        v = v + (a + G) * dt
        t += dt
    a = ctv_acceleration(r, v, G, T - t)
    tg = T - t
    r = r + v * tg + 0.5 * (a + G) * tg * tg
    v = v + (a + G) * tg
    assert np.linalg.norm(r) < 1e-3 and np.linalg.norm(v) < 1e-3


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-5e3, 5e3), min_size=6, max_size=6), st.floats(1.0, 200.0))
def test_scalar_fast_path_equals_vector_form(rv, t_go):
    r, v = np.array(rv[:3]), np.array(rv[3:])
    ref = ctv_acceleration(r, v, G, t_go)
    fast = ctv_acceleration_xyz(*r, *v, *G, t_go)
    np.testing.assert_allclose(fast, ref, rtol=1e-12, atol=1e-9)


def test_nonpositive_time_to_go_is_rejected():
    with pytest.raises(ConfigError):
        ctv_acceleration([0, 0, 1], [0, 0, 0], G, 0.0)


@settings(max_examples=100, deadline=None)
@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))
def test_thrust_direction_angles_point_the_body_axis(ux, uy, uz):
    n = math.sqrt(ux * ux + uy * uy + uz * uz)
    if n < 1e-3:
        return
    th, ps = thrust_direction_angles(ux, uy, uz)
    xb = (math.cos(th) * math.cos(ps), math.cos(th) * math.sin(ps), math.sin(th))
    np.testing.assert_allclose(xb, (ux / n, uy / n, uz / n), atol=1e-9)
    assert -math.pi / 2 - 1e-12 <= ps <= math.pi / 2 + 1e-12  # base-first / boostback branch


def test_boostback_direction_is_theta_180_psi_0():
    th, ps = thrust_direction_angles(-1.0, 0.0, 0.0)
    assert th == pytest.approx(math.pi) and ps == pytest.approx(0.0)


def test_eq47_from_zem_zev_is_the_scalar_law():
    from rlvstab.guidance.ctv import ctv_acceleration_from_zem_zev
    r, v, g, t_go = (120.0, -40.0, 900.0), (3.0, 1.0, -60.0), (0.0, 0.0, -9.8), 14.0
    zem = [-(r[i] + t_go * v[i] + 0.5 * t_go ** 2 * g[i]) for i in range(3)]   # Eq. (48)
    zev = [-(v[i] + t_go * g[i]) for i in range(3)]                             # Eq. (49)
    np.testing.assert_allclose(ctv_acceleration_from_zem_zev(zem, zev, t_go, 6.0, -2.0),
                               ctv_acceleration(r, v, g, t_go), rtol=1e-13)
