"""Recovery pads placed where the convex law reaches them base first (issue 12, Build 3).

Base-first thrust only shortens the range: the DRL pad of the convex law lies back along
the ground track from the stage's un-propelled impact site, by the distance a scan of the
planner with drag x0.9-x1.1 found (``[pad] short_of_impact_m``); the CTV laws fly to the
impact site itself.  The result's JSON says where the pad is and how it was placed.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from rlvstab import frames
from rlvstab.config.loader import load_vehicle
from rlvstab.guidance.convex.footprint import OffsetResult, choose_pad_offset
from rlvstab.missions import load_mission
from rlvstab.missions.runner import ballistic_impact, build_setup, plan_recovery


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def _with_law(mission, law):
    return mission.replace(recovery=dataclasses.replace(mission.recovery, guidance=law))


def _ground_distance(lat0, lon0, lat1, lon1):
    r0 = frames.geodetic_to_ecef(lat0, lon0, 0.0)
    r1 = frames.geodetic_to_ecef(lat1, lon1, 0.0)
    return float(np.linalg.norm(np.asarray(r1) - np.asarray(r0)))


@pytest.mark.parametrize("name", ["drl", "rtls"])
def test_a_reachable_pad_is_the_impact_site_for_the_ctv_laws(vehicle, name):
    m = load_mission(name)
    assert m.pad.mode == "reachable"
    plan = plan_recovery(vehicle, _with_law(m, "ctv"))
    bal = plan.ballistic
    assert (plan.pad.latitude_rad, plan.pad.longitude_rad) == (bal["latitude_rad"],
                                                               bal["longitude_rad"])
    assert bal["reach"]["short_m"] == 0.0 and "ctv flies to it" in bal["reach"]["source"]


def test_the_convex_drl_pad_lies_back_along_the_ground_track(vehicle):
    m = _with_law(load_mission("drl"), "convex")
    short = m.pad.short_of_impact_m
    assert m.pad.mode == "reachable" and short > 0.0
    plan = plan_recovery(vehicle, m)
    bal, reach = plan.ballistic, plan.ballistic["reach"]
    d = _ground_distance(bal["latitude_rad"], bal["longitude_rad"], plan.pad.latitude_rad,
                         plan.pad.longitude_rad)
    assert d == pytest.approx(short, rel=1e-3)
    # uprange (the DRL stage flies downrange) and on the track (crossrange < 1 % of it)
    assert reach["offset_downrange_m"] == pytest.approx(-short, rel=1e-3)
    assert abs(reach["offset_crossrange_m"]) < 0.01 * short
    assert reach["source"] == "pad.short_of_impact_m"


def test_the_convex_rtls_pad_lies_further_from_the_launch_site(vehicle):
    """The RTLS stage flies back towards the launch site: back along its track is away
    from it, and the pad is ``short_of_impact_m`` further out than the impact site."""
    m = _with_law(load_mission("rtls"), "convex")
    plan = plan_recovery(vehicle, m)
    reach = plan.ballistic["reach"]
    assert reach["offset_downrange_m"] == pytest.approx(m.pad.short_of_impact_m, rel=1e-3)
    site = vehicle.site
    far = _ground_distance(site.latitude_rad, site.longitude_rad, plan.pad.latitude_rad,
                           plan.pad.longitude_rad)
    near = _ground_distance(site.latitude_rad, site.longitude_rad,
                            plan.ballistic["latitude_rad"], plan.ballistic["longitude_rad"])
    assert far > near + 0.9 * m.pad.short_of_impact_m


def test_the_reignition_state_is_the_flights(vehicle):
    """The scan starts where the recovery flight re-ignites: the ballistic flight and the
    flight with the burn are the same up to the first update below h_s."""
    from rlvstab.missions import simulate_mission
    from rlvstab.missions.config import Pad
    from rlvstab.missions.pads import reignition_state
    m = load_mission("drl")
    full = ballistic_impact(vehicle, m)
    setup = build_setup(vehicle, m, pad=Pad("fixed", full["latitude_rad"],
                                            full["longitude_rad"], 0.0))
    start = reignition_state(setup, full["record"])
    flown = simulate_mission(vehicle, _with_law(m, "ctv-drag"))
    assert start["t_s"] == pytest.approx(flown.indicators["events"]["reignition_s"], abs=1e-9)
    assert start["r_m"][2] <= m.recovery.ignition_altitude_m + 1.0   # pad-frame height
    assert start["v_mps"][2] < 0.0 and start["mass_kg"] > vehicle.dry.mass_kg
    assert np.linalg.norm(start["g_mps2"]) == pytest.approx(9.74, abs=0.02)


def test_the_chosen_offset_is_not_at_the_edge_of_the_reachable_set():
    inf = math.inf

    def row(off, nominal, low=1.0, high=1.0):
        return OffsetResult(off, {0.9: low * nominal, 1.0: nominal, 1.1: high * nominal}, {})

    scan = [row(2000.0, inf), row(5000.0, 1500.0), row(8000.0, 2400.0), row(11000.0, 3000.0),
            row(14000.0, 3500.0, low=inf)]
    assert choose_pad_offset(scan).offset_m == 5000.0                 # least propellant
    assert choose_pad_offset(scan, margin_steps=1).offset_m == 8000.0  # its neighbours too
    assert choose_pad_offset(scan[:2], margin_steps=1) is None


def test_the_result_records_where_the_pad_is_and_why(vehicle):
    from rlvstab.missions import simulate_mission
    res = simulate_mission(vehicle, _with_law(load_mission("drl"), "ctv-drag"))
    pad = res.pad
    assert pad["mode"] == "reachable" and pad["reachable"]["short_m"] == 0.0
    assert pad["offset_downrange_m"] == 0.0
    assert (pad["latitude_deg"], pad["longitude_deg"]) == (pad["ballistic_latitude_deg"],
                                                           pad["ballistic_longitude_deg"])
