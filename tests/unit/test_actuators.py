"""TVC, fins, thrusters and the whole booster force model against Eqs. (21)-(36) by hand.

Body frame: x along the axis to the nose; a force F at station x on the axis has the moment
(x - x_cg) e_x x F = (0, -(x - x_cg) F_z, (x - x_cg) F_y) about the CG.
"""

import math
import random

import numpy as np
import pytest

from rlvstab.config import load_vehicle
from rlvstab.units import DEG
from rlvstab.vehicle import actuators as act
from rlvstab.vehicle.propulsion import clamp_thrust, mass_flow_kg_s


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


# ---------------------------------------------------------------- propulsion, Eq. (26)

def test_mass_flow_eq26():
    # 2 MN at Isp 282 s: 2e6 / (282 * 9.80665) = 2e6 / 2765.4753 = 723.2030 kg/s
    assert mass_flow_kg_s(2.0e6, 282.0) == pytest.approx(723.203, abs=1e-3)
    # 600 kN boostback for 30 s (paper Sec. III.A): 600e3*30/2765.4753 = 6508.8 kg,
    # 7.06 % of 92250 kg (feasibility study: "the boostback takes a fixed 7.05 %")
    burnt = mass_flow_kg_s(600.0e3, 282.0) * 30.0
    assert burnt == pytest.approx(6508.83, abs=0.01)
    assert burnt / 92250.0 == pytest.approx(0.0705, abs=0.0005)
    # vectorised
    np.testing.assert_allclose(mass_flow_kg_s(np.array([0.0, 2.0e6]), 282.0), [0.0, 723.2030],
                               atol=1e-4)


def test_clamp_thrust(vehicle):
    e = vehicle.engine                          # floor (10 kN) .. 800 kN
    assert 0.0 < e.thrust_min_n < 300.0e3 < e.thrust_max_n
    assert clamp_thrust(0.5 * e.thrust_min_n, e) == e.thrust_min_n   # lit: not below floor
    assert clamp_thrust(2.0e6, e) == e.thrust_max_n
    assert clamp_thrust(300.0e3, e) == 300.0e3
    assert clamp_thrust(0.0, e) == 0.0          # zero command: engine off
    assert clamp_thrust(300.0e3, e, engine_on=False) == 0.0


# ---------------------------------------------------------------- TVC, Eqs. (21), (23), (24)

def test_tvc_zero_deflection():
    f = act.tvc_force_body(1.0e6, 0.0, 0.0)
    assert f == (1.0e6, 0.0, 0.0)
    assert act.tvc_moment_body(f, 0.3, 8.68) == (0.0, -0.0, 0.0)


def test_tvc_pure_pitch():
    # T = 2 MN, beta_y = 5 deg: F = 2e6 (cos 5, 0, -sin 5) = (1992389.4, 0, -174311.5) N
    # pivot 0.3 m, CG 8.3 m: d = -8.0 m; M_y = -d F_z = -(-8)(-174311.5) = -1394492 N m
    f = act.tvc_force_body(2.0e6, 5.0 * DEG, 0.0)
    assert f == pytest.approx((1992389.4, 0.0, -174311.5), abs=0.1)
    m = act.tvc_moment_body(f, 0.3, 8.3)
    assert m == pytest.approx((0.0, -1394492.0, 0.0), abs=1.0)


def test_tvc_pure_yaw():
    # beta_z = -3 deg: F = T (cos 3, -sin 3, 0) = (1997259.1, -104671.9, 0) N
    # M_z = d F_y = (-8)(-104671.9) = +837375.3 N m
    f = act.tvc_force_body(2.0e6, 0.0, -3.0 * DEG)
    assert f == pytest.approx((1997259.1, -104671.9, 0.0), abs=0.1)
    m = act.tvc_moment_body(f, 0.3, 8.3)
    assert m == pytest.approx((0.0, 0.0, 837375.3), abs=0.1)


def test_tvc_thrust_magnitude_preserved():
    for by, bz in ((0.1, 0.2), (-0.25, 0.05), (0.26, -0.26)):
        f = act.tvc_force_body(7.0e5, by, bz)
        assert math.hypot(*f) == pytest.approx(7.0e5, rel=1e-12)


def test_mu_c_is_the_small_angle_pitch_acceleration():
    # Eq. (25): M_y / J_N = -mu_c beta_y (to first order); mu_c = (8.3-0.3)*2e6/5e6 = 3.2 /s^2
    assert act.mu_c(8.3, 0.3, 2.0e6, 5.0e6) == pytest.approx(3.2)
    beta = 1e-4
    m = act.tvc_moment_body(act.tvc_force_body(2.0e6, beta, 0.0), 0.3, 8.3)
    assert m[1] / 5.0e6 == pytest.approx(-3.2 * beta, rel=1e-7)


# ---------------------------------------------------------------- fins, Eqs. (27)-(32)

def test_fin_coefficient_eq27():
    assert act.fin_normal_coefficient(30 * DEG, 6.0) == pytest.approx(3.0)
    assert act.fin_normal_coefficient(0.0, 6.0) == 0.0


def test_fin_at_beta_fin_equal_alpha_gives_no_force():
    # Eq. (28): alpha_fin = beta_fin - alpha = 0  ->  C_fin = 0
    assert act.pitch_fin_force_body(3.0e4, 0.54, 6.0, 7 * DEG, 7 * DEG) == pytest.approx(
        (0.0, 0.0, 0.0), abs=1e-9)
    # Eq. (29): alpha_fin = -beta_fin - beta = 0 for beta_fin = -beta
    assert act.yaw_fin_force_body(3.0e4, 0.54, 6.0, -4 * DEG, 4 * DEG) == pytest.approx(
        (0.0, 0.0, 0.0), abs=1e-9)


def test_pitch_fin_pure_deflection():
    # Q = 20 kPa, S = 0.54, C = 6, alpha = 0, beta_fin = 10 deg:
    # N = 20000*0.54*6*sin 10 = 64800*0.173648 = 11252.4 N
    # F = N (-sin 10, 0, cos 10) = (-1953.95, 0, 11081.5) N
    f = act.pitch_fin_force_body(2.0e4, 0.54, 6.0, 10 * DEG, 0.0)
    assert f == pytest.approx((-1953.95, 0.0, 11081.5), abs=0.1)


def test_yaw_fin_pure_deflection():
    # beta = 0, beta_fin = 10 deg: alpha_fin = -10 deg, N = -11252.4 N
    # F = N (sin 10, cos 10, 0) = (-1953.95, -11081.5, 0) N
    f = act.yaw_fin_force_body(2.0e4, 0.54, 6.0, 10 * DEG, 0.0)
    assert f == pytest.approx((-1953.95, -11081.5, 0.0), abs=0.1)


def test_fins_total_pure_pitch(vehicle):
    # Both pitch fins at 10 deg, yaw fins 0, alpha = beta = 0, Q = 20 kPa, x_cg = 8.0 m:
    # F = 2 (-1953.95, 0, 11081.5) = (-3907.9, 0, 22163.0) N
    # d = x_fin - x_cg = 11.0 - 8.0 = 3.0 m: M_y = -3.0*22163.0 = -66489 N m, M_z = 0
    f, m = act.fins_force_moment_body(2.0e4, 0.0, 0.0, (10 * DEG, 10 * DEG, 0.0, 0.0),
                                      vehicle.fins, 8.0)
    assert f == pytest.approx((-3907.9, 0.0, 22163.0), abs=0.2)
    assert m == pytest.approx((0.0, -66489.0, 0.0), abs=1.0)


def test_fins_total_pure_yaw(vehicle):
    # Both yaw fins at 10 deg: F_y = 2(-11081.5) = -22163.0 N; M_z = d F_y = -66489 N m
    f, m = act.fins_force_moment_body(2.0e4, 0.0, 0.0, (0.0, 0.0, 10 * DEG, 10 * DEG),
                                      vehicle.fins, 8.0)
    assert f == pytest.approx((-3907.9, -22163.0, 0.0), abs=0.2)
    assert m == pytest.approx((0.0, 0.0, -66489.0), abs=1.0)


def test_fins_zero_deflection_zero_incidence(vehicle):
    f, m = act.fins_force_moment_body(5.0e4, 0.0, 0.0, (0.0,) * 4, vehicle.fins, 8.0)
    assert f == (0.0, 0.0, 0.0) and m == (0.0, -0.0, 0.0)


def test_undeflected_fins_weathercock(vehicle):
    # At alpha = 5 deg with undeflected fins: alpha_fin = -5 deg, F_z = 2 Q S C sin(-5) < 0,
    # i.e. the fins push against the crossflow (v_z > 0), a restoring moment for fins
    # behind the CG and a destabilising one for fins ahead of it (here: ahead, d = 3 m).
    f, m = act.fins_force_moment_body(2.0e4, 5 * DEG, 0.0, (0.0,) * 4, vehicle.fins, 8.0)
    assert f[2] == pytest.approx(2 * 64800 * math.sin(-5 * DEG), rel=1e-12)
    assert m[1] > 0.0   # nose-up: increases alpha (fins ahead of the CG)


def test_mu_f_is_the_small_angle_fin_acceleration(vehicle):
    # Eq. (32): with both pitch fins deflected by a small delta around 0 at alpha = 3 deg,
    # M_y / J_N = -mu_f delta;  mu_f = 2*(11-8)*2e4*0.54*6*cos(-3 deg)/5e6 = 0.07765 /s^2
    q, alpha, jn = 2.0e4, 3 * DEG, 5.0e6
    mu = act.mu_f(11.0, 8.0, q, 0.54, 6.0, -alpha, jn)
    assert mu == pytest.approx(2 * 3.0 * 2e4 * 0.54 * 6 * math.cos(3 * DEG) / 5e6, rel=1e-12)
    delta = 1e-5
    _, m0 = act.fins_force_moment_body(q, alpha, 0.0, (0.0,) * 4, vehicle.fins, 8.0)
    _, m1 = act.fins_force_moment_body(q, alpha, 0.0, (delta, delta, 0.0, 0.0), vehicle.fins,
                                       8.0)
    assert (m1[1] - m0[1]) / jn / delta == pytest.approx(-mu, rel=1e-4)


def test_yaw_fin_pair_eq53():
    # k_phi = 0.1 s, phi_dot = 0.2 rad/s -> +/- 0.02 rad about beta_fin_z = 0.05
    b3, b4 = act.yaw_fin_pair(0.05, 0.1, 0.2)
    assert (b3, b4) == pytest.approx((0.07, 0.03))


def test_fins_have_no_roll_moment_in_the_paper_model(vehicle):
    # Eq. (31) with every fin on the axis: differential deflection gives no roll moment.
    b3, b4 = act.yaw_fin_pair(0.0, 0.1, 0.5)
    _, m = act.fins_force_moment_body(3.0e4, 0.0, 0.0, (0.0, 0.0, b3, b4), vehicle.fins, 8.0)
    assert m[0] == 0.0


def test_roll_arm_extension_damps_roll_rate(vehicle):
    # Extension: fins at a radial arm r; Eq. (53) with k_phi > 0 opposes the roll rate in
    # nose-first flight.  Small deflections: F_y,i ~ -Q S C beta_i, fin 3 at -z, fin 4 at +z:
    # M_x = -z3 F_y3 - z4 F_y4 = r (F_y3 - F_y4) ~ -2 r Q S C k_phi phi_dot.
    q, r, kphi, p = 3.0e4, 1.5, 0.1, 0.01
    b3, b4 = act.yaw_fin_pair(0.0, kphi, p)
    _, m = act.fins_force_moment_body(q, 0.0, 0.0, (0.0, 0.0, b3, b4), vehicle.fins, 8.0,
                                      roll_arm_m=r)
    assert m[0] == pytest.approx(-2 * r * q * 0.54 * 6.0 * kphi * p, rel=1e-3)
    # Pitch/yaw moments of symmetric deflections unchanged by the arm (to 1e-12).
    _, m_axis = act.fins_force_moment_body(q, 0.1, 0.05, (0.1, 0.1, 0.2, 0.2), vehicle.fins,
                                           8.0)
    _, m_arm = act.fins_force_moment_body(q, 0.1, 0.05, (0.1, 0.1, 0.2, 0.2), vehicle.fins,
                                          8.0, roll_arm_m=r)
    assert m_arm == pytest.approx(m_axis, abs=1e-6 * max(map(abs, m_axis)))


# ---------------------------------------------------------------- thrusters, Eqs. (34)-(36)

def test_thruster_sign_switch(vehicle):
    t = vehicle.thrusters                      # 400 N at x = 11 m
    x_cg = 4.5                                 # d = 6.5 m
    # +1 pitch: F = 400 k_b; M_y = -d F_z = -6.5*400 = -2600 N m
    assert act.thruster_force_body(1.0, 0.0, t.thrust_n) == (0.0, -0.0, 400.0)
    assert act.thruster_moment_body(1.0, 0.0, t.thrust_n, t.x_thr_m, x_cg) == pytest.approx(
        (0.0, -2600.0, 0.0))
    # -1 pitch: everything reverses, and the thruster on the other side fires
    assert act.thruster_force_body(-1.0, 0.0, t.thrust_n) == (0.0, -0.0, -400.0)
    assert act.thruster_moment_body(-1.0, 0.0, t.thrust_n, t.x_thr_m, x_cg) == pytest.approx(
        (0.0, 2600.0, 0.0))
    py_pos, _ = act.thruster_positions_b(1.0, 0.0, t.x_thr_m, 1.5)
    py_neg, _ = act.thruster_positions_b(-1.0, 0.0, t.x_thr_m, 1.5)
    assert py_pos == (11.0, 0.0, -1.5) and py_neg == (11.0, 0.0, 1.5)
    # yaw: +0.5 -> F = -200 j_b, fires the +y thruster; M_z = d F_y = -1300 N m
    assert act.thruster_force_body(0.0, 0.5, t.thrust_n) == (0.0, -200.0, 0.0)
    assert act.thruster_moment_body(0.0, 0.5, t.thrust_n, t.x_thr_m, x_cg) == pytest.approx(
        (0.0, 0.0, -1300.0))
    _, pz = act.thruster_positions_b(0.0, 0.5, t.x_thr_m, 1.5)
    assert pz == (11.0, 1.5, 0.0)


def test_thruster_moment_equals_eq35_with_side_positions():
    # Eq. (35) with the actual (off-axis) firing thruster: the radial offset is parallel to
    # the thruster's force, so r x F equals the axis formula.
    for cy, cz in ((0.7, -0.3), (-1.0, 1.0), (0.2, 0.9), (-0.4, -0.6)):
        py, pz = act.thruster_positions_b(cy, cz, 11.0, 1.5)
        fy_ = np.array([0.0, 0.0, 400.0 * cy])
        fz_ = np.array([0.0, -400.0 * cz, 0.0])
        cg = np.array([4.5, 0.0, 0.0])
        m = np.cross(np.array(py) - cg, fy_) + np.cross(np.array(pz) - cg, fz_)
        assert act.thruster_moment_body(cy, cz, 400.0, 11.0, 4.5) == pytest.approx(
            tuple(m), abs=1e-9)


def test_mu_t():
    # Eq. (36): (11 - 4.5)*400/78767.4 = 0.0330087 1/s^2 (stage after separation at MECO)
    assert act.mu_t(11.0, 4.5, 400.0, 78767.4) == pytest.approx(2600.0 / 78767.4)
    m = act.thruster_moment_body(0.3, 0.0, 400.0, 11.0, 4.5)
    assert m[1] / 78767.4 == pytest.approx(-act.mu_t(11.0, 4.5, 400.0, 78767.4) * 0.3)


# ---------------------------------------------------------------- saturation

def test_saturate():
    assert act.saturate(0.5, 0.3) == 0.3
    assert act.saturate(-0.5, 0.3) == -0.3
    assert act.saturate(0.1, 0.3) == 0.1


# ---------------------------------------------------------------- whole booster, Eqs. (7)-(8)

def test_booster_engine_only(vehicle):
    f, m = act.booster_forces_moments_body(vehicle, 0.0, 0.0, 5.0, 0.0, (0.0, 0.0, 0.0),
                                           8.68, 2.0e6)
    assert f == (2.0e6, 0.0, 0.0) and m == pytest.approx((0.0, 0.0, 0.0))


def test_booster_axial_flow_is_pure_drag(vehicle):
    # Nose-first along x: alpha_eff = 0, F = -Q S C_D e_x; no moment.
    # Q = 30 kPa, C_D = 0.5: F_x = -30000*7.0686*0.5 = -106029 N
    f, m = act.booster_forces_moments_body(vehicle, 0.5, 0.0, 20.0, 3.0e4, (600.0, 0.0, 0.0),
                                           8.68, 0.0)
    assert f == pytest.approx((-106029.0, 0.0, 0.0), abs=1.0)
    assert m == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)


def test_booster_aero_drag_and_lift_in_velocity_frame(vehicle):
    # alpha = 8 deg in the pitch plane: the component along v_air must be -Q S C_D (drag)
    # and the component normal to it, in the x-z plane, magnitude Q S C_L (Eq. 13).
    q, cd, cl, a = 2.0e4, 0.4, 0.3, 8 * DEG
    v = (500 * math.cos(a), 0.0, 500 * math.sin(a))
    # pitch fins at beta_fin = alpha carry no load (Eq. 28), so only the body acts
    f, m = act.booster_forces_moments_body(vehicle, cd, cl, 20.0, q, v, 8.68, 0.0,
                                           fin_rad=(a, a, 0.0, 0.0))
    vhat = np.array(v) / 500.0
    fv = np.array(f)
    qs = q * vehicle.aero.s_ref_m2
    assert fv @ vhat == pytest.approx(-qs * cd, rel=1e-12)
    assert np.linalg.norm(fv - (fv @ vhat) * vhat) == pytest.approx(qs * cl, rel=1e-12)
    assert f[1] == 0.0
    # normal force against the crossflow (C_N > 0), CP ahead of CG -> nose-up moment (+M_y)
    assert f[2] < 0.0 and m[1] > 0.0


def test_booster_limits_applied(vehicle):
    # 30 deg TVC command is saturated at 15 deg; 2.0 thruster command at 1.0; 60 deg fins at
    # the vehicle file's fin limit (35 deg).
    args = (vehicle, 0.0, 0.0, 5.0, 1.0e4, (300.0, 0.0, 0.0), 8.0, 1.0e6)
    f_sat, m_sat = act.booster_forces_moments_body(*args, tvc_rad=(30 * DEG, 0.0),
                                                   fin_rad=(60 * DEG,) * 4,
                                                   thruster_cmd=(2.0, -2.0))
    f_lim, m_lim = act.booster_forces_moments_body(*args, tvc_rad=(15 * DEG, 0.0),
                                                   fin_rad=(vehicle.fins.max_deflection_rad,) * 4,
                                                   thruster_cmd=(1.0, -1.0))
    assert f_sat == pytest.approx(f_lim) and m_sat == pytest.approx(m_lim)
    f_raw, _ = act.booster_forces_moments_body(*args, tvc_rad=(30 * DEG, 0.0),
                                               apply_limits=False)
    f_raw0, _ = act.booster_forces_moments_body(*args, apply_limits=False)
    assert f_raw[2] - f_raw0[2] == pytest.approx(-1.0e6 * math.sin(30 * DEG), rel=1e-9)


def test_booster_is_the_sum_of_the_parts(vehicle):
    q, v, x_cg, T = 1.5e4, (-400.0, 30.0, -50.0), 4.5, 5.0e5
    tvc, fins, thr = (0.02, -0.03), (0.1, 0.12, -0.2, -0.15), (0.4, -0.7)
    cd, cl, xcp = 1.2, -0.1, 3.0
    f, m = act.booster_forces_moments_body(vehicle, cd, cl, xcp, q, v, x_cg, T, tvc, fins, thr)
    from rlvstab.vehicle.aerodynamics import aero_angles, aero_force_body, aero_moment_body
    alpha, beta, ae = aero_angles(*v)
    fa = aero_force_body(q, vehicle.aero.s_ref_m2, cd, cl, ae, *v)
    ma = aero_moment_body(xcp, x_cg, *fa)
    ft = act.tvc_force_body(T, *tvc)
    mt = act.tvc_moment_body(ft, vehicle.engine.x_pvp_m, x_cg)
    ff, mf = act.fins_force_moment_body(q, alpha, beta, fins, vehicle.fins, x_cg)
    fh = act.thruster_force_body(*thr, vehicle.thrusters.thrust_n)
    mh = act.thruster_moment_body(*thr, vehicle.thrusters.thrust_n, vehicle.thrusters.x_thr_m,
                                  x_cg)
    assert f == pytest.approx(tuple(np.add.reduce([fa, ft, ff, fh])), rel=1e-12)
    assert m == pytest.approx(tuple(np.add.reduce([ma, mt, mf, mh])), rel=1e-12)


def test_booster_roll_symmetry(vehicle):
    # Axisymmetry: rotating the crossflow by 90 deg about x_b (v_z -> v_y) rotates the aero
    # force the same way (F_z -> F_y) with no control input.
    f1, m1 = act.booster_forces_moments_body(vehicle, 0.4, 0.3, 20.0, 2e4, (500.0, 0.0, 60.0),
                                             8.0, 0.0)
    f2, m2 = act.booster_forces_moments_body(vehicle, 0.4, 0.3, 20.0, 2e4, (500.0, 60.0, 0.0),
                                             8.0, 0.0)
    assert f2 == pytest.approx((f1[0], f1[2], 0.0), abs=1e-6)
    assert m2 == pytest.approx((0.0, 0.0, -m1[1]), abs=1e-6)


def test_fast_booster_model_matches_readable(vehicle):
    fast = act.make_booster_model(vehicle)
    rng = random.Random(7)
    for _ in range(300):
        v = (rng.uniform(-900, 900), rng.uniform(-200, 200), rng.uniform(-200, 200))
        args = dict(cd=rng.uniform(0, 1.5), cl=rng.uniform(-1, 1), x_cp_m=rng.uniform(0, 25),
                    q_pa=rng.uniform(0, 5e4), x_cg_m=rng.uniform(4, 12),
                    thrust_n=rng.uniform(0, 2.5e6))
        tvc = (rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4))
        fins = tuple(rng.uniform(-1, 1) for _ in range(4))
        thr = (rng.uniform(-2, 2), rng.uniform(-2, 2))
        f, m = act.booster_forces_moments_body(vehicle, args["cd"], args["cl"], args["x_cp_m"],
                                               args["q_pa"], v, args["x_cg_m"],
                                               args["thrust_n"], tvc, fins, thr)
        got = fast(args["cd"], args["cl"], args["x_cp_m"], args["q_pa"], *v, args["x_cg_m"],
                   args["thrust_n"], *tvc, *fins, *thr)
        scale = max(1.0, max(abs(x) for x in f + m))
        assert got == pytest.approx(f + m, abs=1e-10 * scale)


def test_effectiveness_matches_the_analysis_module():
    # The scalar helpers and rlvstab.analysis.effectiveness share signatures and values.
    eff = pytest.importorskip("rlvstab.analysis.effectiveness")
    assert act.mu_c(8.3, 0.3, 2e6, 5e6) == pytest.approx(float(eff.mu_c(8.3, 0.3, 2e6, 5e6)))
    assert act.mu_t(11.0, 4.5, 400.0, 8e4) == pytest.approx(
        float(eff.mu_t(11.0, 4.5, 400.0, 8e4)))
    assert act.mu_f(11.0, 8.0, 2e4, 0.54, 6.0, -0.05, 5e6) == pytest.approx(
        float(eff.mu_f(11.0, 8.0, 2e4, 0.54, 6.0, -0.05, 5e6)))
