"""The fin term and mu_f, Eqs. (28)-(32): one definition, checked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlvstab.analysis import effectiveness as eff
from rlvstab.vehicle import actuators as act
from rlvstab.vehicle.fins import fin_term_m3, mu_f, mu_f_array


def test_fin_term_by_hand():
    # 2 * 0.54 m^2 * (11 - 8) m * 6 = 19.44 m^3
    assert fin_term_m3(0.54, 6.0, 11.0, 8.0) == pytest.approx(19.44, rel=1e-15)
    assert fin_term_m3(0.54, 6.0, 8.0, 11.0) == pytest.approx(-19.44, rel=1e-15)
    x_cg = np.array([8.0, 11.0, 12.0])
    np.testing.assert_allclose(fin_term_m3(0.54, 6.0, 11.0, x_cg), [19.44, 0.0, -6.48],
                               rtol=1e-15, atol=1e-15)


def test_mu_f_by_hand_and_forms_agree():
    # mu_f = 2*(11-8)*2e4*0.54*6*cos(3 deg)/5e6 = 0.077653... 1/s^2
    hand = 2 * 3.0 * 2e4 * 0.54 * 6.0 * math.cos(math.radians(3.0)) / 5e6
    got = mu_f(11.0, 8.0, 2e4, 0.54, 6.0, math.radians(-3.0), 5e6)
    assert got == pytest.approx(hand, rel=1e-15)
    assert isinstance(got, float)
    assert float(mu_f_array(11.0, 8.0, 2e4, 0.54, 6.0, math.radians(-3.0), 5e6)) == got
    assert act.mu_f is mu_f
    assert eff.mu_f(11.0, 8.0, 2e4, 0.54, 6.0, math.radians(-3.0), 5e6) == got
    a = np.radians([0.0, 30.0, 170.0])
    np.testing.assert_array_equal(mu_f_array(11.0, 8.0, 2e4, 0.54, 6.0, a, 5e6),
                                  [mu_f(11.0, 8.0, 2e4, 0.54, 6.0, x, 5e6) for x in a])
