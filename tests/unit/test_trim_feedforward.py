"""Trim feed-forward of the attitude law (``rlvstab.control.pd.trim_feedforward``, Eqs. 33,
50, 52): the moment that holds the reference's angle to the air flow."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from rlvstab.analysis.gains import closed_form_gains, gain_schedule
from rlvstab.control.pd import pd_moment, trim_feedforward

WN, ZETA = 4.0, 0.8


def _settle(mu, theta_ref, gamma, feedforward, dt=0.1, t_end=30.0):
    """Eq. (50)'s plant ``theta'' = mu (theta - gamma) + m`` under the PD law of Eq. (52)
    (constant reference: its filtered rate is 0) at 10 Hz with a zero-order hold, exactly
    discretised; the final pitch angle."""
    kp, kd = (float(v) for v in closed_form_gains(mu, WN, ZETA))
    a = np.array([[0.0, 1.0], [mu, 0.0]])
    m = expm(np.block([[a, np.array([[0.0, 0.0], [1.0, -mu]])],
                       [np.zeros((2, 4))]]) * dt)
    ad, bd = m[:2, :2], m[:2, 2:]                   # inputs: m_ctr and gamma
    x = np.zeros(2)
    for _ in range(int(t_end / dt)):
        u = pd_moment(kp, kd, theta_ref - x[0], 0.0, x[1])
        if feedforward:
            u += trim_feedforward(mu, gamma - x[0], theta_ref - x[0])
        x = ad @ x + bd @ np.array([u, gamma])
    return x[0]


@pytest.mark.parametrize("mu", [3.0, -2.0, 25.0])
def test_the_feed_forward_removes_the_trim_error_of_the_pd_law(mu):
    """Without it the body settles ``mu (theta_ref - gamma) / w_n^2`` beyond its reference
    (unstable ``mu > 0``: away from the flow; 2.8 deg at 15 deg off the flow and mu = 3,
    the RTLS glide); with it on the reference."""
    ref, gamma = math.radians(15.0), 0.0
    without = _settle(mu, ref, gamma, False)
    assert without - ref == pytest.approx(mu * (ref - gamma) / WN ** 2, rel=1e-6)
    assert _settle(mu, ref, gamma, True) == pytest.approx(ref, abs=1e-9)
    # the flow turned, the reference kept: the same error relative to the flow
    g2 = math.radians(-5.0)
    assert _settle(mu, ref, g2, False) - ref == pytest.approx(mu * (ref - g2) / WN ** 2,
                                                             rel=1e-6)
    assert _settle(mu, ref, g2, True) == pytest.approx(ref, abs=1e-9)


def test_the_feed_forward_does_not_depend_on_the_body_angle():
    """A feed-forward: ``mu (e_flow - e_ref) = -mu (theta_ref - gamma)`` for every body
    angle, so the loop of Eq. (52) (and its margins) is that of the PD law alone."""
    mu, ref, gamma = 3.0, 0.3, 0.05
    values = [trim_feedforward(mu, gamma - th, ref - th) for th in np.linspace(-1, 1, 9)]
    assert values == pytest.approx([-mu * (ref - gamma)] * 9, rel=1e-12)
    assert trim_feedforward(0.0, 0.2, -0.1) == 0.0


def test_mu_at_interpolates_as_the_gains():
    """``k_p = w_n^2 + mu_alpha'`` between the knots too (the feed-forward's mu is the
    design's)."""
    t = np.array([0.0, 10.0, 25.0, 40.0])
    mu = np.array([3.0, -2.0, 25.0, 0.5])
    sched = gain_schedule(t, mu, WN, ZETA)
    for ts in (-5.0, 0.0, 3.7, 10.0, 18.2, 39.9, 40.0, 60.0):
        kp, _ = sched.at(ts)
        assert kp == pytest.approx(WN ** 2 + sched.mu_at(ts), rel=1e-12, abs=1e-12)
    assert sched.mu_at(5.0) == pytest.approx(0.5)
