"""Report framework: section model, numbering, escaping, figures, HTML and PDF output.

Contracts checked: every section and figure of a synthetic run reaches the HTML; the PDF
has page numbers, a table of contents with page numbers, the section titles and the
published Table 4 numbers; data never injects markup; a failed analysis is a marked
section; an empty figure never appears; writing is atomic.
"""

from __future__ import annotations

import dataclasses
import io
from html import unescape as html_unescape
import math
import os
import re

import numpy as np
import pytest

from rlvstab import io_utils
from rlvstab.reporting import render
from fixtures.report_results import (synthetic_mission, synthetic_montecarlo,
                                     synthetic_results, synthetic_trajectory)
from rlvstab.reporting.figures import EmptyFigureError, fig_to_svg, require_unit
from rlvstab.reporting.figures.family import family_curves
from rlvstab.reporting.figures.statistics import (covariance_ellipse, histogram,
                                                  scatter_with_ellipse)
from rlvstab.reporting.figures.timehistory import time_history_panels
from rlvstab.reporting.figures.trim import trim_curves
from rlvstab.reporting.model import (Cell, Failure, Figure, Report, Section, Table,
                                     format_value,
                                     layout)
from rlvstab.reporting.render import render_html, sanitize_svg, write_report
from rlvstab.reporting.sections import (SECTION_BUILDERS, build_report, table4_section,
                                        trajectories_section)
from rlvstab.sim.trajectory import Trajectory
from rlvstab.validation.paper import TABLE4_PUBLISHED

SECTION_TITLES = ["Summary"] + [t for _, t, _ in SECTION_BUILDERS]
PAPER_NUMBERS = sorted({v for vals in TABLE4_PUBLISHED.values() for v in vals.values()})


@pytest.fixture(scope="module")
def report():
    return build_report(synthetic_results(mc_runs=30), title="Synthetic stability report",
                        subtitle="synthetic data", metadata={"Vehicle": "synthetic"})


@pytest.fixture(scope="module")
def html(report):
    return render_html(report)


@pytest.fixture(scope="module")
def pdf_bytes(report):
    from rlvstab.reporting.pdf import html_to_pdf
    return html_to_pdf(render_html(report, svg_mode="img"))


@pytest.fixture(scope="module")
def pdf_pages(pdf_bytes):
    from pypdf import PdfReader
    return [p.extract_text() for p in PdfReader(io.BytesIO(pdf_bytes)).pages]


def _only(results, *keys):
    """The results with only these analyses present (fewer figures: faster tests)."""
    for f in dataclasses.fields(results):
        if f.name not in keys and f.name not in ("inputs", "closed_loop_mission"):
            setattr(results, f.name, {} if f.name == "missions" else None)
    return results


def _figures(report):
    return [b for s in report.sections for sub in s.walk() for b in sub.content
            if isinstance(b, Figure)]


# ------------------------------------------------------------------------- HTML --------
def test_synthetic_run_builds_every_section_ok(report):
    assert [s.title for s in report.sections] == SECTION_TITLES
    assert all(s.status == "ok" for s in report.sections), \
        [(s.title, s.error) for s in report.sections if s.status != "ok"]


def test_html_contains_every_section_title_and_figure(report, html):
    for title in SECTION_TITLES:
        assert f"</span> {title}</h2>" in html, title
    figs = _figures(report)
    assert len(figs) >= 15
    # one inline SVG per figure, captions numbered 1..n in reading order
    assert html.count("<svg") == len(figs)
    numbers = [int(n) for n in re.findall(r'<span class="label">Figure (\d+)\.</span>', html)]
    assert numbers == list(range(1, len(figs) + 1))
    tables = [int(n) for n in re.findall(r'<span class="label">Table (\d+)\.</span>', html)]
    assert tables == list(range(1, len(tables) + 1)) and len(tables) >= 15


def test_html_is_self_contained(html):
    assert "<style>" in html and "@page" in html           # CSS inlined
    assert not re.search(r'<link\b|<script\b|src="http|href="http', html, re.I)
    # every internal link (contents) points at an existing anchor
    for target in re.findall(r'href="#([^"]+)"', html):
        assert f'id="{target}"' in html, target


def test_figure_svg_ids_unique_across_figures(html):
    ids = re.findall(r'\bid="([^"]+)"', html)
    assert len(ids) == len(set(ids))


# -------------------------------------------------------------------------- PDF --------
def test_pdf_page_count_and_page_numbers(pdf_pages):
    n = len(pdf_pages)
    assert 12 <= n <= 40
    assert f"Page 1 of {n}" in pdf_pages[0]
    assert f"Page {n} of {n}" in pdf_pages[-1]


def test_pdf_text_holds_section_titles_and_table4_numbers(pdf_pages):
    text = "\n".join(pdf_pages)
    for title in SECTION_TITLES:
        assert title in text, title
    table4_page = next(p for p in pdf_pages if "Table 4 comparison" in p and "Paper" in p)
    for value in PAPER_NUMBERS:
        assert re.search(rf"(?<![\d.]){re.escape(value)}(?![\d])", table4_page), value
    assert "kW/cm²" in table4_page  # the typo is explained


def test_pdf_contents_list_page_numbers(pdf_pages):
    first = pdf_pages[0]
    body = {i + 1: p for i, p in enumerate(pdf_pages)}
    for title in ("Trajectories", "Table 4 comparison", "Trim", "Monte-Carlo"):
        m = re.search(rf"{re.escape(title)}[ .]*?(\d+)\s*$", first, re.M)
        assert m, title
        page = int(m.group(1))
        # the section heading is on the page the contents announce
        assert re.search(rf"^\d+\s*{re.escape(title)}\s*$", body[page], re.M) or \
            title in body[page]


# ---------------------------------------------------------------------- escaping -------
def test_autoescape_vehicle_name_with_script():
    evil = "<script>alert(1)</script>"
    res = _only(synthetic_results(mc_runs=0), "missions")
    res.inputs = dataclasses.replace(
        res.inputs, vehicle=dataclasses.replace(res.inputs.vehicle, name=evil))
    res.gains = Failure(f"ValueError: bad value {evil}")
    rep = build_report(res, title=f"Report {evil}", metadata={"Vehicle": evil})
    out = render_html(rep)
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in out
    assert not re.search(r"<script", out, re.I)


def test_sanitize_svg_removes_active_content_and_prefixes_ids():
    svg = ('<?xml version="1.0"?><!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "x.dtd">'
           '<svg xmlns="http://www.w3.org/2000/svg" onload="alert(1)">'
           '<script>alert(2)</script><SCRIPT src="x.js"/>'
           '<foreignObject><div>x</div></foreignObject>'
           '<defs><clipPath id="p1"><rect/></clipPath></defs>'
           '<a href="javascript:alert(3)"><use xlink:href="http://evil/x.svg#a"/></a>'
           '<g clip-path="url(#p1)"><use xlink:href="#p1"/></g></svg>')
    out = sanitize_svg(svg, prefix="f7-")
    low = out.lower()
    for bad in ("<script", "onload", "javascript:", "foreignobject", "http://evil", "<?xml",
                "doctype"):
        assert bad not in low, bad
    assert 'id="f7-p1"' in out and "url(#f7-p1)" in out and 'href="#f7-p1"' in out
    with pytest.raises(ValueError):
        sanitize_svg("<html></html>")


# ---------------------------------------------------------------- failed/absent -------
def test_failed_analysis_is_a_marked_section():
    res = _only(synthetic_results(mc_runs=0))
    res.gains = Failure("RuntimeError: gain design diverged at t = 301 s", "gains")
    rep = build_report(res)
    sec = rep.section("stability")
    assert sec.status == "failed" and "diverged" in sec.error
    out = render_html(rep)
    block = out[out.index('id="sec-stability"'):]
    block = block[:block.index("</section>")]
    assert 'class="error-box"' in block and "FAILED" in block and "diverged" in block
    assert "Stability and control (failed)" in out          # contents
    assert "Incomplete report" in out                        # title-page banner
    # the summary lists it as failed
    summ = rep.section("summary")
    status = next(b for b in summ.content if getattr(b, "key", None) == "summary-status")
    row = next(r for r in status.rows if r[0] == "Stability and control")
    assert row[1].status == "fail"


def test_absent_analysis_has_no_section():
    res = _only(synthetic_results(mc_runs=0), "wind_sweep")
    rep = build_report(res)
    keys = [s.key for s in rep.sections]
    assert keys == ["summary", "configuration", "wind_sweep"]
    assert "Monte-Carlo" not in render_html(rep)


def test_malformed_result_becomes_failed_section_not_crash():
    res = _only(synthetic_results(mc_runs=0), "wind_sweep")
    res.gains = {"schedule": {"mu_alpha": [1.0, 2.0]}}  # not a gains analysis
    rep = build_report(res)
    sec = rep.section("stability")
    assert sec.status == "failed" and sec.error.startswith("report builder error")
    assert rep.section("wind_sweep").status == "ok"


def test_one_failed_mission_marks_trajectories_and_table4():
    res = _only(synthetic_results(mc_runs=0), "missions")
    res.missions["rtls"] = Failure("SimulationError: depleted tank at t = 480 s")
    rep = build_report(res)
    assert rep.section("traj-rtls").status == "failed"
    assert rep.section("traj-drl").status == "ok"
    assert rep.section("trajectories").status == "failed"
    t4 = rep.section("table4")
    assert t4.status == "failed" and "RTLS" in t4.error
    table = next(b for b in t4.content if getattr(b, "key", None) == "table4")
    rtls_rows = [r for r in table.rows if r[2] == "RTLS"]
    assert rtls_rows and all(isinstance(r[4], Cell) and r[4].value == "not available"
                             for r in rtls_rows)


def test_all_nan_trajectory_gives_no_empty_figure():
    tr = synthetic_trajectory("drl")
    nan = Trajectory(time_s=tr.time_s, events=tr.events, phases=tr.phases,
                     columns={k: np.full(np.shape(v), np.nan) for k, v in tr.columns.items()})
    sec = trajectories_section({"drl": synthetic_mission("drl", nan)})
    drl = next(s for s in sec.walk() if s.key == "traj-drl")
    assert drl.status == "failed" and "no finite data" in drl.error
    assert not any(isinstance(b, Figure) for b in drl.content)


# ---------------------------------------------------------------------- table 4 --------
def test_table4_differences_against_published_values():
    sec = table4_section(synthetic_results(mc_runs=0).missions)
    table = next(b for b in sec.content if getattr(b, "key", None) == "table4")
    rows = {(r[0], r[2]): r for r in table.rows}
    q = rows[("Maximum dynamic pressure, max Q", "DRL")]
    assert q[3] == "44.8" and q[4] == "46.0" and q[5] == "+1.2" and q[6] == "+2.7 %"
    vz = rows[("Touchdown vertical speed, |v_Rz(t_f)|", "DRL")]
    assert vz[3] == "0.39" and vz[4] == "0.52" and vz[5] == "+0.13"   # magnitude of -0.52
    burnt = rows[("Propellant burnt, m_burnt/m_prop(0)", "Launch")]
    assert burnt[3] == "90.3" and burnt[5] == "−0.2"
    assert len(table.rows) == 17          # with the propellant margins of DRL and RTLS


# ----------------------------------------------------------------------- figures -------
def test_figure_functions_refuse_empty_and_nan_input():
    nan = np.full(10, np.nan)
    t = np.arange(10.0)
    with pytest.raises(EmptyFigureError):
        time_history_panels([])
    with pytest.raises(EmptyFigureError):
        time_history_panels([{"ylabel": "Q (kPa)", "series": [(t, nan, "Q", None)]}])
    with pytest.raises(EmptyFigureError):
        scatter_with_ellipse(nan, nan)
    with pytest.raises(EmptyFigureError):
        histogram([], "Speed (m/s)")
    with pytest.raises(EmptyFigureError):
        trim_curves([{"wind_mps": 0.0, "fin_deg": nan, "tvc_deg": nan}])
    with pytest.raises(EmptyFigureError):
        family_curves(t, [0.0, 1.0], np.vstack([nan, nan]), "Time t (s)", "Q·α (kPa·deg)",
                      "Wind v_w (m/s)")


def test_nan_points_are_gaps_not_errors():
    t = np.linspace(0, 10, 50)
    y = np.sin(t)
    y[10:20] = np.nan
    fig = time_history_panels([{"ylabel": "Angle (deg)", "series": [(t, y, "θ", None)]}],
                              phases=[("launch", 0, 5), ("recovery", 5, 10)])
    line = fig.axes[0].get_lines()[0]
    assert np.isnan(line.get_ydata()).sum() == 10
    assert "<svg" in fig_to_svg(fig)


def test_axis_labels_must_carry_units():
    assert require_unit("Altitude (km)") and require_unit("Mach number (-)")
    for bad in ("Altitude", "Altitude km", ""):
        with pytest.raises(ValueError):
            require_unit(bad)
    with pytest.raises(ValueError):
        time_history_panels([{"ylabel": "Thrust", "series": [([0, 1], [1, 2], None, None)]}])


def test_house_style_fonts_legible_at_a4_width():
    t = np.linspace(0, 1, 5)
    fig = time_history_panels([{"ylabel": "Q (kPa)", "series": [(t, t, "Q", None)]}])
    assert fig.get_figwidth() <= 6.8  # fits the A4 text block unscaled
    ax = fig.axes[0]
    sizes = [ax.xaxis.label.get_size(), ax.yaxis.label.get_size()]
    sizes += [lab.get_size() for lab in ax.get_xticklabels() + ax.get_yticklabels()]
    sizes += [tx.get_size() for tx in ax.get_legend().get_texts()]
    assert min(sizes) >= 8.0


def test_covariance_ellipse_closed_form():
    a, b, ang = covariance_ellipse([[4.0, 0.0], [0.0, 1.0]], n_sigma=3)
    assert (a, b) == pytest.approx((6.0, 3.0)) and math.isclose(abs(math.cos(ang)), 1.0)
    # rotate diag(9, 1) by 30 deg: axes 3 and 1 (1 sigma), major axis at 30 deg
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    r = np.array([[c, -s], [s, c]])
    a, b, ang = covariance_ellipse(r @ np.diag([9.0, 1.0]) @ r.T, n_sigma=1)
    assert (a, b) == pytest.approx((3.0, 1.0))
    assert math.tan(ang) == pytest.approx(math.tan(math.radians(30)))
    with pytest.raises(ValueError):
        covariance_ellipse([[1.0, 2.0], [2.0, 1.0]])  # indefinite


def test_scatter_ellipse_uses_sample_covariance():
    rng = np.random.default_rng(0)
    x, y = rng.normal(0, 2.0, 400), rng.normal(0, 0.5, 400)
    fig = scatter_with_ellipse(x, y, n_sigma=3)
    from matplotlib.patches import Ellipse
    ell = next(p for p in fig.axes[0].patches if isinstance(p, Ellipse))
    a_exp, b_exp, _ = covariance_ellipse(np.cov(np.vstack([x, y])), 3)
    assert ell.width == pytest.approx(2 * a_exp) and ell.height == pytest.approx(2 * b_exp)


# ------------------------------------------------------------------------- model -------
def test_numbering_and_cross_references():
    sec = Section("a", "A")
    sec.paragraph("See {fig:f2} and {tab:t1} in {sec:b}.")
    sec.figure("one", "<svg></svg>", key="f1")
    sub = sec.subsection("b", "B")
    sub.table("t", ["x"], [[1]], key="t1")
    sub.figure("two", "<svg></svg>", key="f2")
    view = layout(Report("R", sections=[sec]))
    assert view["sections"][0]["blocks"][0]["text"] == "See Figure 2 and Table 1 in Section 1.1."
    assert view["n_figures"] == 2 and view["n_tables"] == 1
    bad = Section("c", "C").paragraph("{fig:nope}")
    with pytest.raises(ValueError):
        layout(Report("R", sections=[bad]))
    dup = Section("d", "D").figure("x", "<svg/>", key="k").figure("y", "<svg/>", key="k")
    with pytest.raises(ValueError):
        layout(Report("R", sections=[dup]))


def test_model_validates_input():
    with pytest.raises(ValueError):
        Section("x", "X", status="broken")
    with pytest.raises(ValueError):
        Section("x", "X", status="failed")          # a failure needs its message
    with pytest.raises(ValueError):
        Section("bad key!", "X")
    with pytest.raises(ValueError):
        Section("x", "X").table("t", ["a", "b"], [[1]])
    with pytest.raises(ValueError):
        Figure("f", "not svg")
    with pytest.raises(ValueError):
        Cell(1, "red")


@pytest.mark.parametrize("value,text", [(None, "–"), (float("nan"), "n/a"),
                                        (float("inf"), "∞"), (True, "yes"), (7, "7"),
                                        (0.52, "0.52"), (-12.345, "−12.35"), (25000.0, "25000"),
                                        (1.5e-5, "1.500e−05"), ("x", "x")])
def test_format_value(value, text):
    assert format_value(value) == text


# ------------------------------------------------------------------------ writing -------
def _small_report(tag="v1"):
    sec = Section("s", f"Section {tag}").paragraph(f"text {tag}")
    return Report(f"Small {tag}", sections=[sec])


def test_write_report_html_and_pdf(tmp_path):
    out = write_report(_small_report(), tmp_path, "small")
    assert out["html"].read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    assert out["pdf"].read_bytes().startswith(b"%PDF-")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["small.html", "small.pdf"]


def test_failure_during_rendering_leaves_previous_files_intact(tmp_path, monkeypatch):
    write_report(_small_report("v1"), tmp_path, "r", formats=("html", "pdf"))
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}

    def boom(*a, **k):
        raise RuntimeError("weasyprint crashed")
    monkeypatch.setattr("rlvstab.reporting.pdf.html_to_pdf", boom)
    with pytest.raises(RuntimeError):
        write_report(_small_report("v2"), tmp_path, "r", formats=("html", "pdf"))
    after = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert after == before            # the html (rendered fine) was not written either


def test_interrupted_write_leaves_no_partial_file(tmp_path, monkeypatch):
    target = tmp_path / "r.html"
    target.write_text("old report")

    def interrupted(src, dst):
        raise KeyboardInterrupt
    monkeypatch.setattr(io_utils.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        io_utils.atomic_write_bytes(target, b"new report, half written")
    assert target.read_text() == "old report"
    assert [p.name for p in tmp_path.iterdir()] == ["r.html"]


def test_written_files_get_the_usual_permissions(tmp_path):
    p = io_utils.atomic_write_bytes(tmp_path / "x.html", b"x")
    mask = os.umask(0)
    os.umask(mask)
    assert (p.stat().st_mode & 0o777) == (0o666 & ~mask)


def test_write_report_rejects_bad_arguments(tmp_path):
    with pytest.raises(ValueError):
        write_report(_small_report(), tmp_path, "r", formats=("docx",))
    with pytest.raises(ValueError):
        write_report(_small_report(), tmp_path, "../r", formats=("html",))


def test_templates_found():
    d = render.templates_dir()
    assert (d / "report.html.j2").is_file() and (d / "style.css").is_file()
    assert render.environment().autoescape("report.html.j2") is True


def test_montecarlo_section_reads_the_summary_json_interval():
    """summary.json gives the Wilson interval as {"low", "high"}; the table shows it."""
    from rlvstab.reporting.sections import montecarlo_section
    mc = synthetic_montecarlo(runs=20)
    mc["summary"]["landed_fraction_ci"] = {"confidence": 0.95, "method": "wilson",
                                           "low": 0.8388, "high": 1.0}
    sec = montecarlo_section(mc)
    assert sec.status == "ok"
    cells = [str(c) for t in sec.content if type(t).__name__ == "Table" for r in t.rows
             for c in r]
    assert any("83.9" in c and "100.0" in c for c in cells)


def test_landing_judged_with_the_mission_files_criteria():
    """The summary and closed-loop tables judge the touchdown with the [landing] limits
    of the mission file, not with numbers of their own."""
    res = _only(synthetic_results(mc_runs=0), "missions", "closed_loop")
    drl = res.inputs.missions["drl"]
    res.inputs.missions["drl"] = dataclasses.replace(drl, landing_vz_max_mps=0.5)
    rep = build_report(res)
    table = next(b for b in rep.section("summary").content
                 if getattr(b, "key", None) == "summary-landing")
    rows = {r[0]: r for r in table.rows}
    assert rows["DRL, perfect attitude"][1].status == "fail"       # |v_z| 0.52 > 0.5
    assert rows["RTLS, perfect attitude"][1].status == "pass"      # |v_z| 1.1 <= 2 (RTLS)
    assert rows["DRL, closed-loop attitude"][1].status == "fail"
    assert "Landing criteria of each mission" in table.caption      # DRL and RTLS differ
    cl = next(b for b in rep.section("closed_loop").content
              if getattr(b, "key", None) == "cl-landing")
    assert cl.rows[0][1].status == "fail" and "0.5 m/s vertical" in cl.notes[0]


def test_flight_quality_table_marks_each_value_above_its_bound():
    """The closed-loop section's flight-quality table (issue 13): every indicator of
    ``indicators["control"]["quality"]`` beside its bound of data/report/flags.toml
    ``[quality]``, marked 'warn' (a finding of the summary) above it and 'pass' at or
    below; the primary effector at its Table-3 authority is shown, not judged."""
    from rlvstab.reporting.sections.closed_loop import report_flags
    bounds = report_flags()["quality"]
    res = _only(synthetic_results(mc_runs=0), "closed_loop")
    cl = res.closed_loop
    cl.indicators["control"]["quality"] = {
        "off_base_first_q_deg": 21.5, "off_base_first_airspeed_deg": 21.5,
        "at_limit_pct": 0.0, "primary_at_authority_pct": 10.4, "saturated_pct": 0.0,
        "limit_reversals": 9, "touchdown_tilt_deg": 5.2, "touchdown_rate_dps": 1.0}
    sec = build_report(res).section("closed_loop")
    table = next(b for b in sec.content if getattr(b, "key", None) == "cl-quality")
    rows = {r[0]: r for r in table.rows}
    assert len(rows) == 8
    status = {label: r[2].status for label, r in rows.items()}
    assert status["Largest angle off base first while Q > 2 kPa"] == "warn"     # 21.5 > 20
    assert status["Largest angle off base first above 30 m/s airspeed"] == "pass"  # <= 30
    assert status["Limit-to-opposite-limit reversals within 1 s"] == "pass"    # 9: < 10
    assert status["Tilt from the pad's vertical at touchdown"] == "warn"        # 5.2 > 5
    assert status["Primary effector at its Table-3 authority (recovery)"] is None
    assert rows["Largest angle off base first while Q > 2 kPa"][3] == \
        f"≤ {bounds['off_base_first_q_max_deg']:g}"
    found = sec.findings()
    assert sum("Largest angle off base first while Q > 2 kPa" in f for f in found) == 1
    assert not any("Table-3 authority" in f for f in found)


def test_mode_labels_follow_the_mode_enum():
    from rlvstab.control.allocation import Mode
    from rlvstab.reporting.sections.closed_loop import MODE_LABELS
    assert sorted(MODE_LABELS) == sorted(int(m) for m in Mode)
    assert MODE_LABELS[int(Mode.TVC)] == "TVC" and MODE_LABELS[int(Mode.OPEN_LOOP)] == "open loop"
    assert MODE_LABELS[int(Mode.FINS_THRUSTERS)] == "fins + thrusters"
    rep = build_report(_only(synthetic_results(mc_runs=0), "closed_loop"))
    table = next(b for b in rep.section("closed_loop").content
                 if getattr(b, "key", None) == "cl-modes-t")
    assert [(r[0], r[1]) for r in table.rows][:2] == [(0, "TVC"), (1, "open loop")]


def test_save_figure_formats_atomic_and_bad_extension(tmp_path):
    from rlvstab.errors import ConfigError
    from rlvstab.reporting.figures import save_figure
    fig = time_history_panels([{"ylabel": "x (m)", "series": [([0, 1, 2], [1, 2, 3], None,
                                                                None)]}])
    heads = {"png": b"\x89PNG", "svg": b"<?xml", "pdf": b"%PDF-"}
    for ext, head in heads.items():
        p = save_figure(fig, tmp_path / "sub" / f"f.{ext}")
        assert p.read_bytes().startswith(head)
    assert (tmp_path / "sub" / "f.svg").read_bytes() == save_figure(
        fig, tmp_path / "g.svg").read_bytes()                       # no date: deterministic
    with pytest.raises(ConfigError, match="--plot"):
        save_figure(fig, tmp_path / "f.jpg")
    assert sorted(p.name for p in (tmp_path / "sub").iterdir()) == ["f.pdf", "f.png", "f.svg"]


def test_summary_status_carries_each_sections_flags():
    """A section whose tables mark a value (a margin below its threshold, a criterion not
    met) is "flagged" in the summary's status table, with the finding; one without marks is
    "ok" (issue 14: the status must agree with the pages)."""
    from rlvstab.reporting.sections.summary import _status_table
    flagged = Section("stability", "Stability")
    flagged.table("Margins", ["Phase", "Min |GM| (dB)", "Min PM (deg)"],
                  [["recovery", Cell(5.237, "fail"), Cell(45.0, "pass")],
                   ["launch", Cell(9.1, "pass"), Cell(50.0, "pass")]])
    clean = Section("trim", "Trim")
    clean.table("Key points", ["Point", "Wind (m/s)"], [["(1)", Cell(16.0, "pass")]])
    summary = Section("summary", "Summary")
    _status_table(summary, [flagged, clean])
    rows = {r[0]: r for r in summary.content[-1].rows}
    assert rows["Stability"][1].status == "fail"
    assert rows["Stability"][1].value.startswith("flagged (1)")
    assert "recovery / Min |GM| (dB): 5.237" in rows["Stability"][2]
    assert rows["Trim"][1].value == "ok" and rows["Trim"][2] == ""
    assert flagged.findings() == ["recovery / Min |GM| (dB): 5.237"]


# ------------------------------------------------------- the typeset PDF read back ------
@pytest.fixture(scope="module")
def typeset(pdf_bytes):
    from fixtures.pdf_checks import read_pages
    return read_pages(pdf_bytes)


def _cell_words(report) -> set:
    """Words (6+ letters, digits, '_', '.') of every table cell of the report."""
    words = set()
    for top in report.sections:
        for sec in top.walk():
            for t in (b for b in sec.content if isinstance(b, Table)):
                for row in t.rows:
                    for c in row:
                        v = c.value if isinstance(c, Cell) else c
                        words |= set(re.findall(r"[A-Za-z][A-Za-z0-9_.]{5,}",
                                                v if isinstance(v, str) else ""))
    return words


def test_pdf_no_word_broken_inside_a_table_cell(report, typeset):
    """Every word of every table cell is on one line of the PDF (no 'trimmabl|e')."""
    text = re.sub(r"[ \t]+", " ", "\n".join(t for t, _ in typeset))
    words = _cell_words(report)
    assert "trimmable" in words                          # the known case is in the tables
    broken = [w for w in words if w not in text]
    assert not broken, broken


def test_pdf_prints_no_absolute_path(typeset):
    from fixtures.pdf_checks import absolute_paths
    text = "\n".join(t for t, _ in typeset)
    assert "rlvstab/data/vehicle/default.toml (package data)" in re.sub(r"\s+", " ", text)
    assert absolute_paths(text) == []


def test_pdf_summary_status_matches_each_sections_flags(report, typeset):
    """The status table says 'flagged (N)' for a section with N marked cells, 'ok' only
    for one with none, and the PDF prints what the model says."""
    summary = report.section("summary")
    status = next(b for b in summary.content if getattr(b, "key", None) == "summary-status")
    rows = {r[0]: r[1].value for r in status.rows}
    text = re.sub(r"\s+", " ", typeset[0][0] + typeset[1][0] + typeset[2][0])
    for sec in report.sections[1:]:
        n = len(sec.findings()) if sec.status == "ok" else 0
        want = f"flagged ({n})" if n else sec.status
        assert rows[sec.title] == want, sec.title
        assert f"{sec.title} {'✗' if n or sec.status == 'failed' else '✓'} {want}" in text \
            or f"{sec.title} {want}" in text, sec.title


def test_pdf_pages_are_filled(report, typeset):
    """No page less than a quarter full (but the last, or before a figure too tall for
    it), and no more pages than the figures and tables can need."""
    from fixtures.pdf_checks import sparse_pages
    assert sparse_pages(typeset) == []
    view = layout(report)
    assert len(typeset) <= 2 + view["n_figures"] + view["n_tables"] // 3


def test_pdf_figures_have_selectable_text(report, typeset):
    """Each figure's axis labels are text in the PDF (SVG text, not glyph outlines or a
    raster image)."""
    text = re.sub(r"\s+", " ", "\n".join(t for t, _ in typeset))
    for fig in _figures(report):
        labels = [html_unescape(s) for s in re.findall(r"<text[^>]*>([^<]{6,})</text>",
                                                       fig.svg)]
        assert labels, fig.caption
        longest = max(labels, key=len).strip()
        assert re.sub(r"\s+", " ", longest) in text, (fig.caption, longest)
