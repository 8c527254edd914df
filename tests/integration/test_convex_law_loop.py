"""The convex recovery law in the one mission loop (issue 12).

Perfect attitude, the default DRL with the pad 8 km uprange, kappa 20 deg.  One memo is
shared by the module, so the time-of-flight search from the nominal re-ignition state
runs once; every other flight starts from that plan.  Acceptance of issue 12:

- the DRL lands (|v_z| <= 2 m/s, |v_xy| <= 1 m/s, |r_xy| <= 1 m, propellant left) with
  no wind, under severe Dryden gusts, and with the base-first drag of the truth model
  scaled by 0.9 and 1.1 (not the guidance's);
- base first on the flight's own columns: alpha_eff >= 160 deg while Q > 2 kPa, never more
  than 30 deg off base-first above 30 m/s of airspeed;
- an infeasible start (ignition far too low) ends the flight with the outcome "guidance
  infeasible" and no landing, without an exception.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rlvstab.config.loader import load_vehicle
from rlvstab.missions import load_mission, simulate_mission
from rlvstab.missions.convex_law import INFEASIBLE
from rlvstab.studies.store import Store
from fixtures.convex_flights import convex_flight, scaled_drag_flight

pytestmark = pytest.mark.slow


def _drl(**recovery):
    mission = load_mission("drl")
    rec = dataclasses.replace(mission.recovery, guidance="convex", **recovery)
    # the pad the speed and robustness measurements used: the impact site moved 8 km
    # uprange along the launch azimuth (docs/convex-guidance.md)
    return mission.replace(recovery=rec, pad=dataclasses.replace(
        mission.pad, mode="ballistic", offset_downrange_m=-8000.0))


@pytest.fixture(scope="module")
def flights():
    """``fly(wind, seed, drag_factor) -> (MissionResult, ConvexLaw)``, one shared memo."""
    vehicle = load_vehicle()
    mission = _drl()
    store = Store()

    def run(wind="none", seed=None, drag_factor=1.0):
        if drag_factor == 1.0:
            return convex_flight(vehicle, mission, store, wind, seed)
        return scaled_drag_flight(vehicle, mission, store, drag_factor)

    return run


def _assert_lands_base_first(res, law):
    assert res.meta["outcome"] == "touchdown", law.summary()
    rec = res.indicators["recovery"]
    assert abs(rec["touchdown_vz_mps"]) <= 2.0
    assert rec["touchdown_vxy_mps"] <= 1.0
    assert rec["touchdown_rxy_m"] <= 1.0
    assert res.indicators["landed"] and rec["propellant_margin_pct"] > 0.0
    tr = res.trajectory
    recovery = tr.time_s >= res.indicators["events"]["reignition_s"]
    off = 180.0 - np.degrees(tr["alpha_eff_rad"])
    loaded = recovery & (tr["q_pa"] > 2e3)
    assert loaded.sum() > 100
    assert off[loaded].max() <= 20.0
    assert off[recovery & (tr["speed_air_mps"] > 30.0)].max() <= 30.0


def test_drl_lands_base_first_and_the_law_owns_its_touchdown_time(flights):
    res, law = flights()
    _assert_lands_base_first(res, law)
    s = law.summary()
    assert s["status"] == "following" and s["failed_replans"] == 0
    # the loop flew to the law's touchdown time, not the mission file's t_f
    assert abs(res.indicators["events"]["touchdown_s"] - law.t_final_s) < 1.0
    assert law.t_final_s != pytest.approx(law.setup.mission.recovery.t_final_s, abs=1.0)


@pytest.mark.parametrize("drag_factor", [0.9, 1.1])
def test_drl_lands_with_the_truth_drag_scaled(flights, drag_factor):
    res, law = flights(drag_factor=drag_factor)
    _assert_lands_base_first(res, law)


def test_drl_lands_base_first_in_severe_gusts(flights):
    res, law = flights(wind="severe", seed=2)
    _assert_lands_base_first(res, law)
    # a start away from the nominal one re-plans from the memoised nominal plan
    assert law.summary()["start"]["from_nominal"]


def test_an_infeasible_start_ends_the_flight_without_a_landing():
    mission = _drl(ignition_altitude_m=400.0)
    c = mission.recovery.convex
    mission = mission.replace(recovery=dataclasses.replace(
        mission.recovery, convex=dataclasses.replace(c, n_nodes=15, t_flight_min_s=4.0,
                                                     t_flight_max_s=12.0)))
    res = simulate_mission(load_vehicle(), mission)
    assert res.meta["outcome"] == INFEASIBLE
    assert res.indicators["landed"] is False
    assert res.indicators["events"]["reignition_s"] is not None
    assert res.indicators["events"]["touchdown_s"] is None
