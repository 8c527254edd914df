"""Gravity models: EGM2008 (Eq. 5), J2 closed form, point mass."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from rlvstab.environment.gravity import (C20_EGM2008, EGM2008, GM_EGM2008_M3PS2,
                                         R_EGM2008_M, J2Gravity, PointMassGravity,
                                         j2_acceleration_ecef)
from rlvstab.errors import ConfigError

WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_B_M = WGS84_A_M * (1.0 - WGS84_F)
OMEGA_EARTH_RADPS = 7.292115e-5
# WGS-84 normal gravity (gravitation + centrifugal) on the ellipsoid, NIMA TR8350.2 Table 3.4
GAMMA_EQUATOR_MPS2 = 9.7803253359
GAMMA_POLE_MPS2 = 9.8321849378


def _geodetic_to_ecef(lat_rad, lon_rad, h_m=0.0):
    e2 = WGS84_F * (2.0 - WGS84_F)
    n = WGS84_A_M / np.sqrt(1.0 - e2 * np.sin(lat_rad) ** 2)
    return np.stack([(n + h_m) * np.cos(lat_rad) * np.cos(lon_rad),
                     (n + h_m) * np.cos(lat_rad) * np.sin(lon_rad),
                     (n * (1.0 - e2) + h_m) * np.sin(lat_rad)], axis=-1)


@pytest.fixture(scope="module")
def egm120():
    return EGM2008()


def _random_positions(n, seed=3):
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    radius = WGS84_A_M + rng.uniform(-20e3, 2000e3, size=(n, 1))
    return u * radius


def test_constants_are_those_of_the_egm2008_model(egm120):
    model = egm120._model
    assert model.gm == GM_EGM2008_M3PS2
    assert model.radius == R_EGM2008_M
    assert model.get_c(2, 0) == C20_EGM2008


def test_j2_surface_gravity_matches_wgs84_normal_gravity():
    g = J2Gravity()
    g_eq = np.linalg.norm(g.acceleration_ecef([WGS84_A_M, 0.0, 0.0]))
    g_pole = np.linalg.norm(g.acceleration_ecef([0.0, 0.0, WGS84_B_M]))
    # add the centrifugal acceleration back at the equator (none at the pole)
    assert g_eq - OMEGA_EARTH_RADPS ** 2 * WGS84_A_M == pytest.approx(GAMMA_EQUATOR_MPS2,
                                                                       abs=2e-4)
    assert g_pole == pytest.approx(GAMMA_POLE_MPS2, abs=2e-4)
    assert 9.81 < g_eq < 9.82  # gravitation alone, without centrifugal


def test_egm2008_degree2_order0_is_the_j2_field():
    r = _random_positions(200)
    g20 = EGM2008(2, 0).acceleration_ecef(r)
    gj2 = J2Gravity().acceleration_ecef(r)
    err = np.linalg.norm(g20 - gj2, axis=1) / np.linalg.norm(gj2, axis=1)
    assert err.max() < 1e-12
    for ri, gi in zip(r[:20], gj2[:20]):
        scalar = j2_acceleration_ecef(*map(float, ri))
        assert all(type(c) is float for c in scalar)
        np.testing.assert_allclose(scalar, gi, rtol=1e-13, atol=1e-15)


def test_point_mass_is_inverse_square_and_radial():
    r = _random_positions(50)
    g = PointMassGravity().acceleration_ecef(r)
    rn = np.linalg.norm(r, axis=1)
    np.testing.assert_allclose(np.linalg.norm(g, axis=1), GM_EGM2008_M3PS2 / rn ** 2,
                               rtol=1e-14)
    np.testing.assert_allclose(np.einsum("ij,ij->i", g, r) / (np.linalg.norm(g, axis=1) * rn),
                               -1.0, rtol=1e-14)
    np.testing.assert_allclose(EGM2008(0, 0).acceleration_ecef(r), g, rtol=1e-12)
    x, y, z = map(float, r[0])
    np.testing.assert_allclose(PointMassGravity().acceleration_xyz(x, y, z), g[0], rtol=1e-14)


def test_degree120_departs_from_j2_by_a_bounded_amount(egm120):
    lat, lon = np.meshgrid(np.radians(np.arange(-87.5, 90.0, 5.0)),
                           np.radians(np.arange(0.0, 360.0, 5.0)), indexing="ij")
    surface = _geodetic_to_ecef(lat.ravel(), lon.ravel()).reshape(-1, 3)
    res = np.linalg.norm(egm120.residual_ecef(surface), axis=1)
    # gravity anomalies and deflections: ~1e-4..1e-3 m/s^2 typical, up to ~2.3e-3 over the
    # Himalaya at degree 120; far below the 3.4e-2 m/s^2 J2 term itself
    assert 1e-4 < np.sqrt(np.mean(res ** 2)) < 1e-3
    assert res.max() < 3e-3
    # over the launch site (Kourou, 5.24 N, 52.77 W) and along the flight altitudes
    kourou = np.radians([5.24, -52.77])
    for h in (0.0, 20e3, 80e3):
        r = _geodetic_to_ecef(kourou[0], kourou[1], h)
        assert np.linalg.norm(egm120.residual_ecef(r)) < 1e-3
    # the higher harmonics attenuate with altitude like (R/r)^n
    high = _geodetic_to_ecef(lat.ravel(), lon.ravel(), 1000e3).reshape(-1, 3)
    assert np.linalg.norm(egm120.residual_ecef(high), axis=1).max() < 0.3 * res.max()


def test_degree120_field_is_a_potential_gradient_in_free_space(egm120):
    # the gravity-gradient tensor dg_i/dx_j is symmetric (curl-free) and traceless (Laplace)
    r0 = _geodetic_to_ecef(math.radians(5.24), math.radians(-52.77), 30e3)
    step = 5.0
    jac = np.empty((3, 3))
    for j in range(3):
        d = np.zeros(3)
        d[j] = step
        jac[:, j] = (egm120.acceleration_ecef(r0 + d) - egm120.acceleration_ecef(r0 - d)) / (
            2.0 * step)
    scale = np.abs(jac).max()  # ~3e-6 1/s^2
    assert 2e-6 < scale < 4e-6
    assert np.abs(jac - jac.T).max() < 1e-6 * scale
    assert abs(np.trace(jac)) < 1e-6 * scale


def test_vector_input_and_residual(egm120):
    r = _random_positions(5)
    g = egm120.acceleration_ecef(r)
    assert g.shape == (5, 3)
    for i in range(5):
        np.testing.assert_array_equal(g[i], egm120.acceleration_ecef(r[i]))
        np.testing.assert_allclose(egm120.residual_xyz(*map(float, r[i])),
                                   g[i] - J2Gravity().acceleration_ecef(r[i]), rtol=0.0,
                                   atol=1e-13)  # round-off of a 10 m/s^2 difference
    np.testing.assert_allclose(egm120.residual_ecef(r), g - J2Gravity().acceleration_ecef(r),
                               rtol=0.0, atol=1e-13)
    np.testing.assert_array_equal(egm120.acceleration_xyz(*map(float, r[0])), g[0])


@pytest.mark.parametrize("degree, order", [(2, 3), (121, 0), (-1, 0), (5, -1), (2.5, 0),
                                           (True, 0), ("120", 120)])
def test_invalid_degree_order_rejected(degree, order):
    with pytest.raises(ConfigError):
        EGM2008(degree, order)


def test_invalid_positions_rejected(egm120):
    with pytest.raises(ConfigError):
        egm120.acceleration_ecef([1.0, 2.0])
    with pytest.raises(ConfigError):
        egm120.acceleration_ecef([np.nan, 0.0, 7e6])
    with pytest.raises(ConfigError):
        J2Gravity().acceleration_ecef([0.0, 0.0, 0.0])


def test_egm2008_survives_pickling_for_worker_processes(egm120):
    r = _random_positions(3)
    copy = pickle.loads(pickle.dumps(EGM2008(20, 10)))
    assert (copy.degree, copy.order) == (20, 10)
    np.testing.assert_array_equal(copy.acceleration_ecef(r), EGM2008(20, 10).acceleration_ecef(r))


def test_j2_scalar_with_parameters_point_mass_and_scaled_field():
    from rlvstab.environment.gravity import GM_EGM2008_M3PS2
    r = (7.0e6, -1.0e6, 2.0e6)
    g0 = j2_acceleration_ecef(*r, j2=0.0)
    np.testing.assert_allclose(g0, PointMassGravity().acceleration_xyz(*r), rtol=1e-14)
    # the J2 term scales with j2 GM R^2 (and the central term with GM)
    gm2 = j2_acceleration_ecef(*r, gm_m3ps2=2.0 * GM_EGM2008_M3PS2)
    np.testing.assert_allclose(gm2, 2.0 * np.array(j2_acceleration_ecef(*r)), rtol=1e-14)
