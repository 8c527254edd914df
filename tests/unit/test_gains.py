"""Pole-placement gain schedule, Eqs. (50)-(52)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlvstab.analysis import gains
from rlvstab.errors import ConfigError

mus = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False)
wns = st.floats(min_value=0.5, max_value=10.0)
zetas = st.floats(min_value=0.2, max_value=1.5)


@settings(max_examples=60, deadline=None)
@given(mu=mus, wn=wns, zeta=zetas)
def test_gains_place_requested_poles(mu, wn, zeta):
    kp, kd = gains.closed_form_gains(np.array([mu]), wn, zeta)
    # 2nd-order factor of Eq. (52): s^2 + kd s + kp - mu == s^2 + 2 zeta wn s + wn^2
    poles = np.roots([1.0, kd[0], kp[0] - mu])
    assert np.allclose(np.sort_complex(poles), np.sort_complex(gains.design_poles(wn, zeta)),
                       atol=1e-6 * wn)
    # python-control's Ackermann placement on the state-space model gives the same K
    k_ctl = gains.place_gains(mu, wn, zeta)
    assert k_ctl[0] == pytest.approx(kp[0], rel=1e-9, abs=1e-9)
    assert k_ctl[1] == pytest.approx(kd[0], rel=1e-9, abs=1e-9)


@settings(max_examples=30, deadline=None)
@given(mu=mus, wn=wns, zeta=st.floats(min_value=0.2, max_value=0.95))
def test_python_control_closed_loop_equals_design(mu, wn, zeta):
    """Closed loop of Fig. 7 built with python-control has the design pair + -1/sigma_d."""
    sigma = 0.2
    kp, kd = (float(x[0]) for x in gains.closed_form_gains(np.array([mu]), wn, zeta))
    plant = control.ss([[0, 1], [mu, 0]], [[0], [1]], np.eye(2), [[0], [0]])
    # reference path: [theta_ref, filtered theta_ref rate] via s/(sigma s + 1)
    ref = control.ss([[-1 / sigma]], [[1 / sigma]], [[0], [-1 / sigma]], [[1], [1 / sigma]])
    # u = kp (theta_ref - theta) + kd (rate_ref - theta_dot) = K (r - x)
    k = np.array([[kp, kd]])
    a = np.block([[plant.A - plant.B @ k, plant.B @ k @ ref.C], [np.zeros((1, 2)), ref.A]])
    b = np.vstack([plant.B @ k @ ref.D, ref.B])
    cl = control.ss(a, b, [[1, 0, 0]], [[0]])
    expected = np.concatenate([gains.design_poles(wn, zeta), [-1 / sigma]])
    assert np.allclose(np.sort_complex(control.poles(cl)), np.sort_complex(expected),
                       atol=1e-6 * max(wn, 5.0))
    # and the transfer function is Eq. (52)
    tf = control.tf(cl)
    s = 1j * np.array([0.3, 1.7, 9.0])
    eq52 = ((kd + sigma * kp) * s + kp) / ((sigma * s + 1) * (s * s + kd * s + kp - mu))
    np.testing.assert_allclose(tf(s), eq52, rtol=1e-8)


def test_schedule_verified_against_python_control_and_interpolates():
    t = np.linspace(0.0, 390.0, 391)
    mu = 10.0 * np.sin(t / 40.0)
    sched = gains.gain_schedule(t, mu, wn=4.0, zeta=0.8, verify_points=8)
    assert sched.verified_points >= 8 and sched.verified_max_abs_error < 1e-9
    np.testing.assert_allclose(sched.kp, 16.0 + mu)
    np.testing.assert_allclose(sched.kd, 6.4)
    kp, kd = sched.at(100.5)
    assert kp == pytest.approx(16.0 + 0.5 * (mu[100] + mu[101]))
    assert sched.at(-5.0)[0] == sched.kp[0] and sched.at(1e4)[0] == sched.kp[-1]
    p = sched.closed_loop_poles()
    assert np.allclose(p[:, 2], -5.0) and np.allclose(np.abs(p[:, 0]), 4.0)


@pytest.mark.parametrize("wn, zeta, flag", [(0.0, 0.8, "--wn"), (-1.0, 0.8, "--wn"),
                                            (4.0, -1.0, "--zeta"), (4.0, 0.0, "--zeta"),
                                            (math.nan, 0.8, "--wn")])
def test_bad_design_parameters(wn, zeta, flag):
    with pytest.raises(ConfigError) as exc:
        gains.gain_schedule([0.0, 1.0], [0.0, 1.0], wn=wn, zeta=zeta)
    assert flag in str(exc.value) and "> 0" in str(exc.value)


def test_iterate_schedule_converges_on_toy_simulator():
    """Toy closed loop whose mu depends on the gains: fixed point mu* = 2 + 0.1 (kp - 16)."""
    t = np.linspace(0.0, 10.0, 11)

    def simulate(sched):
        return sched.t_s, 2.0 + 0.1 * (sched.kp - 16.0)  # kp = 16 + mu -> mu' = 2 + 0.1 mu

    res = gains.iterate_schedule(simulate, t, np.zeros_like(t), tol=1e-8, max_iter=50)
    assert res.converged and res.n_iter < 50
    np.testing.assert_allclose(res.schedule.mu_alpha_prime, 2.0 / 0.9, rtol=1e-7)
    # contraction factor 0.1: each relative change about 0.1 x the previous one
    ch = np.array(res.changes[1:])
    assert np.all(ch[1:] < 0.2 * ch[:-1] + 1e-15)
    assert res.final_change == res.changes[-1] <= 1e-8


def test_iterate_schedule_reports_non_convergence():
    t = np.linspace(0.0, 1.0, 3)
    flip = {"s": 1.0}

    def simulate(sched):
        flip["s"] = -flip["s"]
        return flip["s"] * np.ones_like(sched.t_s)

    res = gains.iterate_schedule(simulate, t, np.ones(3), tol=1e-3, max_iter=4)
    assert not res.converged and res.n_iter == 4 and res.final_change == pytest.approx(2.0)


def test_discrete_pd_reproduces_eq52_step_response():
    """10 Hz PD of control.pd on the plant of Eq. (50) vs the continuous Eq. (52)."""
    from rlvstab.control.pd import PDChannel

    mu, wn, zeta, sigma = 2.0, 4.0, 0.8, 0.2
    kp, kd = wn * wn + mu, 2.0 * zeta * wn       # pole placement of Eq. (52)
    dt_c = 0.001                                  # fast sampling -> continuous limit
    pd = PDChannel(sigma_d_s=sigma, dt_s=dt_c)
    pd.reset(0.0)
    n_sub = 5
    th, om, dt = 0.0, 0.0, dt_c / n_sub
    ys = []
    for k in range(3000):                         # 3 s, unit step at t = 0
        u = pd.update(1.0, th, om, kp, kd)
        for _ in range(n_sub):
            # RK2 of theta'' = mu theta + u
            a1 = mu * th + u
            th_m, om_m = th + 0.5 * dt * om, om + 0.5 * dt * a1
            th, om = th + dt * om_m, om + dt * (mu * th_m + u)
        ys.append(th)
    tf = control.tf([kd + sigma * kp, kp], np.polymul([sigma, 1], [1, kd, kp - mu]))
    t = dt_c * np.arange(0, 3001)
    _, y = control.step_response(tf, t)
    # the zero-order hold costs O(dt) (0.03 at 100 Hz, 0.003 at 1 kHz)
    assert np.max(np.abs(np.array(ys) - np.asarray(y)[1:])) < 0.005
    assert ys[-1] == pytest.approx(kp / (kp - mu), rel=1e-3)   # DC gain of Eq. (52)


def test_roll_damping_and_controller_hold():
    from rlvstab.control.pd import AttitudeController, roll_damping, wrap_angle

    b3, b4 = roll_damping(0.1, 0.02)
    assert (b3, b4) == pytest.approx((0.1 + 0.002, 0.1 - 0.002))   # Eq. (53), k_phi = 0.1 s
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    c = AttitudeController(dt_s=0.1)
    a = c.command(0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 18.0, 6.4, 16.0, 6.4)
    b = c.command(0.05, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 18.0, 6.4, 16.0, 6.4)
    assert a == b                                   # held between samples (10 Hz ZOH)
    assert a[0] == pytest.approx(18.0 * 0.1) and a[2] == pytest.approx(0.05)
    d = c.command(0.1, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 18.0, 6.4, 16.0, 6.4)
    assert d[0] != a[0]


def test_schedule_change_is_the_stiffness_error_of_the_designed_pair():
    """Gains designed for mu_d (Eq. 52) on a plant with mu_f: the closed-loop pair is
    s^2 + k_d s + (k_p - mu_f) = s^2 + 2 zeta wn s + wn^2 (1 + e), e = (mu_d - mu_f)/wn^2;
    schedule_change('stiffness') is max |e|."""
    wn, zeta = 4.0, 0.8
    mu_d = np.array([3.0, 20.0, -5.0])
    mu_f = np.array([3.5, 18.4, -5.0])
    kp, kd = gains.closed_form_gains(mu_d, wn, zeta)
    stiffness = kp - mu_f                                  # constant term of the char. poly
    e = np.max(np.abs(stiffness / wn**2 - 1.0))
    assert gains.schedule_change(mu_d, mu_f, wn) == pytest.approx(e) == pytest.approx(1.6 / 16)
    assert gains.schedule_change(mu_d, mu_f, wn, "relative") == pytest.approx(1.6 / 20.0)
    with pytest.raises(ConfigError):
        gains.schedule_change(mu_d, mu_f, wn, "rms")


def test_iterate_schedule_relaxation_and_stiffness_criterion():
    """Toy closed loop mu_f = 2 - 1.5 mu (a period-2 oscillation that plain substitution
    amplifies: |slope| > 1); under-relaxation by 0.5 contracts (factor 0.25) to 0.8."""
    t = np.linspace(0.0, 1.0, 5)

    def simulate(sched):
        return sched.t_s, 2.0 - 1.5 * sched.mu_alpha_prime

    plain = gains.iterate_schedule(simulate, t, np.ones_like(t), tol=1e-6, max_iter=12,
                                   criterion="stiffness")
    assert not plain.converged
    relaxed = gains.iterate_schedule(simulate, t, np.ones_like(t), tol=1e-6, max_iter=20,
                                     criterion="stiffness", relaxation=0.5)
    assert relaxed.converged
    np.testing.assert_allclose(relaxed.schedule.mu_alpha_prime, 0.8, atol=1e-5 * 16)
    with pytest.raises(ConfigError):
        gains.iterate_schedule(simulate, t, np.ones_like(t), relaxation=0.0)


def test_iteration_settings_from_the_data_file():
    st = gains.iteration_settings()
    assert st.c_n_alpha in ("knots", "difference")
    assert st.tol > 0 and st.max_iter >= 1 and 0 < st.relaxation <= 1
