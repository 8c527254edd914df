"""Flight-quality indicators of the closed loop on hand-made histories."""

from __future__ import annotations

import math

import numpy as np

from rlvstab.missions.closed_loop_quality import flight_quality, limit_reversals


def test_limit_reversals_count_opposite_limits_within_the_window():
    t = np.arange(0.0, 5.0, 0.1)
    b = np.zeros_like(t)
    b[[5, 8]] = [1.0, -1.0]          # +lim -> -lim in 0.3 s: one
    b[[20, 35]] = [1.0, -1.0]        # 1.5 s apart: none
    b[[40, 41]] = [-1.0, -1.0]       # same side: none
    assert limit_reversals(t, b, 1.0, 1.0) == 1
    assert limit_reversals(t, 0.99 * b, 1.0, 1.0) == 0     # below 99.5 % of the limit


def _columns(n, off_deg, fin_rad):
    t = np.linspace(100.0, 400.0, n)
    cols = {"alpha_eff_rad": np.full(n, math.pi - math.radians(off_deg)),
            "q_pa": np.full(n, 5000.0), "speed_air_mps": np.full(n, 100.0),
            "v_vertical_mps": np.full(n, -50.0),
            "phase": np.where(t >= 300.0, 4, 2), "tilt_pad_rad": np.full(n, 0.01),
            "q_radps": np.zeros(n), "r_radps": np.zeros(n)}
    for name in ("beta_fin_1_rad", "beta_fin_2_rad", "beta_fin_3_rad", "beta_fin_4_rad",
                 "beta_tvc_y_rad", "beta_tvc_z_rad"):
        cols[name] = np.zeros(n)
    cols["beta_fin_1_rad"] = fin_rad
    return t, cols


def test_flight_quality_angles_and_time_at_limits():
    n = 3001
    fin = np.zeros(n)
    t, cols = _columns(n, 12.0, fin)
    fin[(t >= 350.0) & (t < 360.0)] = math.radians(35.0)    # 10 s of 97 s counted
    cols["alpha_eff_rad"][t < 112.0] = 0.0                    # nose first before separation
    q = flight_quality(cols, t, 112.0, math.radians(35.0), math.radians(15.0))
    assert math.isclose(q["off_base_first_q_deg"], 12.0, rel_tol=1e-9)
    assert math.isclose(q["off_base_first_airspeed_deg"], 12.0, rel_tol=1e-9)
    assert math.isclose(q["at_limit_pct"], 100.0 * 10.0 / 97.0, rel_tol=2e-3)
    assert q["limit_reversals"] == 0
    assert math.isclose(q["touchdown_tilt_deg"], math.degrees(0.01))


def test_allocation_margin_counts_the_primary_at_its_mode_authority():
    """Mode 5 (TVC primary, 3 deg in Table 3): a TVC held at 3 deg for 10 s of the 97 s
    counted is 10 s at its authority and not at the 15-deg gimbal limit; it saturates the
    channel only for the 4 s the secondary fins are at their 35 deg too.  In mode 4 (fins
    primary) the same 3 deg of TVC is neither."""
    from rlvstab.control.allocation import AllocationConfig, Mode
    n = 3001
    t, cols = _columns(n, 5.0, np.zeros(n))
    cols["beta_thr_y"] = np.zeros(n)
    cols["beta_thr_z"] = np.zeros(n)
    cols["allocation_mode"] = np.full(n, int(Mode.TVC_FINS))
    hold = (t >= 320.0) & (t < 330.0)
    cols["beta_tvc_y_rad"][hold] = -math.radians(3.0)
    cols["beta_fin_1_rad"][(t >= 326.0) & (t < 330.0)] = math.radians(35.0)
    alloc = AllocationConfig()
    q = flight_quality(cols, t, 112.0, alloc.fin_primary_max_rad, math.radians(15.0),
                       allocation=alloc)
    assert math.isclose(q["primary_at_authority_pct"], 100.0 * 10.0 / 97.0, rel_tol=2e-3)
    assert math.isclose(q["saturated_pct"], 100.0 * 4.0 / 97.0, rel_tol=5e-3)
    assert math.isclose(q["at_limit_pct"], 100.0 * 4.0 / 97.0, rel_tol=5e-3)   # fins only
    cols["allocation_mode"][:] = int(Mode.FINS_TVC)
    cols["beta_fin_1_rad"][:] = 0.0
    q4 = flight_quality(cols, t, 112.0, alloc.fin_primary_max_rad, math.radians(15.0),
                        allocation=alloc)
    assert q4["primary_at_authority_pct"] == 0.0 and q4["saturated_pct"] == 0.0
    assert "primary_at_authority_pct" not in flight_quality(
        cols, t, 112.0, alloc.fin_primary_max_rad, math.radians(15.0))
