"""Report content against the paper (issue 14): like compared with like, enough digits,
the launch phase ends at separation, Table 4 once."""

from __future__ import annotations

import numpy as np

from rlvstab.analysis.trim_study import q_alpha_sweep
from rlvstab.reporting.model import Table
from rlvstab.reporting.sections.table4 import _row, table4_section
from rlvstab.reporting.sections.trajectories import _events_table
from rlvstab.reporting.model import Section
from fixtures.report_results import synthetic_mission


def test_launch_peak_of_the_wind_sweep_is_before_separation():
    """Q is largest 10 s after separation (a re-entry-like hump): the launch peak is the
    largest Q-alpha of the launch phase, which ends at separation, not at apogee."""
    t = np.linspace(0.0, 300.0, 3001)
    q = 40e3 * np.exp(-((t - 60.0) / 20.0) ** 2) + 60e3 * np.exp(-((t - 122.0) / 5.0) ** 2)
    cols = {"t_s": t, "q_pa": q, "alpha_rad": np.full_like(t, 0.05),
            "speed_air_mps": np.full_like(t, 800.0)}
    sw = q_alpha_sweep(cols, {"separation": 112.0, "apogee": 189.0}, [0.0, 10.0])
    assert np.all(sw.launch_peak_t_s <= 112.0)
    np.testing.assert_allclose(sw.launch_peak_t_s, 60.0, atol=0.5)
    np.testing.assert_allclose(sw.recovery_peak_t_s, 122.0, atol=0.5)


def test_table4_row_keeps_two_significant_digits_and_relative_difference():
    # 0.014 m beside a published 0.01 m is 40 % more, not "+0.00"
    row = _row("r", "m", "touchdown_rxy_m", "DRL", "0.01", 0.014)
    assert row[3:] == ["0.01", "0.014", "+0.004", "+40 %"]
    row = _row("Q", "kPa", "max_q_kpa", "DRL", "44.8", 59.04)
    assert row[3:] == ["44.8", "59.0", "+14.2", "+32 %"]
    row = _row("burnt", "%", "propellant_burnt_pct", "Launch", "90.3", 90.1)
    assert row[3:] == ["90.3", "90.1", "−0.2", "−0.2 %"]


def test_table4_has_the_propellant_margin_rows():
    missions = {m: synthetic_mission(m) for m in ("drl", "rtls")}
    sec = table4_section(missions)
    table = next(b for b in sec.content if isinstance(b, Table))
    margin = [r for r in table.rows if r[0].startswith("Propellant margin")]
    assert [(r[2], r[3]) for r in margin] == [("DRL", "4.7"), ("RTLS", "0.1")]


def test_apogee_mach_is_compared_with_the_paper_only_for_drl():
    for name, expected in (("DRL", "paper, DRL: about 5.3"),
                           ("RTLS", "the paper publishes none for RTLS")):
        sec = Section("x", "x")
        _events_table(sec, name, f"k-{name}", {"apogee_s": 189.0, "apogee_mach": 2.6})
        (note,) = sec.content[0].notes
        assert expected in note


def test_closed_loop_attitude_figure_pitch_continuous_and_yaw_left_out_near_vertical():
    """Pitch never jumps by 360 deg (unwrapped), its references stay within 180 deg of it,
    and yaw/roll are not drawn within GIMBAL_BAND_DEG of theta = 90 deg (gimbal lock)."""
    from fixtures.report_results import synthetic_closed_loop
    from rlvstab.reporting.figures.closed_loop import GIMBAL_BAND_DEG, closed_loop_figures
    res = synthetic_closed_loop()
    tr = res.trajectory
    _, fig = closed_loop_figures(res)[0]
    pitch, yaw = fig.axes[0], fig.axes[1]
    lines = {ln.get_label(): np.asarray(ln.get_ydata(), float) for ln in pitch.get_lines()}
    theta = lines["actual θ"]
    assert np.nanmax(np.abs(np.diff(theta))) < 180.0
    ref = lines["guidance θ_ref"]
    ok = np.isfinite(ref)
    assert ok.any() and np.all(np.abs(ref[ok] - theta[ok]) <= 180.0 + 1e-9)
    psi = next(np.asarray(ln.get_ydata(), float) for ln in yaw.get_lines()
               if ln.get_label() == "actual ψ")
    near = np.abs(np.cos(np.asarray(tr["theta_rad"], float))) <= np.sin(
        np.radians(GIMBAL_BAND_DEG))
    assert near.any() and np.all(np.isnan(psi[near]))
