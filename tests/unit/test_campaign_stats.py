"""Campaign statistics against known distributions and published interval values."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from rlvstab.campaign import stats as st


def test_ellipse_of_a_diagonal_covariance_is_exact():
    e = st.covariance_ellipse([[0.04 ** 2, 0.0], [0.0, 0.02 ** 2]], 3.0)
    assert e["semi_major"] == pytest.approx(0.12)
    assert e["semi_minor"] == pytest.approx(0.06)
    assert e["angle_rad"] == pytest.approx(0.0, abs=1e-12)
    # the major axis along y gives +-90 deg, reported as +pi/2
    assert st.covariance_ellipse(np.diag([1.0, 4.0]))["angle_rad"] == pytest.approx(math.pi / 2)


def test_three_sigma_ellipse_of_a_sampled_gaussian():
    """Known covariance: eigenvalues 9 and 1, major axis at 30 deg."""
    a = math.radians(30.0)
    r = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    cov = r @ np.diag([9.0, 1.0]) @ r.T
    xy = np.random.default_rng(42).multivariate_normal([1.0, -2.0], cov, size=20000)
    d = st.dispersion_2d(xy, 3.0)
    assert d["ellipse"]["semi_major"] == pytest.approx(9.0, rel=0.03)
    assert d["ellipse"]["semi_minor"] == pytest.approx(3.0, rel=0.03)
    assert math.degrees(d["ellipse"]["angle_rad"]) == pytest.approx(30.0, abs=1.5)
    assert d["mean"] == pytest.approx([1.0, -2.0], abs=0.05)
    # a 2-D Gaussian has 1 - exp(-9/2) = 98.9 % of its samples inside the 3-sigma ellipse
    w = np.linalg.solve(np.asarray(d["covariance"]), (xy - d["mean"]).T)
    inside = np.mean(np.einsum("ij,ji->i", xy - d["mean"], w) <= 9.0)
    assert inside == pytest.approx(1.0 - math.exp(-4.5), abs=0.003)


def test_wilson_and_clopper_pearson_published_values():
    # 0 successes in 10: Wilson upper z^2/(n+z^2) = 0.2775, exact upper 1-0.025^(1/10) = 0.3085
    lo, hi = st.binomial_ci(0, 10, 0.95, "wilson")
    assert lo == pytest.approx(0.0, abs=1e-12) and hi == pytest.approx(0.27753, abs=1e-4)
    lo, hi = st.binomial_ci(0, 10, 0.95, "exact")
    assert hi == pytest.approx(1.0 - 0.025 ** 0.1, abs=1e-6)
    # Wilson score interval closed form for 90/100
    z, n, p = 1.959963984540054, 100, 0.9
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    assert st.binomial_ci(90, 100) == pytest.approx((c - h, c + h), abs=1e-9)
    assert st.binomial_ci(0, 0) == (None, None)
    from scipy.stats import binomtest
    for k, n in ((0, 10), (7, 13), (981, 1000), (1000, 1000)):
        ref = binomtest(k, n).proportion_ci(confidence_level=0.9, method="wilson")
        assert st.binomial_ci(k, n, 0.9) == pytest.approx((ref.low, ref.high), abs=1e-9)


def test_fraction_above_threshold_of_a_rayleigh_speed():
    """Speed of two independent N(0, 1) components is Rayleigh: P(s > t) = exp(-t^2/2)."""
    rng = np.random.default_rng(1)
    vz, vxy = rng.standard_normal(40000), rng.standard_normal(40000)
    s = st.touchdown_speed(vz, vxy)
    assert st.fraction_above(s, 2.0) == pytest.approx(math.exp(-2.0), abs=0.006)
    assert st.fraction_above([1.0, 3.5, 3.5000001, float("nan")], 3.5) == pytest.approx(1 / 3)
    assert st.fraction_above([], 3.5) is None


def test_distribution_stats():
    d = st.distribution_stats([1.0, 2.0, 3.0, 4.0, None, float("nan")])
    assert d["n"] == 4 and d["mean"] == 2.5
    assert d["sigma"] == pytest.approx(math.sqrt(5.0 / 3.0))  # ddof = 1
    assert (d["min"], d["p50"], d["max"]) == (1.0, 2.5, 4.0)
    u = st.distribution_stats(np.random.default_rng(0).uniform(0.0, 1.0, 50000))
    assert u["p5"] == pytest.approx(0.05, abs=0.005) and u["p95"] == pytest.approx(0.95, abs=0.005)
    assert u["sigma"] == pytest.approx(1 / math.sqrt(12), rel=0.01)
    assert st.distribution_stats([])["mean"] is None


def _records(n=3000, seed=5):
    rng = np.random.default_rng(seed)
    recs = []
    for k in range(n):
        x, y = 0.04 * rng.standard_normal(), 0.02 * rng.standard_normal()
        vz, vxy = -abs(1.0 + rng.standard_normal()), abs(rng.standard_normal())
        err = "SimulationError: boom" if k % 100 == 7 else None
        recs.append({
            "run": k, "landed": err is None and math.hypot(vz, vxy) < 2.0, "error": err,
            "touchdown": None if err else {"r_xy_m": [x, y], "v_z_mps": vz, "v_xy_mps": vxy},
            "indicators": None if err else {
                "launch": {"max_q_kpa": 53.0 + rng.standard_normal(), "propellant_burnt_pct": 90.3},
                "recovery": {"max_q_kpa": 100.0 + 2.0 * rng.standard_normal(),
                             "max_heat_flux_kw_m2": 300.0, "propellant_burnt_pct": 60.0},
                "landed": True, "mission": "drl"}})
    return recs


def test_summary_of_a_known_campaign_and_order_independence():
    recs = _records()
    s = st.summarize_runs(recs, threshold_speed_mps=2.0)
    assert s["runs"] == 3000 and s["failed"] == 30 and s["touchdown_runs"] == 2970
    assert s["landed"] == sum(r["landed"] for r in recs)
    assert s["landed_fraction"] == pytest.approx(s["landed"] / 3000)
    ci = s["landed_fraction_ci"]
    assert ci["low"] < s["landed_fraction"] < ci["high"]
    # 3 sqrt(lambda_max) of diag(0.04^2, 0.02^2): 0.12 m
    assert s["touchdown_rxy_3sigma_m"] == pytest.approx(0.12, rel=0.05)
    ellipse = s["touchdown_position"]["ellipse_3sigma"]
    assert ellipse["semi_minor_m"] == pytest.approx(0.06, rel=0.05)
    speeds = [math.hypot(r["touchdown"]["v_z_mps"], r["touchdown"]["v_xy_mps"])
              for r in recs if r["touchdown"]]
    assert s["touchdown_speed_above_threshold_fraction"] == pytest.approx(
        sum(v > 2.0 for v in speeds) / len(speeds))
    assert s["touchdown_speed_above_3p5_fraction"] == pytest.approx(
        sum(v > 3.5 for v in speeds) / len(speeds))
    assert s["max_q_kpa"]["recovery"]["mean"] == pytest.approx(100.0, abs=0.15)
    assert s["max_q_kpa"]["recovery"]["sigma"] == pytest.approx(2.0, rel=0.05)
    assert s["max_q_kpa"]["launch"]["n"] == 2970
    ind = s["indicators"]
    assert s["propellant_burnt_pct"] == {"launch": ind["launch.propellant_burnt_pct"],
                                         "recovery": ind["recovery.propellant_burnt_pct"]}
    assert "landed" not in s["indicators"]  # booleans are not distributions
    assert s["errors"] == {"SimulationError: boom": 30}
    shuffled = list(recs)
    random.Random(3).shuffle(shuffled)
    assert st.summarize_runs(shuffled, threshold_speed_mps=2.0) == s


def test_mixed_model_versions_are_counted():
    recs = _records(n=10)
    assert st.summarize_runs(recs)["model_versions"] == 0
    for r in recs:
        r["model"] = {"vehicle": "abc", "mission": "v1" if r["run"] < 6 else "v2"}
    assert st.summarize_runs(recs)["model_versions"] == 2
