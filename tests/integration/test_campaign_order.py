"""A Monte-Carlo run gives the same result whichever runs the process flew before (issue 11).

With a vehicle dispersion on, a pad memo keyed on a vehicle identity that the dispersion
kept made run B depend on whether run A was flown first (touchdown v_z 0.979 or
1.149 m/s).  The nominal plan is now computed from the nominal vehicle and passed to each
run explicitly, and a dispersed vehicle carries its own identity.
"""

from __future__ import annotations

import json

import pytest

from rlvstab.campaign import Campaign, Dispersion, run_inputs
from rlvstab.campaign.run import MissionRun, apply_dispersions
from rlvstab.config.loader import load_vehicle

CAMPAIGN = Campaign(mission="drl", attitude="perfect", wind="severe", runs=2, seed=1,
                    dispersions=(Dispersion("dry_mass_kg", 2750.0, 150.0),))


def _fly(order):
    """Records of the runs in ``order``, each from a freshly prepared physics."""
    run = MissionRun.prepare(CAMPAIGN)
    return {k: json.dumps(run(run_inputs(CAMPAIGN, k)), sort_keys=True) for k in order}


@pytest.mark.slow
def test_dispersed_runs_are_bit_identical_in_either_order():
    a_then_b = _fly([0, 1])
    b_then_a = _fly([1, 0])
    assert a_then_b[0] == b_then_a[0]
    assert a_then_b[1] == b_then_a[1]
    assert a_then_b[0] != a_then_b[1]  # the dispersion does change the flight


def test_a_dispersed_vehicle_does_not_carry_the_nominal_identity():
    nominal = load_vehicle()
    heavy = apply_dispersions(nominal, {"dry_mass_kg": 2900.0})
    assert heavy.dry.mass_kg == 2900.0 and nominal.dry.mass_kg != 2900.0
    assert heavy.input_hash != nominal.input_hash
    assert apply_dispersions(nominal, {"dry_mass_kg": 2900.0}).input_hash == heavy.input_hash
    assert apply_dispersions(nominal, {"dry_mass_kg": 2901.0}).input_hash != heavy.input_hash
    # nothing the vehicle carries changes: the nominal itself
    assert apply_dispersions(nominal, {}) is nominal
    assert apply_dispersions(nominal, {"mu_f_scale": 1.1}) is nominal


def test_a_closed_loop_campaign_takes_its_schedule_from_the_caller():
    from rlvstab.errors import ConfigError
    closed = Campaign(attitude="closed-loop", runs=1)
    with pytest.raises(ConfigError, match="attitude: a closed-loop campaign needs the nominal "
                                          "gain schedule"):
        MissionRun.prepare(closed)
    with pytest.raises(ConfigError, match=r"dispersions\.mu_f_scale\.sigma: .*allowed: "
                                          "sigma = 0"):
        MissionRun.prepare(closed.replace(dispersions=(Dispersion("mu_f_scale", 1.0, 0.1),)))


@pytest.mark.slow
def test_a_closed_loop_convex_run_replans_from_the_nominal_first_plan(monkeypatch):
    """A closed-loop convex campaign plans its pad and first plan once on the nominal
    vehicle (``prepare``); a gusty run then starts from the plan's re-ignition state and
    re-plans from the memoised first plan, with no time-of-flight search of its own, and
    lands on the planned pad (before, each run searched from the perfect-attitude
    re-ignition state towards the perfect-attitude pad, 3.8 km from the closed-loop one)."""
    from rlvstab.missions import convex_law
    from rlvstab.missions.config import load_mission
    from rlvstab.studies.flights import with_guidance
    from rlvstab.studies.schedules import default_schedule
    from rlvstab.studies.store import Store
    vehicle = load_vehicle()
    mission = with_guidance(load_mission("drl"), "convex")
    schedule = default_schedule(vehicle, mission, store=Store())
    run = MissionRun.prepare(vehicle=vehicle, mission=mission, attitude="closed-loop",
                             schedule=schedule, memo=Store())
    assert run.plan.ballistic["mode"] == "closed-loop"
    searches = []
    search = convex_law.ConvexLaw._search
    monkeypatch.setattr(convex_law.ConvexLaw, "_search",
                        lambda self, *a: searches.append(a) or search(self, *a))
    res = run.fly(None, "severe", 3)
    assert searches == []
    import math
    assert (res.pad["latitude_deg"], res.pad["longitude_deg"]) == pytest.approx(
        (math.degrees(run.plan.pad.latitude_rad), math.degrees(run.plan.pad.longitude_rad)),
        abs=1e-12)
