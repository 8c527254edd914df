"""The aerodynamic angles, Eqs. (12) and (14): one owner, scalar and array forms agree."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlvstab.vehicle.angles import aero_angles, aero_angles_array, alpha_eff_from_angles


def test_closed_form_values():
    v = np.array([50.0, -20.0, 30.0])
    alpha, beta, alpha_eff = aero_angles(*v)
    assert alpha == pytest.approx(math.atan2(30.0, 50.0), rel=1e-15)
    assert beta == pytest.approx(math.asin(-20.0 / np.linalg.norm(v)), rel=1e-15)
    assert alpha_eff == pytest.approx(math.acos(math.cos(alpha) * math.cos(beta)), rel=1e-14)
    assert aero_angles(0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)
    assert aero_angles(-10.0, 0.0, 0.0)[2] == math.pi


@pytest.mark.parametrize("eps", [1e-9, 1e-7, 1e-5, 1e-3])
def test_alpha_eff_precise_near_base_first(eps):
    # base-first flow at pi - eps, in the pitch plane and out of it: arccos would lose
    # about half the digits here (error ~ 1e-8 rad), the atan2 form keeps them
    for phi in (0.0, 0.7, math.pi / 2):
        v = 80.0 * np.array([-math.cos(eps), math.sin(eps) * math.sin(phi),
                             math.sin(eps) * math.cos(phi)])
        assert abs(aero_angles(*v)[2] - (math.pi - eps)) < 1e-12
        assert abs(aero_angles_array(v)[2] - (math.pi - eps)) < 1e-12
    assert abs(alpha_eff_from_angles(math.pi - eps, 0.0) - (math.pi - eps)) < 1e-12
    assert abs(alpha_eff_from_angles(eps, 0.0) - eps) < 1e-20 + 1e-12 * eps


def test_array_form_equals_scalar_form():
    rng = np.random.default_rng(3)
    v = rng.normal(size=(200, 3)) * 100.0
    v[0] = 0.0
    a, b, ae = aero_angles_array(v)
    scalar = np.array([aero_angles(*x) for x in v])    # numpy's atan2 may differ by an ulp
    np.testing.assert_allclose(np.stack([a, b, ae], -1), scalar, rtol=1e-15, atol=0)
    assert alpha_eff_from_angles(a, b) == pytest.approx(ae, abs=1e-13)


def test_alpha_first_quadrant_one_owner():
    from rlvstab.analysis import effectiveness as eff
    from rlvstab.vehicle.aerodynamics import q_alpha
    from rlvstab.vehicle.angles import alpha_first_quadrant
    a = np.radians([0.0, 3.0, 90.0, 170.0, 180.0])
    # exactly min(a, pi - a) on Eq. (14)'s range, scalar and array alike
    np.testing.assert_array_equal(alpha_first_quadrant(a), np.minimum(a, math.pi - a))
    assert alpha_first_quadrant(float(a[3])) == math.pi - float(a[3])
    assert eff.q_alpha is q_alpha and eff.alpha_first_quadrant is alpha_first_quadrant
    assert q_alpha(2e4, float(a[3])) == 2e4 * (math.pi - float(a[3]))
