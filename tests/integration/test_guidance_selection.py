"""The recovery law is a mission-file choice; the paper's CTV flies as it did (issue 12).

``guidance = "ctv"`` (Eqs. 47-49) must reproduce the numbers of the CTV flights measured
on main before the convex law became selectable (commit c76b90c, perfect attitude, no
wind, disk cache off): selecting a law by name changes nothing in the laws themselves.
"""

from __future__ import annotations

import dataclasses

import pytest

from rlvstab.config.loader import load_vehicle
from rlvstab.missions import load_mission, simulate_mission

#: Recovery indicators of the CTV flights on main at c76b90c (perfect attitude, no wind):
#: propellant burnt (% of the initial propellant), touchdown |v_z|, |v_xy| (m/s), |r_xy|
#: (m), margin (%), max Q (kPa), touchdown and re-ignition times (s), recorded steps.
CTV_C76B90C = {
    "drl": (6.945249283328983, 115.16486507772986, 75.84941420596608, 1.2352673191131558,
            2.7307984813545523, 65.2572119926866, 389.82675060651667, 293.59999999999826,
            3900),
    "rtls": (9.676047764683535, 68.80227041983733, 32.730164825898456, 534.3874979263603,
             0.0, 15.077679972485825, 517.6593296286629, 284.0999999999961, 5178),
}


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


@pytest.mark.parametrize("name", ["drl", "rtls"])
def test_guidance_ctv_reproduces_the_paper_law_numbers(vehicle, name, monkeypatch):
    monkeypatch.setenv("RLVSTAB_CACHE", "off")
    m = load_mission(name)
    m = m.replace(recovery=dataclasses.replace(m.recovery, guidance="ctv"))
    res = simulate_mission(vehicle, m)
    rec, ev = res.indicators["recovery"], res.indicators["events"]
    got = (rec["propellant_burnt_pct"], rec["touchdown_vz_mps"], rec["touchdown_vxy_mps"],
           rec["touchdown_rxy_m"], rec["propellant_margin_pct"], rec["max_q_kpa"],
           ev["touchdown_s"], ev["reignition_s"], len(res.trajectory.time_s))
    assert got[-1] == CTV_C76B90C[name][-1]
    assert got[:-1] == pytest.approx(CTV_C76B90C[name][:-1], rel=1e-9, abs=1e-12)
    assert not res.landed          # the paper's law misses with these tables (README)
