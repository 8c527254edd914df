"""validation: the paper's numbers in one module, Markdown of the blocks."""

from __future__ import annotations

from rlvstab.validation import Block, merge_blocks, paper, render_markdown


def test_table4_printed_and_numeric_forms_agree():
    cols = {"Launch": "launch", "DRL": "drl", "RTLS": "rtls"}
    for key, printed in paper.TABLE4_PUBLISHED.items():
        for col, text in printed.items():
            assert float(text) == paper.TABLE4[cols[col]][key]


def test_launch_facts_agree_with_table4():
    for k in ("max_q_kpa", "max_heat_flux_kw_m2"):
        assert paper.LAUNCH[k] == paper.TABLE4["launch"][k]
    for k in ("separation_altitude_m", "apogee_altitude_m", "apogee_mach", "reignition_s"):
        assert paper.LAUNCH[k] == paper.TABLE4["events"][k]


def test_render_and_merge_replace_only_their_block():
    b = Block("x", "Title", ["a", "b"], [("1", "2")], ["a note"])
    md = render_markdown(b)
    assert md.splitlines()[:4] == ["**Title**", "", "| a | b |", "|---|---|"]
    doc = ("intro\n<!-- BEGIN GENERATED: x -->\nold\n<!-- END GENERATED: x -->\nkept\n")
    out = merge_blocks(doc, {"x": md, "y": "new"})
    assert "old" not in out and "kept" in out and out.count("BEGIN GENERATED") == 2
    assert b.to_dict()["rows"] == [["1", "2"]]
    # a '|' inside a cell (|v_z|) is escaped: the row keeps its two columns
    row = render_markdown(Block("x", "T", ["a", "b"], [("|v_z|, m/s", "2")])).splitlines()[-1]
    assert row == "| \\|v_z\\|, m/s | 2 |"


def test_summary_prints_the_mission_landing_criteria():
    import dataclasses

    from rlvstab.missions import load_mission
    from rlvstab.studies.flights import fly
    from rlvstab.validation.summary import summary_table
    m = load_mission("drl")
    res = fly(mission=m)
    assert "|v_z| <= 2 m/s, |v_xy| <= 2 m/s, |r_xy| <= 1 m" in summary_table(res)
    loose = dataclasses.replace(m, landing_vz_max_mps=3.5)
    assert "|v_z| <= 3.5 m/s" in summary_table(res, loose)


def test_workers_reload_only_an_unmodified_vehicle():
    import dataclasses

    from rlvstab.config.loader import load_vehicle
    from rlvstab.validation.runner import _same_vehicle
    v = load_vehicle()
    assert _same_vehicle(v, v.source)
    heavier = dataclasses.replace(v, dry=dataclasses.replace(v.dry, mass_kg=v.dry.mass_kg + 1))
    assert heavier.input_hash == v.input_hash and not _same_vehicle(heavier, v.source)
