"""Frames and rotations (Eqs. 1-4, 6, 9, 12, 14): closed forms and round trips."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlvstab import frames as f

lat_s = st.floats(-math.pi / 2, math.pi / 2)
lon_s = st.floats(-math.pi + 1e-12, math.pi)
h_s = st.floats(-1.0e5, 1.0e6)
ang_s = st.floats(-math.pi, math.pi)
quat_s = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda v: np.linalg.norm(v) > 1e-3)


# ------------------------------------------------------------------ geodesy
def test_wgs84_constants():
    assert f.WGS84_A_M == 6378137.0
    assert f.WGS84_F == 1.0 / 298.257223563
    assert f.OMEGA_EARTH_RADPS == 7.292115e-5
    # published WGS-84 semi-minor axis and e^2 (NIMA TR8350.2, Table 3.3)
    assert f.WGS84_B_M == pytest.approx(6356752.3142, abs=1e-4)
    assert f.WGS84_E2 == pytest.approx(6.69437999014e-3, rel=1e-11)


def test_geodetic_known_points():
    np.testing.assert_allclose(f.geodetic_to_ecef(0.0, 0.0, 0.0), [f.WGS84_A_M, 0, 0],
                               atol=1e-9)
    np.testing.assert_allclose(f.geodetic_to_ecef(math.pi / 2, 0.3, 100.0),
                               [0, 0, f.WGS84_B_M + 100.0], atol=1e-8)
    lat, lon, h = f.ecef_to_geodetic([0.0, 0.0, -f.WGS84_B_M - 5.0])
    assert lat == pytest.approx(-math.pi / 2) and h == pytest.approx(5.0, abs=1e-9)


@settings(max_examples=300, deadline=None)
@given(lat_s, lon_s, h_s)
def test_geodetic_ecef_round_trip_below_1mm(lat, lon, h):
    r = f.geodetic_to_ecef(lat, lon, h)
    lat2, lon2, h2 = f.ecef_to_geodetic(r)
    r2 = f.geodetic_to_ecef(lat2, lon2, h2)
    assert np.linalg.norm(r2 - r) < 1e-3
    assert abs(h2 - h) < 1e-3
    assert abs(lat2 - lat) < 1e-10   # 1e-10 rad = 0.6 mm on the ground
    lat3, lon3, h3 = f.ecef_to_geodetic_scalar(*r)  # hot-path version, 2 iterations
    assert abs(h3 - h) < 1e-4 and abs(lat3 - lat) < 1e-11
    np.testing.assert_allclose(f.geodetic_to_ecef_scalar(lat, lon, h), r, atol=1e-8)


def test_geodetic_vectorised_matches_scalar():
    lat = np.array([0.1, -0.7, 1.5])
    lon = np.array([2.0, -3.0, 0.0])
    h = np.array([0.0, 5.0e4, -20.0])
    r = f.geodetic_to_ecef(lat, lon, h)
    assert r.shape == (3, 3)
    lat2, lon2, h2 = f.ecef_to_geodetic(r)
    np.testing.assert_allclose(lat2, lat, atol=1e-12)
    np.testing.assert_allclose(h2, h, atol=1e-6)


# ------------------------------------------------------------------ ECI / ECEF, Eq. (1)
def test_C_e_i_eq1():
    t = 1234.5
    w = f.OMEGA_EARTH_RADPS * t
    expected = np.array([[math.cos(w), math.sin(w), 0], [-math.sin(w), math.cos(w), 0],
                         [0, 0, 1]])
    np.testing.assert_allclose(f.C_e_i(t), expected, atol=1e-15)
    np.testing.assert_array_equal(f.C_e_i(0.0), np.eye(3))
    # one sidereal day (2 pi / omega) brings the frames back into coincidence
    np.testing.assert_allclose(f.C_e_i(2 * math.pi / f.OMEGA_EARTH_RADPS), np.eye(3),
                               atol=1e-12)
    assert f.C_e_i(np.array([0.0, t])).shape == (2, 3, 3)


def test_earth_fixed_point_has_zero_relative_velocity():
    r_e = f.geodetic_to_ecef(0.09, -0.92, 10.0)
    t = 500.0
    r_i = f.ecef_to_eci(r_e, t)
    v_i = np.cross([0, 0, f.OMEGA_EARTH_RADPS], r_i)
    r_e2, v_e = f.eci_to_ecef_state(r_i, v_i, t)
    np.testing.assert_allclose(r_e2, r_e, atol=1e-8)
    np.testing.assert_allclose(v_e, 0.0, atol=1e-12)
    r_i2, v_i2 = f.ecef_to_eci_state(r_e, [0.0, 0.0, 0.0], t)
    np.testing.assert_allclose(v_i2, v_i, atol=1e-12)
    np.testing.assert_allclose(f.eci_to_ecef_scalar(t, *r_i), r_e, atol=1e-8)
    np.testing.assert_allclose(f.ecef_to_eci_scalar(t, *r_e), r_i, atol=1e-8)


# ------------------------------------------------------------------ pad frames, Eq. (2)
def test_pad_frame_axes_contract():
    lat, lon = 0.3, -0.9
    C0 = f.C_l_e(lat, lon, 0.0)
    ned = f.C_ned_e(lat, lon)
    # chi = 0: i North, j West, k Up
    np.testing.assert_allclose(C0, np.diag([1.0, -1.0, -1.0]) @ ned, atol=1e-15)
    chi = 0.7
    C = f.C_l_e(lat, lon, chi)
    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(C) == pytest.approx(1.0)
    np.testing.assert_allclose(np.cross(C[2], C[0]), C[1], atol=1e-15)  # j = k x i
    np.testing.assert_allclose(C[0], math.cos(chi) * ned[0] + math.sin(chi) * ned[1],
                               atol=1e-15)
    # k is the ellipsoid normal: gradient of x^2/a^2 + y^2/a^2 + z^2/b^2
    r = f.geodetic_to_ecef(lat, lon, 0.0)
    g = r / np.array([f.WGS84_A_M, f.WGS84_A_M, f.WGS84_B_M]) ** 2
    np.testing.assert_allclose(C[2], g / np.linalg.norm(g), atol=1e-15)


def test_pad_state_is_earth_fixed_eq2():
    lat, lon, chi = 0.0907571, -0.9215338, -0.02 * math.pi / 180
    C = f.C_l_e(lat, lon, chi)
    r_pad = f.geodetic_to_ecef(lat, lon, 0.0)
    # a point 100 m up the pad normal, co-rotating: constant r_l, zero v_l at any time
    for t in (0.0, 100.0, 3600.0):
        r_i = f.ecef_to_eci(r_pad + 100.0 * C[2], t)
        v_i = np.cross([0, 0, f.OMEGA_EARTH_RADPS], r_i)
        r_l, v_l = f.pad_state(r_i, v_i, t, C, r_pad)
        np.testing.assert_allclose(r_l, [0, 0, 100.0], atol=1e-7)
        np.testing.assert_allclose(v_l, 0.0, atol=1e-12)


# ------------------------------------------------------------------ Euler angles, Eq. (3)
def test_eq3_lift_off_attitude():
    C = f.C_b_l(math.pi, math.pi / 2, 0.0)
    np.testing.assert_allclose(C, [[0, 0, 1], [0, -1, 0], [1, 0, 0]], atol=1e-15)
    Cle = f.C_l_e(0.09, -0.92, -0.0003)
    q = f.quat_b_i_from_pad_euler(math.pi, math.pi / 2, 0.0, Cle, 0.0)
    np.testing.assert_allclose(f.quat_to_dcm(q),
                               np.array([[0, 0, 1], [0, -1, 0], [1, 0, 0]]) @ Cle,
                               atol=1e-15)
    # inverse at gimbal lock returns an equivalent triple with psi = 0
    phi, theta, psi = f.pad_euler_from_quat(q, Cle, 0.0)
    assert theta == pytest.approx(math.pi / 2) and psi == 0.0
    assert abs(phi) == pytest.approx(math.pi)


def test_nose_direction_in_pad_frame():
    theta, psi = 2.5, 0.2
    C = f.C_b_l(0.4, theta, psi)
    np.testing.assert_allclose(C[0], [math.cos(theta) * math.cos(psi),
                                      math.cos(theta) * math.sin(psi), math.sin(theta)],
                               atol=1e-15)
    # boost-back: theta = pi points the nose back up-range (-i_L)
    np.testing.assert_allclose(f.C_b_l(0.0, math.pi, 0.0)[0], [-1, 0, 0], atol=1e-15)


@settings(max_examples=300, deadline=None)
@given(ang_s, st.floats(-math.pi + 1e-3, math.pi), st.floats(-math.pi / 2 + 1e-3,
                                                             math.pi / 2 - 1e-3))
def test_euler_round_trip_away_from_gimbal_lock(phi, theta, psi):
    if abs(math.cos(theta)) < 1e-3:
        return
    C = f.C_b_l(phi, theta, psi)
    phi2, theta2, psi2 = f.euler_from_C_b_l(C)
    # the |psi| <= pi/2 branch reproduces the angles themselves
    assert math.remainder(phi2 - phi, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    assert theta2 == pytest.approx(theta, abs=1e-9)
    assert psi2 == pytest.approx(psi, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(ang_s, ang_s)
def test_euler_at_gimbal_lock_reproduces_dcm(phi, psi):
    C = f.C_b_l(phi, math.pi / 2, psi)
    np.testing.assert_allclose(f.C_b_l(*f.euler_from_C_b_l(C)), C, atol=1e-12)


# ------------------------------------------------------------------ quaternions, Eq. (9)
@settings(max_examples=300, deadline=None)
@given(quat_s)
def test_quat_dcm_round_trip(qraw):
    q = f.quat_normalise(np.array(qraw))
    C = f.quat_to_dcm(q)
    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(C) == pytest.approx(1.0, abs=1e-14)
    q2 = f.dcm_to_quat(C)
    assert q2[3] >= 0.0
    # q and -q are the same rotation (sign ambiguous when q4 = 0)
    assert min(np.abs(q2 - q).max(), np.abs(q2 + q).max()) < 1e-13
    np.testing.assert_allclose(f.quat_to_dcm(q2), C, atol=1e-14)


def test_quat_convention_passive_rotation_about_z():
    # q for a frame rotated by +a about z: C = R3(a)
    a = 0.8
    q = np.array([0.0, 0.0, math.sin(a / 2), math.cos(a / 2)])
    np.testing.assert_allclose(f.quat_to_dcm(q), f.rot3(a), atol=1e-15)


def test_quat_multiply_composes_like_dcms():
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = f.quat_normalise(rng.normal(size=4))
        p = f.quat_normalise(rng.normal(size=4))
        np.testing.assert_allclose(f.quat_to_dcm(f.quat_multiply(q, p)),
                                   f.quat_to_dcm(q) @ f.quat_to_dcm(p), atol=1e-14)
        np.testing.assert_allclose(f.quat_multiply(q, f.quat_conjugate(q)), [0, 0, 0, 1],
                                   atol=1e-15)


def test_quat_derivative_is_eq9_and_matches_dcm_kinematics():
    q = f.quat_normalise(np.array([0.1, -0.5, 0.3, 0.8]))
    w = np.array([0.3, -1.2, 2.0])
    q1, q2, q3, q4 = q
    xi = np.array([[q4, -q3, q2], [q3, q4, -q1], [-q2, q1, q4], [-q1, -q2, -q3]])
    np.testing.assert_allclose(f.quat_derivative(q, w), 0.5 * xi @ w, atol=1e-16)
    # dC_b_i/dt = -[w_b x] C_b_i (central difference)
    h = 1e-6
    dq = f.quat_derivative(q, w)
    dC = (f.quat_to_dcm(q + h * dq) - f.quat_to_dcm(q - h * dq)) / (2 * h)
    np.testing.assert_allclose(dC, -f.skew(w) @ f.quat_to_dcm(q), atol=1e-9)
    # norm preserved: q . dq = 0 (to the round-off of a 4-term sum, a few ulp of |dq|)
    assert float(q @ dq) == pytest.approx(0.0, abs=8.0 * np.finfo(float).eps
                                          * float(np.linalg.norm(dq)))


def test_scalar_rotations_match_dcm():
    q = f.quat_normalise(np.array([0.4, 0.1, -0.7, 0.2]))
    v = np.array([1.0, -2.0, 3.0])
    C = f.quat_to_dcm(q)
    np.testing.assert_allclose(f.quat_rotate_i_to_b_scalar(*q, *v), C @ v, atol=1e-14)
    np.testing.assert_allclose(f.quat_rotate_b_to_i_scalar(*q, *v), C.T @ v, atol=1e-14)


# ------------------------------------------------------------------ velocity frame, wind
def test_velocity_frame_eq4_and_aero_angles():
    from rlvstab.vehicle.angles import aero_angles
    v_b = np.array([50.0, -20.0, 30.0])
    alpha, beta, alpha_eff = aero_angles(*v_b)
    C = f.C_v_b(alpha, beta)
    np.testing.assert_allclose(C @ v_b, [np.linalg.norm(v_b), 0, 0], atol=1e-12)
    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-15)


def test_wind_eq6_from_west_blows_east():
    lat, lon, chi = 0.5, 0.2, 0.3
    Cle = f.C_l_e(lat, lon, chi)
    ned = f.C_ned_e(lat, lon)
    w_e = f.wind_ecef(0.0, 6.0, Cle.T, chi)   # 6 m/s from due West
    np.testing.assert_allclose(ned @ w_e, [0.0, 6.0, 0.0], atol=1e-14)
    w_e = f.wind_ecef(np.array([3.0, -1.0]), np.array([0.0, 2.0]), Cle.T, chi)
    np.testing.assert_allclose(w_e @ ned.T, [[3.0, 0, 0], [-1.0, 2.0, 0]], atol=1e-14)
    # one expression: the array form, the scalar form and the basis agree bit for bit
    basis = f.wind_basis_ecef(Cle.T, chi)
    for k, (wn, we) in enumerate([(3.0, 0.0), (-1.0, 2.0)]):
        assert tuple(w_e[k]) == f.wind_ecef_scalar(wn, we, basis)
    np.testing.assert_allclose(ned @ np.array(basis).T, [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]],
                               atol=1e-15)


def test_euler_vectorised_matches_scalar():
    phi = np.array([0.3, -2.0, math.pi, 1.0])
    theta = np.array([2.5, -0.4, math.pi / 2, math.pi])
    psi = np.array([0.2, -1.0, 0.0, 0.1])
    C = f.C_b_l(phi, theta, psi)
    assert C.shape == (4, 3, 3)
    for k in range(4):
        np.testing.assert_allclose(C[k], f.C_b_l(phi[k], theta[k], psi[k]), atol=1e-15)
    angles = np.array(f.euler_from_C_b_l(C))
    for k in range(4):
        np.testing.assert_allclose(angles[:, k], f.euler_from_C_b_l(C[k]), atol=1e-15)
    # pad Euler angles of a quaternion history
    Cle = f.C_l_e(0.09, -0.92, 0.0)
    t = np.array([0.0, 10.0, 20.0, 30.0])
    q = np.array([f.quat_b_i_from_pad_euler(a, b, c, Cle, tk)
                  for a, b, c, tk in zip(phi, theta, psi, t)])
    back = np.array(f.pad_euler_from_quat(q, Cle, t))
    np.testing.assert_allclose(back[1], theta, atol=1e-9)
    for k in (0, 1, 3):   # away from the lock, all three angles come back
        np.testing.assert_allclose(np.remainder(back[:, k] - [phi[k], theta[k], psi[k]]
                                                + math.pi, 2 * math.pi) - math.pi, 0.0,
                                   atol=1e-9)


def test_scalar_quaternion_dcm_equals_the_numpy_one():
    from rlvstab.frames import quat_to_dcm, quat_to_dcm_scalar
    rng = np.random.default_rng(3)
    for q in rng.normal(size=(20, 4)):
        q = q / np.linalg.norm(q)
        np.testing.assert_allclose(np.reshape(quat_to_dcm_scalar(*q), (3, 3)),
                                   quat_to_dcm(q), atol=1e-15)


def test_plain_float_products_are_the_matrix_products():
    """``mat_vec_scalar`` is ``M v`` and ``mat_t_vec_scalar`` is ``M^T v`` (to rounding),
    and one undoes the other for a rotation."""
    import numpy as np

    from rlvstab.frames.rotations import mat_t_vec_scalar, mat_vec_scalar, rot1, rot3
    m = rot3(0.7) @ rot1(-0.4)
    rows = tuple(tuple(float(x) for x in r) for r in m)
    v = (0.3, -1.2, 2.5)
    assert np.allclose(mat_vec_scalar(rows, v), m @ np.array(v), atol=1e-15)
    assert np.allclose(mat_t_vec_scalar(rows, v), m.T @ np.array(v), atol=1e-15)
    assert np.allclose(mat_t_vec_scalar(rows, mat_vec_scalar(rows, v)), v, atol=1e-15)
