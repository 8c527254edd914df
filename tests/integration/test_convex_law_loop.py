"""The convex recovery law in the one mission loop (issue 12 groundwork).

Through the recovery the perfect-attitude stage stays inside the planner's cone about
-v_air while the dynamic pressure is above 2 kPa (alpha_eff >= 180 deg - kappa), and the
law owns the touchdown time.  With the lift in the planner and the follower's inversion of
the aerodynamic response to the thrust direction, the default DRL (pad 8 km uprange) lands
within |v_z| <= 2 m/s, |v_xy| <= 1 m/s, |r_xy| <= 1 m (docs/convex-guidance.md).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from rlvstab.config.loader import load_vehicle
from rlvstab.missions import load_mission, simulate_mission
from rlvstab.missions.convex_law import ConvexLaw
from rlvstab.missions.flight import fly
from rlvstab.missions.guidance import MissionGuidance
from rlvstab.missions.results import derive_columns
from rlvstab.missions.runner import build_setup, initial_state, recovery_pad


@pytest.mark.slow
def test_convex_law_flies_base_first_and_owns_its_touchdown_time(monkeypatch):
    vehicle = load_vehicle()
    mission = load_mission("drl")
    mission = mission.replace(pad=dataclasses.replace(mission.pad, offset_downrange_m=-8000.0))
    pad, theta_end, _ = recovery_pad(vehicle, mission)
    setup = build_setup(vehicle, mission, pad=pad)
    laws = []

    def with_convex(self, setup_, burn_recovery, burn_boostback, flip_end_theta, t_start,
                    law=None, _orig=MissionGuidance.__init__):
        law = ConvexLaw(setup_, setup_.mission.recovery) if burn_recovery else law
        laws.append(law)
        _orig(self, setup_, burn_recovery, burn_boostback, flip_end_theta, t_start, law=law)

    monkeypatch.setattr(MissionGuidance, "__init__", with_convex)
    record = fly(setup, initial_state(vehicle, setup), 0.0, flip_end_theta=theta_end,
                 t_stop=mission.recovery.t_final_s)
    law = next(x for x in laws if isinstance(x, ConvexLaw))
    assert law.status == "following" and law.t_final_s is not None
    cols = derive_columns(vehicle, setup, record)
    t = record.t
    rec = t >= record.events["recovery_start"]
    q = cols["q_pa"]
    alpha_eff = np.degrees(cols["alpha_eff_rad"])
    kappa = math.degrees(law.spec.pointing_half_angle_rad)
    assert (rec & (q > 2e3)).sum() > 100
    assert alpha_eff[rec & (q > 2e3)].min() >= 180.0 - kappa - 0.5


@pytest.mark.slow
def test_convex_law_lands_the_drl_with_the_lift_modelled():
    vehicle = load_vehicle()
    mission = load_mission("drl")
    mission = mission.replace(
        recovery=dataclasses.replace(mission.recovery, guidance="convex"),
        pad=dataclasses.replace(mission.pad, offset_downrange_m=-8000.0))
    res = simulate_mission(vehicle, mission)
    assert res.meta.get("outcome") == "touchdown"
    rec = res.indicators["recovery"]
    assert abs(rec["touchdown_vz_mps"]) <= 2.0
    assert rec["touchdown_vxy_mps"] <= 1.0
    assert rec["touchdown_rxy_m"] <= 1.0
