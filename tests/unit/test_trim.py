"""Trim under wind, Eqs. (56)-(57), key points and corner cases (Sec. V.B)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from rlvstab.analysis import effectiveness as eff
from rlvstab.analysis import trim
from rlvstab.errors import ConfigError

D = math.radians
V = 200.0
A0 = D(10.0)
S_REF = math.pi * 1.5 ** 2
BASE = dict(t_s=335.0, q_pa=20e3, mach=0.6, alpha0_rad=A0, airspeed_mps=V, thrust_n=0.0,
            x_cg_m=10.0, x_cp_m=12.0, x_pvp_m=0.3, x_fin_m=20.0, s_ref_m2=S_REF,
            s_fin_m2=0.5, c_fin_max=6.0)
F = 2 * 0.5 * 10.0 * 6.0          # fin coefficient, m^3
#: The authorities of the constructed case (the paper's 30 deg of fin, 15 deg of TVC).
AUTH = dict(fin_max_rad=D(30.0), tvc_max_rad=D(15.0))


def fin_moment(beta, alpha):
    return F * np.sin(beta - alpha) * np.cos(beta)


def beta_target(v):
    """Constructed fin-only trim: 20 deg at no wind, 30 deg at v = 12 m/s (linear in v)."""
    return D(20.0) + D(10.0) / 12.0 * np.asarray(v, float)


def wind_of_alpha(alpha):
    """Inverse of Eq. (57)."""
    return V * math.cos(A0) * (math.tan(A0) - np.tan(alpha))


def c_n_constructed(alpha_eff, mach):
    """C_N making beta_target the exact fin-only trim (valid for 0 < alpha < 90 deg)."""
    a = np.asarray(alpha_eff, float)
    return fin_moment(beta_target(wind_of_alpha(a)), a) / (S_REF * 2.0)


def split_thrust():
    """Thrust such that +10 deg of TVC leaves exactly 18 deg of fin at no wind."""
    tt = (fin_moment(D(20), A0) - fin_moment(D(18), A0)) / math.sin(D(10))
    return tt * BASE["q_pa"] / (BASE["x_cg_m"] - BASE["x_pvp_m"])


def cond(**kw):
    return trim.FlightCondition(**{**BASE, **kw})


def test_eq57_keeps_quadrant_and_matches_tangent_form():
    for a0 in (D(5.0), D(172.0), D(-170.0)):
        for vw in (-15.0, 0.0, 30.0):
            a = float(trim.perturbed_alpha(a0, 250.0, vw))
            assert math.tan(a) == pytest.approx(math.tan(a0) - vw / (250.0 * math.cos(a0)),
                                                rel=1e-12, abs=1e-12)
            assert math.cos(a) * math.cos(a0) > 0        # same side: nose- or base-first


def test_residual_is_eq56_as_printed():
    c = cond(thrust_n=150e3, alpha0_rad=D(170.0), mu_alpha_scale=1.1, mu_f_scale=0.9)
    cn = lambda a, m: 1.5 * np.sin(a) + 0.1 * m                         # noqa: E731
    fin, tvc, vw = D(12.0), D(-4.0), 7.0
    alpha = math.atan2(V * math.sin(D(170.0)) - vw, V * math.cos(D(170.0)))
    cn_signed = math.copysign(1.5 * math.sin(abs(alpha)) + 0.06, alpha)
    lhs = 1.1 * S_REF * (12.0 - 10.0) * cn_signed
    rhs = (150e3 / 20e3 * (10.0 - 0.3) * math.sin(tvc)
           + 0.9 * 2 * 0.5 * (20.0 - 10.0) * 6.0 * math.sin(fin - alpha) * math.cos(fin))
    assert float(trim.trim_residual(c, cn, fin, tvc, vw)) == pytest.approx(lhs - rhs,
                                                                          rel=1e-13)


def test_every_curve_point_satisfies_eq56():
    c = cond(thrust_n=split_thrust(), alpha0_rad=D(171.0))
    cn = lambda a, m: 2.0 * np.sin(2 * a) + 0.8 * np.sin(a) ** 2       # noqa: E731
    winds = np.arange(-15.0, 46.0, 5.0)
    cur = trim.trim_curves(c, cn, winds)
    n_pts = 0
    for i, w in enumerate(winds):
        f, t = cur.curve(i)
        assert np.all(np.abs(f) <= D(40) + 1e-12) and np.all(np.abs(t) <= D(15) + 1e-12)
        res = trim.trim_residual(c, cn, f, t, w)
        scale = trim._terms_scale(c, cn, f, t, w)
        assert np.all(np.abs(res) <= 1e-9 * scale)
        n_pts += f.size
    assert n_pts > 100


def test_fin_only_closed_form_zero_thrust_and_small_angle_linear_limit():
    # T = 0: only fins trim; with C_N = K alpha and alpha0 = 0:
    #   F sin(beta - a) cos(beta) = K a  ->  beta = (a + asin(2 K a / F + sin a)) / 2
    k = 3.0
    cn = lambda a, m: k * np.asarray(a) / (S_REF * 2.0)                 # noqa: E731
    c = cond(alpha0_rad=0.0)
    for vw in (-10.0, -2.0, 3.0, 15.0):
        a = math.atan(-vw / V)
        exact = 0.5 * (a + math.asin(2 * k * a / F + math.sin(a)))
        cur = trim.trim_curves(c, cn, [vw])
        assert np.all(np.isnan(cur.tvc_of_fin_rad))            # TVC has no authority at T=0
        f, t = cur.curve(0)                     # one point beta = exact at zero TVC: no TVC
        assert f.size == 1 and np.allclose(f, exact, atol=1e-12) and t.tolist() == [0.0]
        # small angles: F (beta - a) = K a -> beta = a (1 + K/F) (linear system)
        if abs(vw) <= 3.0:
            assert exact == pytest.approx(a * (1 + k / F), rel=2e-3)


def test_key_points_on_constructed_case():
    c = cond(thrust_n=split_thrust())
    kp = trim.key_points(c, c_n_constructed, wind_search_max_mps=30.0, **AUTH)
    assert math.degrees(kp.fin_only_no_wind_rad) == pytest.approx(20.0, abs=1e-9)
    assert math.degrees(kp.split_tvc_rad) == pytest.approx(10.0)
    assert math.degrees(kp.split_fin_rad) == pytest.approx(18.0, abs=1e-9)
    # (3) fins alone reach 30 deg at exactly 12 m/s (positive side); negative side capped
    assert kp.max_wind_fins_only_pos_mps == pytest.approx(12.0, abs=1e-6)
    assert kp.max_wind_fins_only_neg_mps == pytest.approx(30.0)
    assert kp.max_wind_fins_only_mps == pytest.approx(12.0, abs=1e-6)
    assert any("search limit" in n for n in kp.notes)
    assert kp.limited["max_wind_fins_only_neg_mps"] and not kp.limited["max_wind_fins_only_mps"]
    d = kp.to_dict()       # a search limit is a bound, written as null with the flag
    assert d["max_wind_fins_only_neg_mps"] is None and d["limited"]["max_wind_fins_only_neg_mps"]
    tt = c.tvc_coefficient_m3

    def alpha(v):
        return float(trim.perturbed_alpha(A0, V, v))

    # (4) fins at 18 deg, TVC at its 15-deg authority: independent root of Eq. (56)
    g4 = lambda v: (fin_moment(beta_target(v), alpha(v)) - fin_moment(D(18), alpha(v))  # noqa
                    - tt * math.sin(D(15)))
    v4 = brentq(g4, 0.0, 30.0, xtol=1e-12)
    assert kp.max_wind_fixed_fin_tvc_pos_mps == pytest.approx(v4, abs=1e-6)
    g4n = lambda v: (fin_moment(beta_target(v), alpha(v)) - fin_moment(D(18), alpha(v))  # noqa
                     + tt * math.sin(D(15)))
    v4n = brentq(g4n, -30.0, 0.0, xtol=1e-12)
    assert kp.max_wind_fixed_fin_tvc_neg_mps == pytest.approx(-v4n, abs=1e-6)
    assert kp.max_wind_fixed_fin_tvc_mps == pytest.approx(min(v4, -v4n), abs=1e-6)
    # (5) fins 30 deg + TVC 15 deg
    g5 = lambda v: (fin_moment(beta_target(v), alpha(v)) - fin_moment(D(30), alpha(v))  # noqa
                    - tt * math.sin(D(15)))
    v5 = brentq(g5, 12.0, 30.0, xtol=1e-12)
    assert kp.max_wind_both_pos_mps == pytest.approx(v5, abs=1e-6)
    assert v4 < 12.0 < v5
    # the boundary is a trim point of Eq. (56) (fins 30 deg, TVC 15 deg)
    assert abs(float(trim.trim_residual(c, c_n_constructed, D(30), D(15), v5))) < 1e-6
    d = kp.to_dict()
    assert d["split_fin_deg"] == pytest.approx(18.0) and d["max_wind_both_mps"] is not None


def test_not_trimmable_is_a_result():
    c = cond(thrust_n=0.0, s_fin_m2=0.01)             # tiny fins cannot hold 20 deg of trim
    kp = trim.key_points(c, c_n_constructed, wind_search_max_mps=30.0, **AUTH)
    assert math.isnan(kp.fin_only_no_wind_rad) and math.isnan(kp.max_wind_fins_only_mps)
    assert math.isnan(kp.split_fin_rad) and math.isnan(kp.max_wind_fixed_fin_tvc_mps)
    d = kp.to_dict()
    assert d["fin_only_no_wind_deg"] is None and d["max_wind_both_mps"] is None


def test_corner_scaling_acts_exactly_as_eqs_17_and_32():
    j_n = 4.0e5
    c0 = cond(thrust_n=split_thrust(), alpha0_rad=D(172.0))
    cn = lambda a, m: 2.0 * np.sin(2 * a) + 0.8 * np.sin(a) ** 2       # noqa: E731
    cn_alpha = lambda a: 4.0 * np.cos(2 * a) + 1.6 * np.sin(a) * np.cos(a)  # noqa: E731
    q = c0.q_pa
    for ka, kf in [(0.7, 1.3), (1.3, 1.0), (1.0, 0.7)]:
        c = c0.scaled(ka, kf)
        a = D(172.0)
        h = 1e-6
        dm_da = (trim.aero_term(c, cn, a + h) - trim.aero_term(c, cn, a - h)) / (2 * h)
        mu_a = eff.mu_alpha(c0.x_cp_m, c0.x_cg_m, c0.s_ref_m2, cn_alpha(a), q, j_n)
        assert dm_da * q / j_n == pytest.approx(ka * mu_a, rel=1e-7)
        df_db = (trim.fin_term(c, h, a) - trim.fin_term(c, -h, a)) / (2 * h)
        mu_fin = eff.mu_f(c0.x_fin_m, c0.x_cg_m, q, c0.s_fin_m2, c0.c_fin_max,
                          eff.fin_angle_of_attack_pitch(0.0, a), j_n)
        assert df_db * q / j_n == pytest.approx(kf * mu_fin, rel=1e-7)
        # identical to scaling S_ref and S_fin in the definitions
        same = dataclasses.replace(c0, s_ref_m2=ka * c0.s_ref_m2, s_fin_m2=kf * c0.s_fin_m2)
        fins, tvcs = np.linspace(-0.6, 0.6, 7), np.linspace(-0.2, 0.2, 5)
        np.testing.assert_allclose(
            trim.trim_residual(c, cn, fins[:, None], tvcs[None, :], 12.0),
            trim.trim_residual(same, cn, fins[:, None], tvcs[None, :], 12.0),
            rtol=1e-13, atol=1e-13)


def test_corner_grid_and_named_cases():
    c = cond(thrust_n=split_thrust())
    cc = trim.corner_cases(c, c_n_constructed, wind_mps=[-5.0, 0.0, 5.0],
                           wind_search_max_mps=30.0, **AUTH)
    assert [(x.mu_alpha_scale, x.mu_f_scale) for x in cc] == [
        (a, f) for a in (0.7, 1.0, 1.3) for f in (0.7, 1.0, 1.3)]
    labels = {(x.mu_alpha_scale, x.mu_f_scale): x.label for x in cc}
    assert "16a" in labels[(1.0, 0.7)] and "16b" in labels[(1.3, 1.0)]
    nominal = next(x for x in cc if x.mu_alpha_scale == 1.0 and x.mu_f_scale == 1.0)
    weaker_fins = next(x for x in cc if x.label.startswith("Fig. 16a"))
    assert nominal.key_points.fin_only_no_wind_rad == pytest.approx(D(20.0))
    # weaker fins need a larger fin-only deflection and tolerate less wind with fins alone
    assert weaker_fins.key_points.fin_only_no_wind_rad > D(20.0)
    assert (weaker_fins.key_points.max_wind_fins_only_pos_mps
            < nominal.key_points.max_wind_fins_only_pos_mps)


def test_analysis_json_shape():
    c = cond(thrust_n=split_thrust())
    res = trim.analyse_trim(c, c_n_constructed, wind_mps=np.arange(-15.0, 31.0, 5.0),
                            corners=True, fin_range_rad=D(40.0), **AUTH)
    d = res.to_dict()
    assert set(d) == {"t_s", "condition", "key_points", "corners", "curves"}
    assert d["condition"]["configuration"] == "first_stage"
    assert d["condition"]["alpha0_deg"] == pytest.approx(10.0)
    assert len(d["corners"]) == 9 and len(d["curves"]) == 10
    for k in ("fin_only_no_wind_deg", "split_tvc_deg", "split_fin_deg",
              "max_wind_fins_only_mps", "max_wind_fixed_fin_tvc_mps", "max_wind_both_mps"):
        assert k in d["key_points"]
    import json
    json.dumps(d)


@pytest.mark.parametrize("kw, flag", [
    (dict(wind_mps=[]), "--wind"), (dict(wind_mps=[5.0, 0.0]), "--wind"),
    (dict(fin_max_rad=D(95.0)), "--fin-max"), (dict(split_tvc_rad=D(20.0)), "--split-tvc"),
    (dict(tvc_max_rad=0.0), "--tvc-max")])
def test_bad_inputs(kw, flag):
    c = cond(thrust_n=split_thrust())
    with pytest.raises(ConfigError) as exc:
        trim.analyse_trim(c, c_n_constructed, **{"wind_mps": [0.0], **AUTH, **kw})
    assert flag in str(exc.value)


def test_zero_dynamic_pressure_is_config_error():
    with pytest.raises(ConfigError, match="Q > 0"):
        cond(q_pa=0.0)


def test_mirror_symmetry_of_the_pitch_plane():
    """alpha0 -> -alpha0, v_w -> -v_w maps trims (beta_fin, beta_TVC) -> (-beta_fin, -beta_TVC)."""
    cn = lambda a, m: 2.0 * np.sin(2 * a) + 0.8 * np.sin(a) ** 2       # noqa: E731
    c = cond(thrust_n=split_thrust(), alpha0_rad=D(169.0))
    m = dataclasses.replace(c, alpha0_rad=-D(169.0))
    a, b = trim.key_points(c, cn, **AUTH), trim.key_points(m, cn, **AUTH)
    assert b.fin_only_no_wind_rad == pytest.approx(-a.fin_only_no_wind_rad, abs=1e-12)
    assert b.split_tvc_rad == pytest.approx(-a.split_tvc_rad)
    assert b.max_wind_both_pos_mps == pytest.approx(a.max_wind_both_neg_mps, abs=1e-6)
    assert b.max_wind_fins_only_neg_mps == pytest.approx(a.max_wind_fins_only_pos_mps, abs=1e-6)
    fins = np.linspace(-0.5, 0.5, 11)
    np.testing.assert_allclose(trim.tvc_for_fin(m, cn, -fins, -7.0),
                               -trim.tvc_for_fin(c, cn, fins, 7.0), atol=1e-12)


def test_q_alpha_sweep_and_default_times():
    t = np.linspace(0.0, 400.0, 401)
    q = 30e3 * np.exp(-((t - 60) / 20) ** 2) + 40e3 * np.exp(-((t - 330) / 25) ** 2)
    alpha = np.where(t < 200, D(2.0), D(170.0))
    v = np.full_like(t, 300.0)
    sw = trim.q_alpha_wind_sweep(t, q, alpha, v, [-10.0, 0.0, 20.0], split_time_s=200.0)
    i0 = 1
    assert sw.launch_peak_t_s[i0] == pytest.approx(60.0)
    assert sw.recovery_peak_pa_rad[i0] == pytest.approx(40e3 * D(10.0), rel=1e-9)
    # Eq. (57) at the launch peak: alpha = atan2(300 sin 2 deg - 20, 300 cos 2 deg)
    a20 = abs(math.atan2(300 * math.sin(D(2)) - 20.0, 300 * math.cos(D(2))))
    assert sw.launch_peak_pa_rad[2] == pytest.approx(30e3 * a20, rel=1e-9)
    thrust = np.where((t > 290) & (t < 390), 1e5, 0.0)
    d = trim.default_trim_times(t, sw.q_alpha_pa_rad[i0], thrust, {"separation": 112.0})
    assert d["reignition_s"] == pytest.approx(291.0)
    assert d["max_recovery_q_alpha_s"] == pytest.approx(330.0)
    # the recovery phase starting with the engine off is not the re-ignition: first thrust
    d2 = trim.default_trim_times(t, sw.q_alpha_pa_rad[i0], thrust, {"recovery_start": 288.0})
    assert d2["reignition_s"] == 291.0


def test_condition_at_interpolates_and_rejects_bad_times():
    from types import SimpleNamespace
    veh = SimpleNamespace(fins=SimpleNamespace(area_m2=0.54, c_fin_max=6.0, x_fin_m=11.0),
                          thrusters=SimpleNamespace(thrust_n=400.0, x_thr_m=11.0),
                          engine=SimpleNamespace(x_pvp_m=0.3),
                          aero=SimpleNamespace(s_ref_m2=S_REF))
    t = np.array([0.0, 10.0, 20.0, 30.0])
    cols = {"t_s": t, "q_pa": np.array([0.0, 0.0, 1e4, 2e4]), "mach": np.full(4, 0.8),
            "alpha_rad": np.array([0.0, 0.0, D(179.0), D(-179.0)]),
            "speed_air_mps": np.full(4, 250.0), "thrust_n": np.full(4, 1e4),
            "x_cg_m": np.full(4, 4.5), "x_cp_m": np.full(4, 1.0),
            "configuration": np.ones(4)}
    c = trim.condition_at(cols, 25.0, veh)
    assert c.q_pa == pytest.approx(1.5e4) and c.configuration == "first_stage"
    assert abs(c.alpha0_rad) == pytest.approx(math.pi, abs=1e-9)     # no jump through 0
    with pytest.raises(ConfigError, match="outside the trajectory"):
        trim.condition_at(cols, 31.0, veh)
    with pytest.raises(ConfigError, match="nearest time in the atmosphere is 20.0 s"):
        trim.condition_at(cols, 5.0, veh)


def test_max_recovery_q_alpha_ignores_a_one_sample_spike_and_transients():
    """A design point is a flight condition, not a glitch: a one-sample spike three times the
    real peak, the seconds after re-ignition and after a mode switch, and a saturated stretch
    do not make the maximum recovery Q-alpha; the real (persistent) maximum does."""
    t = np.round(np.arange(280.0, 390.0, 0.1), 6)
    qa = 40e3 * D(5.0) * np.exp(-((t - 335.0) / 20.0) ** 2)
    thrust = np.where(t >= 288.0, 2e5, 0.0)
    spike = qa.copy()
    spike[np.flatnonzero(np.isclose(t, 360.0))] = 3 * qa.max()      # one sample
    ev = {"recovery_start": 285.0}
    assert trim.default_trim_times(t, spike, thrust, ev)["max_recovery_q_alpha_s"] \
        == pytest.approx(335.0)
    # a burst right after re-ignition (within the settling seconds) is a transient
    burst = qa + np.where((t >= 288.0) & (t < 291.0), 5 * qa.max(), 0.0)
    d = trim.default_trim_times(t, burst, thrust, ev)
    assert d["reignition_s"] == pytest.approx(288.0)
    assert d["max_recovery_q_alpha_s"] == pytest.approx(335.0)
    # ... and so is one after an allocation-mode switch at 350 s, and a saturated stretch
    mode = np.where(t < 350.0, 4, 5)
    late = qa + np.where((t >= 350.0) & (t < 353.0), 5 * qa.max(), 0.0)
    assert trim.default_trim_times(t, late, thrust, ev, mode=mode)[
        "max_recovery_q_alpha_s"] == pytest.approx(335.0)
    sat = (t >= 370.0) & (t < 374.0)
    wild = qa + np.where(sat, 5 * qa.max(), 0.0)
    assert trim.default_trim_times(t, wild, thrust, ev, transient=sat)[
        "max_recovery_q_alpha_s"] == pytest.approx(335.0)
    # without those masks the same bursts would have won: the masks are what matter
    assert trim.default_trim_times(t, wild, thrust, ev)["max_recovery_q_alpha_s"] > 369.0


def _random_conditions(n=12, seed=7):
    """Base-first, nose-first and broadside conditions of the reference stage's size."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield trim.FlightCondition(
            t_s=0.0, q_pa=rng.uniform(2e3, 60e3), mach=0.6,
            alpha0_rad=D(rng.choice([-1, 1]) * rng.uniform(150.0, 180.0)),
            airspeed_mps=rng.uniform(80.0, 600.0), thrust_n=rng.uniform(1e4, 8e5),
            x_cg_m=4.5, x_cp_m=rng.uniform(-0.5, 3.0), x_pvp_m=0.3, x_fin_m=11.0,
            s_ref_m2=S_REF, s_fin_m2=0.54, c_fin_max=6.0)


def test_both_at_full_authority_is_never_below_fins_alone_or_fixed_fins_plus_tvc():
    """(5) >= (4) and (5) >= (3): with one fin and one TVC limit for every key point, the
    fins held at (2) plus TVC, and the fins alone, are special cases of both free."""
    cn = lambda a, m: 2.0 * np.sin(2 * a) + 0.8 * np.sin(a) ** 2       # noqa: E731
    n = 0
    for c in _random_conditions():
        for ka, kf in ((1.0, 1.0), (1.0, 0.7), (1.3, 1.0)):
            kp = trim.key_points(c.scaled(ka, kf), cn, fin_max_rad=D(35.0),
                                 tvc_max_rad=D(15.0), wind_search_max_mps=60.0)
            for side in ("", "_pos", "_neg"):
                both = getattr(kp, f"max_wind_both{side}_mps")
                for other in ("fins_only", "fixed_fin_tvc"):
                    v = getattr(kp, f"max_wind_{other}{side}_mps")
                    if math.isfinite(v):
                        assert both >= v - 1e-6, (c, ka, kf, other, side)
                        n += 1
            if math.isfinite(kp.split_fin_rad):       # (2) lies inside the fin authority
                assert abs(kp.split_fin_rad) <= D(35.0) + 1e-12
    assert n > 50


def test_engine_off_credits_no_tvc():
    c = cond(thrust_n=0.0)
    kp = trim.key_points(c, c_n_constructed, wind_search_max_mps=30.0, **AUTH)
    assert not kp.tvc_available
    assert math.isnan(kp.split_fin_rad) and math.isnan(kp.max_wind_both_mps)
    assert math.degrees(kp.fin_only_no_wind_rad) == pytest.approx(20.0, abs=1e-9)
    d = kp.to_dict()
    assert set(d["not_applicable"]) == set(trim.TVC_KEYS)
    assert trim.key_point_text(d, "max_wind_both_mps") == "n/a (engine off)"
    assert any("engine off" in n for n in kp.notes)


def test_curves_are_broken_where_they_leave_the_box_not_drawn_along_the_edge():
    """Every written point is a solution inside the ranges; where the locus leaves the TVC
    range and comes back, a NaN separates the pieces (no segment along the saturated edge)."""
    # C_N = 0 at alpha0 = 120 deg: the fin term F (sin(2 beta - alpha) - sin alpha) / 2 peaks
    # at beta = 15 deg (1.866 F/2) above the TVC authority (1.75 F/2), which still holds it
    # at beta = +-35 deg (1.632 and 0.69 F/2): the locus leaves the box near 15 deg and
    # comes back, two pieces that must not be joined along beta_TVC = -15 deg
    cn = lambda a, m: 0.0 * np.asarray(a)                                # noqa: E731
    t_n = 0.5 * F * 1.75 / math.sin(D(15.0)) * BASE["q_pa"] / (BASE["x_cg_m"] - BASE["x_pvp_m"])
    c = cond(thrust_n=t_n, alpha0_rad=D(120.0))
    cur = trim.trim_curves(c, cn, [0.0, 2.0], fin_max_rad=D(35.0), tvc_max_rad=D(15.0))
    for i in range(2):
        f, t = cur.curve(i)
        ok = np.isfinite(f)
        assert np.all(np.abs(t[ok]) <= D(15.0) + 1e-12)
        res = trim.trim_residual(c, cn, f[ok], t[ok], cur.wind_mps[i])
        assert np.all(np.abs(res) <= 1e-9 * trim._terms_scale(c, cn, f[ok], t[ok],
                                                              cur.wind_mps[i]) + 1e-12)
        # between consecutive finite points no fin value of the grid lacks a solution
        fin_grid_out = cur.fin_grid_rad[np.isnan(cur.tvc_of_fin_rad[i])]
        for a, b in zip(f[:-1], f[1:]):
            if np.isfinite(a) and np.isfinite(b):
                assert not np.any((fin_grid_out > a) & (fin_grid_out < b))
    # the locus does cross the box edge here: somewhere a break is needed and made
    f, _ = cur.curve(0)
    assert np.isnan(f).any()


def test_transient_samples_are_manoeuvres_and_saturation_with_the_vehicle_limits():
    """A trim is quasi-steady: body rates above the data file's limit or a deflection at
    the vehicle file's limit mark the sample as a transient (one source for each limit)."""
    from types import SimpleNamespace

    from rlvstab.analysis.trim_study import design_point_settings, transient_samples

    s = design_point_settings()
    assert s.settle_s > 0 and s.smooth_s > 0 and 0 < s.rate_max_radps < D(30.0)
    veh = SimpleNamespace(fins=SimpleNamespace(max_deflection_rad=D(35.0)),
                          engine=SimpleNamespace(tvc_max_rad=D(15.0)))
    n = 8
    cols = {"q_radps": np.zeros(n), "r_radps": np.zeros(n),
            "beta_fin_1_rad": np.zeros(n), "beta_fin_2_rad": np.zeros(n),
            "beta_tvc_y_rad": np.zeros(n)}
    cols["q_radps"][1] = 2.0 * s.rate_max_radps        # a pitch manoeuvre
    cols["r_radps"][2] = -2.0 * s.rate_max_radps       # a yaw manoeuvre
    cols["beta_fin_1_rad"][4] = D(35.0)                # fin at the vehicle's limit
    cols["beta_tvc_y_rad"][6] = -D(15.0)               # TVC at the gimbal limit
    cols["beta_fin_2_rad"][7] = D(34.0)                # near, not at, the limit
    assert transient_samples(cols, veh, s).tolist() == [False, True, True, False, True,
                                                        False, True, False]
    # without the vehicle only the manoeuvres count (no limit to compare with)
    assert transient_samples(cols, None, s).tolist() == [False, True, True] + [False] * 5


def test_wind_sweep_peaks_leave_out_transients():
    """Fig. 14 peaks: a transient (excluded) sample cannot be the recovery peak; the
    histories keep it."""
    t = np.linspace(0.0, 400.0, 401)
    q = 40e3 * np.exp(-((t - 330) / 25) ** 2)
    q[350] = 200e3                                           # a burst at 350 s
    alpha = np.where(t < 200, D(2.0), D(170.0))
    v = np.full_like(t, 300.0)
    raw = trim.q_alpha_wind_sweep(t, q, alpha, v, [0.0], split_time_s=200.0)
    assert raw.recovery_peak_t_s[0] == pytest.approx(350.0)
    ex = trim.q_alpha_wind_sweep(t, q, alpha, v, [0.0], split_time_s=200.0,
                                 exclude=np.isclose(t, 350.0))
    assert ex.recovery_peak_t_s[0] == pytest.approx(330.0)
    assert ex.q_alpha_pa_rad[0, 350] == raw.q_alpha_pa_rad[0, 350]


def test_tolerated_wind_scales_with_the_airspeed_and_the_file_sets_the_search():
    """Eq. (57): a normal wind v_w changes tan(alpha) by v_w / (|v_air| cos alpha0), so at
    a given Q the wind a trim tolerates is proportional to the airspeed (5x the airspeed:
    5x the wind).  A supersonic design point therefore needs a wider search than the
    paper's subsonic one: at 100 m/s it is a limit, at the data file's range a result."""
    from rlvstab.analysis.trim_study import key_point_settings

    cn = lambda a, m: 2.0 * np.asarray(a) / (S_REF * 2.0)                # noqa: E731
    slow = trim.key_points(cond(airspeed_mps=V), cn, wind_search_max_mps=400.0, **AUTH)
    fast = trim.key_points(cond(airspeed_mps=5 * V), cn, wind_search_max_mps=400.0, **AUTH)
    assert 0.0 < slow.max_wind_fins_only_mps < 80.0
    assert fast.max_wind_fins_only_mps == pytest.approx(5 * slow.max_wind_fins_only_mps,
                                                        rel=1e-6)
    assert trim.key_points(cond(airspeed_mps=5 * V), cn, wind_search_max_mps=100.0,
                           **AUTH).limited["max_wind_fins_only_mps"]
    s = key_point_settings()
    assert s.wind_search_max_mps > 100.0 and 0.0 < s.wind_step_mps < 1.0
    an = trim.analyse_trim(cond(airspeed_mps=5 * V), cn, [0.0], **AUTH,
                           wind_search_max_mps=s.wind_search_max_mps,
                           wind_step_mps=s.wind_step_mps)
    assert an.key_points.wind_search_max_mps == s.wind_search_max_mps
