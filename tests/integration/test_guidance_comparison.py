"""The guidance-comparison validation blocks (issue 12, Build 5): their contract.

- the comparison block has the documented columns, one row per (mission, law), and its
  ctv row is what ``rlvstab simulate --guidance ctv`` flies (no shared cache);
- a convex flight with a dynamic-pressure ceiling keeps its recovery Q within the ceiling
  (up to :data:`Q_TOLERANCE_KPA`), or finds no plan when the ceiling is below the Q at
  re-ignition, and the 45 kPa ceiling (the paper's DRL level) costs under half a percentage
  point of propellant.  The flown propellant is *not* monotone in the ceiling, and it is
  not asserted: a tighter ceiling removes descents from each plan's feasible set, but
  the closed loop's free-time search and re-plans settle in different local minima
  (measured, pad 8 km uprange, no wind: 2.62 % without, 2.98 % at 55 kPa, 2.65 % at
  45 kPa; severe wind, seed 1: 2.96 % without, 2.69 % at 45 kPa; docs/validation.md);
- the report draws the block's figures and leaves its tables out of the validation
  appendix.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from rlvstab.validation import ValidationContext
from rlvstab.validation.guidance_comparison import (
    GUIDANCE_COLUMNS,
    Q_CAP_COLUMNS,
    flight_facts,
    guidance_block,
    law_flight,
    q_cap_block,
)

#: How far above its ceiling the flown recovery Q may go, kPa: the ceiling holds at the
#: plan's nodes on the linearised Q, the flight follows the plan between re-plans.
Q_TOLERANCE_KPA = 2.0


@pytest.fixture(scope="module")
def private_cache(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("RLVSTAB_CACHE", str(tmp_path_factory.mktemp("cache")))
    yield
    mp.undo()


@pytest.fixture(scope="module")
def ctv_block(private_cache):
    return guidance_block(ValidationContext(), missions=("drl", "rtls"), laws=("ctv",))


def test_the_block_has_the_documented_columns(ctv_block):
    b = ctv_block
    assert b.name == "guidance" and b.columns == GUIDANCE_COLUMNS
    for needle in ("landed", "|v_z|", "|v_xy|", "|r_xy|", "recovery propellant", "margin",
                   "max Q kPa", "max heat flux", "off base-first", "max Q-alpha", "Mach",
                   "alpha_eff"):
        assert any(needle in c for c in b.columns), needle
    assert [(r[0], r[1]) for r in b.rows] == [("DRL", "ctv"), ("RTLS", "ctv")]
    assert all(len(r) == len(b.columns) for r in b.rows)
    h = b.data["histories"]["drl"]["ctv"]
    assert {"t_s", "altitude_m", "speed_mps", "thrust_n", "alpha_eff_deg"} <= set(h)
    assert len(h["t_s"]) == len(h["thrust_n"]) > 100


def test_the_ctv_row_is_what_simulate_flies(ctv_block, tmp_path):
    out = tmp_path / "ctv.json"
    env = dict(os.environ, RLVSTAB_CACHE="off")
    proc = subprocess.run([sys.executable, "-m", "rlvstab", "simulate", "--mission", "drl",
                           "--guidance", "ctv", "--json", str(out)], env=env,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    rec = doc["recovery"]
    row = dict(zip(ctv_block.columns, ctv_block.rows[0]))
    assert row["landed"].startswith("yes" if doc["landed"] else "no")
    for col, key, fmt in (("|v_z| m/s", "touchdown_vz_mps", "{:.2f}"),
                          ("|v_xy| m/s", "touchdown_vxy_mps", "{:.2f}"),
                          ("|r_xy| m", "touchdown_rxy_m", "{:.3f}"),
                          ("recovery propellant %", "propellant_burnt_pct", "{:.2f}"),
                          ("margin %", "propellant_margin_pct", "{:.2f}"),
                          ("max Q kPa", "max_q_kpa", "{:.1f}"),
                          ("max heat flux kW/m^2", "max_heat_flux_kw_m2", "{:.1f}")):
        assert row[col] == fmt.format(rec[key]), col


def test_the_paper_s_law_turns_nose_first(ctv_block, private_cache):
    """Issue 12's measurement: the CTV of Eqs. (47)-(49) goes nose-first in the recovery
    (178 deg off base first) and misses the ballistic DRL pad at about 115 m/s."""
    fc = flight_facts(law_flight(ValidationContext(), "drl", "ctv"))
    assert fc["worst_off_base_first_deg"] > 90.0 and fc["worst_off_base_first_q_kpa"] > 2.0
    assert not fc["landed"] and fc["touchdown_vz_mps"] > 50.0
    assert fc["max_q_alpha_q_kpa"] <= fc["max_q_kpa"] + 1e-9
    assert 0.0 <= fc["max_q_alpha_alpha_eff_deg"] <= 180.0


@pytest.fixture(scope="module")
def q_cap(private_cache):
    """The ceilings on the DRL with the pad 8 km uprange, where the convex law lands
    (docs/convex-guidance.md), whatever pad the mission file sets."""
    import dataclasses

    from rlvstab.missions import load_mission
    m = load_mission("drl")
    m = m.replace(pad=dataclasses.replace(m.pad, mode="ballistic", offset_downrange_m=-8000.0))
    return q_cap_block(ValidationContext(), caps=(None, 45.0, 40.0), mission=m)


def _cap_rows(block):
    return {r[0].split()[0]: dict(zip(block.columns, r)) for r in block.rows}


@pytest.mark.slow
def test_a_capped_convex_flight_stays_within_its_ceiling(q_cap):
    assert q_cap.columns == Q_CAP_COLUMNS
    rows = _cap_rows(q_cap)
    assert list(rows)[0] == "none" and {"45", "40"} <= set(rows)
    assert rows["none"]["landed"] == "yes"
    for cap in ("45", "40"):
        row = rows[cap]
        if float(row["Q at re-ignition kPa"]) > float(cap):   # no plan from the first node
            assert row["landed"].startswith("no"), cap
        else:
            assert float(row["max recovery Q kPa"]) <= float(cap) + Q_TOLERANCE_KPA, cap


@pytest.mark.slow
def test_the_45_kpa_ceiling_costs_little_propellant(q_cap):
    """Near the paper's DRL level, with the pad 8 km uprange, the ceiling lands and costs
    under one percentage point of the initial propellant (docs/validation.md: 0.5 with the
    follower before its 3 deg cone margin about -v_air and the sparser re-plans; 0.71
    after)."""
    rows = _cap_rows(q_cap)
    assert rows["45"]["landed"] == "yes"
    assert abs(float(rows["45"]["extra propellant vs no ceiling, % points"])) <= 1.0
    free, capped = (float(rows[c]["recovery propellant %"]) for c in ("none", "45"))
    assert capped - free == pytest.approx(
        float(rows["45"]["extra propellant vs no ceiling, % points"]), abs=0.011)


def test_the_report_draws_the_figures_and_keeps_the_tables_out_of_the_appendix(ctv_block):
    from rlvstab.reporting.results import ValidationTables
    from rlvstab.reporting.sections.guidance_comparison import guidance_comparison_section
    from rlvstab.reporting.sections.validation import validation_section
    from rlvstab.validation.model import Block
    other = Block("launch", "Launch facts", ["a"], [["1"]])
    vt = ValidationTables(blocks={"launch": other, "guidance": ctv_block})
    sec = guidance_comparison_section(vt)
    assert sec.status == "ok"
    kinds = [type(c).__name__ for s in sec.walk() for c in s.content]
    assert kinds.count("Figure") == 2 and "Table" in kinds
    appendix = validation_section(vt)
    titles = [getattr(c, "title", "") for c in appendix.content]
    assert "Launch facts" in titles and ctv_block.title not in titles
    assert guidance_comparison_section(ValidationTables(blocks={"launch": other})) is None
