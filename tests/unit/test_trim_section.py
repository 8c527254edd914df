"""The report's trim section (issue 14): the paper's times and rlvstab's own, labelled; a
key point at the search limit shown as a bound and flagged, never as a number; no TVC
credited with the engine off; the conditions that explain the differences."""

from __future__ import annotations

import math

import numpy as np

from rlvstab.analysis.trim import FlightCondition, analyse_trim
from rlvstab.reporting.model import Cell, Table
from rlvstab.reporting.sections.trim import trim_section
from rlvstab.studies.trim import TrimCase, TrimStudy

D = math.radians


def _c_n(alpha_rad, mach):
    return 3.0 * np.sin(np.asarray(alpha_rad, float))


def _case(label, source, thrust_n, alpha0_deg, q_pa=38e3, airspeed_mps=240.0):
    cond = FlightCondition(t_s=335.0, q_pa=q_pa, mach=0.8, alpha0_rad=D(alpha0_deg),
                           airspeed_mps=airspeed_mps, thrust_n=thrust_n, x_cg_m=4.5, x_cp_m=0.1,
                           x_pvp_m=0.3, x_fin_m=11.0, s_ref_m2=7.07, s_fin_m2=0.54,
                           c_fin_max=6.0)
    an = analyse_trim(cond, _c_n, np.arange(-15.0, 46.0, 5.0), fin_max_rad=D(35.0),
                      tvc_max_rad=D(15.0), n_fin=61, n_tvc=31, corners=True)
    return TrimCase(label, an, source, float(_c_n(cond.alpha0_rad, cond.mach)))


def _tables(sec):
    return {b.key: b for b in sec.content if isinstance(b, Table)}


def test_section_labels_times_and_marks_search_limits_and_engine_off():
    study = TrimStudy([
        _case("paper's re-ignition time (288 s)", "paper", 0.0, 179.9, 31e3, 1500.0),
        _case("paper's max recovery Q-alpha time (335 s)", "paper", 2.4e4, -177.5),
        _case("rlvstab max recovery Q-alpha (359.7 s)", "rlvstab", 9.7e4, -169.3, 9e3)])
    sec = trim_section(study)
    tabs = _tables(sec)
    kp = tabs["trim-keypoints"]
    assert list(kp.columns[2:]) == [c.label for c in study.cases] + ["Paper (335 s)"]
    cells = [c for row in kp.rows for c in row[2:-1]]
    texts = [c.value if isinstance(c, Cell) else c for c in cells]
    # the engine-off case credits no TVC
    by_row = {row[0]: row for row in kp.rows}
    assert (by_row["(5) max wind, fins and TVC at full authority"][2]
            == "n/a (engine off)")
    # a search limit is a bound, flagged, never "100.0"
    limited = [c for c in cells if isinstance(c, Cell) and "search limit" in c.value]
    assert limited and all(c.status == "warn" for c in limited)
    assert not any(t.replace("−", "-").strip() in ("100", "100.0") for t in texts)
    assert any("search limit" in f for f in sec.findings())
    # the flight condition that explains the differences, for every case
    rows = {r[0] for r in tabs["trim-conditions"].rows}
    for name in ("Dynamic pressure Q", "Mach number", "Angle of attack α_0", "x_CP − x_CG",
                 "Normal-force coefficient C_N(α_0)", "Thrust T"):
        assert name in rows
    text = " ".join(b.text for b in sec.content if hasattr(b, "text"))
    assert "paper's max recovery Q-alpha time (335 s)" in text and "22°" in text
    # corner tables only at the max-Q-alpha times (the paper's Fig. 16), both of them
    assert sum(k.startswith("trim-corners-") for k in tabs) == 2
