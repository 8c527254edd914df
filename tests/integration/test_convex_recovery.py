"""The convex recovery law, read back from the CSV ``rlvstab simulate`` writes (issue 12).

Both missions flown from a copy of the packaged file with ``[recovery] guidance =
"convex"`` (the law issue 12 makes the default once its flight is fast enough for the
suite; the packaged files still fly ``ctv-drag``), on the pads rlvstab places for it
(``[pad] mode = "reachable"``).

A booster flies its recovery base first: while the dynamic pressure exceeds 2 kPa the body
stays within 20 deg of base-first (alpha_eff >= 160 deg) through the recovery and, above
30 m/s of airspeed, never more than 30 deg off.  Both default missions (perfect attitude,
no wind) land within |v_z| <= 2 m/s, |v_xy| <= 1 m/s, |r_xy| <= 1 m with propellant left;
the DRL recovery burns at most 6.5 % of the initial propellant (the paper's CTV: 4.98 %),
the RTLS boostback and recovery at most 9.9 % (paper 9.60 %).

The commands are flyable: under perfect attitude the body axis is the commanded thrust
direction, and from one 10 Hz sample to the next it turns at most the mission's
``[recovery.convex] turn_rate_deg_s`` times the interval through the recovery (ignition
included: the first command is along the body axis), the thrust changing at most
``thrust_rate_kn_s`` times it (ignition and the engine cut-off excepted).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from rlvstab.cli import main
from rlvstab.missions import load_mission
from rlvstab.missions.setup import PHASES
from rlvstab.sim.trajectory import Trajectory

pytestmark = pytest.mark.slow

#: Recovery propellant budget, % of the initial propellant (issue 12 acceptance).
BUDGET_PCT = {"drl": 6.5, "rtls": 9.9}


@pytest.fixture(scope="module", params=["drl", "rtls"])
def flown(request, tmp_path_factory):
    """``(mission name, Trajectory read from the CSV, indicators read from the JSON)``."""
    name = request.param
    out = tmp_path_factory.mktemp(name)
    text = Path(load_mission(name).source).read_text()
    law = re.search(r'(?m)^guidance = "[a-z-]+"', text).group(0)
    (out / f"{name}.toml").write_text(text.replace(law, 'guidance = "convex"', 1))
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RLVSTAB_CACHE", "off")
        rc = main(["simulate", "--mission", str(out / f"{name}.toml"),
                   "--csv", str(out / "t.csv"), "--json", str(out / "r.json")])
    assert rc == 0
    return (name, Trajectory.from_csv(out / "t.csv"),
            json.loads((out / "r.json").read_text()))


def _recovery(tr):
    return tr["phase"] >= PHASES.index("recovery")


def test_lands_on_the_pad_with_propellant_left(flown):
    _, tr, _ = flown
    vz, vxy = abs(tr["v_r_z_mps"][-1]), np.hypot(tr["v_r_x_mps"][-1], tr["v_r_y_mps"][-1])
    rxy = np.hypot(tr["r_r_x_m"][-1], tr["r_r_y_m"][-1])
    assert vz <= 2.0 and vxy <= 1.0 and rxy <= 1.0, (vz, vxy, rxy)
    assert tr["r_r_z_m"][-1] == pytest.approx(0.02, abs=1e-6)       # gear contact height
    assert tr["propellant_kg"][-1] > 0.0


def test_flies_base_first(flown):
    """Within 20 deg of base first at Q > 2 kPa through the recovery (from re-ignition)
    and within 30 deg above 30 m/s in it; the un-propelled descent before it (from apogee)
    within 30 deg at Q > 2 kPa: the RTLS stage's slow flip-over after the boostback is
    25.5 deg off when Q reaches 2 kPa at 40 km, 19 s before re-ignition."""
    _, tr, ind = flown
    t = tr.time_s
    alpha_eff = np.degrees(tr["alpha_eff_rad"])
    loaded = tr["q_pa"] > 2e3
    rec = _recovery(tr)
    assert (rec & loaded).sum() > 100
    assert alpha_eff[rec & loaded].min() >= 160.0 - 1e-9
    fast = rec & (tr["speed_air_mps"] > 30.0)
    assert fast.sum() > 100 and alpha_eff[fast].min() >= 150.0 - 1e-9
    descent = (t >= ind["events"]["apogee_s"]) & loaded
    assert alpha_eff[descent].min() >= 150.0


def test_recovery_propellant_within_the_budget(flown):
    name, tr, ind = flown
    m0 = tr["propellant_kg"][0]
    sep = int(np.searchsorted(tr.time_s, 112.0 - 1e-9))
    burnt_pct = 100.0 * (tr["propellant_kg"][sep] - tr["propellant_kg"][-1]) / m0
    assert burnt_pct == pytest.approx(ind["recovery"]["propellant_burnt_pct"], rel=1e-9)
    assert burnt_pct <= BUDGET_PCT[name]
    assert ind["recovery"]["propellant_margin_pct"] > 0.0 and ind["landed"]


def _burning_recovery_steps(tr):
    """Indices ``i`` of the sample steps ``i -> i + 1`` from the sample before the first
    recovery sample (the body axis before ignition) to touchdown, and the intervals."""
    rec = np.nonzero(_recovery(tr))[0]
    i = np.arange(rec[0] - 1, len(tr.time_s) - 1)
    return i, np.diff(tr.time_s)[i]


def _body_axis(tr):
    """Body x axis in the launch frame from theta/psi (unit vectors: no Euler
    differences, which are degenerate at theta = 90 deg)."""
    th, ps = tr["theta_rad"], tr["psi_rad"]
    return np.column_stack([np.cos(th) * np.cos(ps), np.cos(th) * np.sin(ps), np.sin(th)])


def test_body_axis_turns_within_the_rate_bound(flown):
    name, tr, _ = flown
    rate = load_mission(name).recovery.convex.turn_rate_rad_s
    x = _body_axis(tr)
    i, dt = _burning_recovery_steps(tr)
    turn = np.arccos(np.clip(np.einsum("ki,ki->k", x[i + 1], x[i]), -1.0, 1.0))
    worst = int(np.argmax(turn / dt))
    assert turn[worst] <= rate * dt[worst] * (1 + 1e-6) + 1e-9, (
        tr.time_s[i[worst]], np.degrees(turn[worst]))


def test_thrust_changes_within_the_rate_bound(flown):
    name, tr, _ = flown
    rate = load_mission(name).recovery.convex.thrust_rate_nps
    thrust = tr["thrust_n"]
    i, dt = _burning_recovery_steps(tr)
    on = (thrust[i] > 0.0) & (thrust[i + 1] > 0.0)      # not ignition, not the cut-off
    assert on.sum() > 100
    step = np.abs(thrust[i + 1] - thrust[i])[on]
    worst = int(np.argmax(step / dt[on]))
    assert step[worst] <= rate * dt[on][worst] * (1 + 1e-6), (
        tr.time_s[i[on]][worst], step[worst])
