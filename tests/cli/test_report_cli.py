"""``rlvstab report``: stages, progress lines, failed stages -> marked sections + exit 1,
bad input -> one line + exit 2 with nothing written, and a valid PDF on every path."""

from __future__ import annotations

import io
import os
import re
import signal
import subprocess
import sys

import pytest

from rlvstab.cli import main
from rlvstab.errors import ConfigError
from rlvstab.reporting import pipeline
from fixtures.report_results import synthetic_results


@pytest.fixture(autouse=True)
def private_cache(tmp_path, monkeypatch):
    """Each test its own disk cache (the report and its stages are cached)."""
    monkeypatch.setenv("RLVSTAB_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _fake_stages(fail: str | None = None, config_error: bool = False, calls=None):
    """Stages returning synthetic results (no physics); one of them may raise; ``calls``
    collects the names of the stages run."""
    res = synthetic_results(mc_runs=0)

    def make(key, value):
        def run(ctx):
            if calls is not None:
                calls.append(key)
            if key == fail:
                raise RuntimeError(f"synthetic failure in {key}")
            if config_error and key == "inputs":
                raise ConfigError("must be a TOML file", source="--vehicle", value="x.txt")
            return value
        return run
    stages = [pipeline.Stage("inputs", "inputs", make("inputs", res.inputs)),
              pipeline.Stage("drl mission", "missions.drl", make("drl", res.missions["drl"])),
              pipeline.Stage("gains and margins", "gains", make("gains", res.gains)),
              pipeline.Stage("trim", "trim", make("trim", res.trim))]
    return lambda options: stages


def test_failed_stage_gives_marked_section_and_exit_1(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(pipeline, "build_stages", _fake_stages(fail="gains"))
    rc = main(["report", "--format", "html", "--out", str(tmp_path)])
    assert rc == 1
    err = capsys.readouterr().err
    assert "[1/5] inputs ... done in" in err
    assert "[3/5] gains and margins ... FAILED in" in err and "synthetic failure" in err
    assert "[5/5] report (html) ... done in" in err
    html = (tmp_path / "drl-stability.html").read_text(encoding="utf-8")
    block = html[html.index('id="sec-stability"'):]
    block = block[:block.index("</section>")]
    assert 'class="error-box"' in block and "synthetic failure in gains" in block
    assert "Trim" in html and 'id="sec-trim"' in html          # the rest is still there


def test_all_stages_ok_exit_0(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(pipeline, "build_stages", _fake_stages())
    assert main(["report", "--format", "html", "--out", str(tmp_path)]) == 0
    assert "FAILED" not in capsys.readouterr().err


def test_warm_report_is_the_cached_document(tmp_path, monkeypatch, capsys):
    """Same inputs, options and code: the second run computes no stage but the inputs and
    writes the same bytes; a report with a failed stage is never cached."""
    calls = []
    monkeypatch.setattr(pipeline, "build_stages", _fake_stages(calls=calls))
    out1, out2 = tmp_path / "a", tmp_path / "b"
    assert main(["report", "--format", "html", "--out", str(out1)]) == 0
    assert calls == ["inputs", "drl", "gains", "trim"]
    calls.clear()
    capsys.readouterr()
    assert main(["report", "--format", "html", "--out", str(out2)]) == 0
    assert calls == ["inputs"] and "cached" in capsys.readouterr().err
    assert (out1 / "drl-stability.html").read_bytes() == \
        (out2 / "drl-stability.html").read_bytes()
    calls.clear()
    monkeypatch.setattr(pipeline, "build_stages", _fake_stages(fail="gains", calls=calls))
    assert main(["report", "--format", "pdf", "--out", str(out1)]) == 1
    assert main(["report", "--format", "pdf", "--out", str(out1)]) == 1
    assert calls.count("gains") == 2          # the failed report was computed both times


def test_cache_off_computes_every_time(tmp_path, monkeypatch, private_cache):
    calls = []
    monkeypatch.setattr(pipeline, "build_stages", _fake_stages(calls=calls))
    monkeypatch.setenv("RLVSTAB_CACHE", "off")
    for _ in range(2):
        assert main(["report", "--format", "html", "--out", str(tmp_path / "o")]) == 0
    assert calls.count("gains") == 2 and not private_cache.exists()


def test_cached_stage_is_not_recomputed(private_cache):
    from rlvstab.cache import DiskCache
    from fixtures.report_results import synthetic_inputs
    ran = []
    stages = [pipeline.Stage("inputs", "inputs", lambda ctx: synthetic_inputs()),
              pipeline.Stage("trim", "trim", lambda ctx: ran.append(1) or {"t_s": 288.0},
                             cached=True)]
    for _ in range(2):
        ctx = pipeline.PipelineContext(pipeline.ReportOptions(), disk=DiskCache(private_cache))
        pipeline.run_stages(ctx, stages)
        assert ctx.results.trim == {"t_s": 288.0}
    assert len(ran) == 1 and ctx.cache_hits == ["trim"]
    ctx = pipeline.PipelineContext(pipeline.ReportOptions(zeta=0.7),
                                   disk=DiskCache(private_cache))
    pipeline.run_stages(ctx, stages)           # another option: another key
    assert len(ran) == 2 and ctx.cache_hits == []


def test_config_error_is_one_line_exit_2_nothing_written(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(pipeline, "build_stages", _fake_stages(config_error=True))
    out = tmp_path / "out"
    assert main(["report", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("rlvstab report: error: --vehicle") and "TOML" in err[-1]
    assert not out.exists()


@pytest.mark.parametrize("argv", [["--mc-runs", "-1"], ["--mc-runs", "many"], ["--wn", "0"],
                                  ["--zeta", "-1"], ["--format", "docx"],
                                  ["--mission", "mars"]])
def test_bad_flags_exit_2(tmp_path, argv, capsys):
    try:
        rc = main(["report", "--out", str(tmp_path / "o")] + argv)
    except SystemExit as exc:  # argparse choices
        rc = exc.code
    assert rc == 2
    assert "Traceback" not in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_pipeline_imports_no_command():
    """The report pipeline calls its analyses by direct imports, never the CLI commands."""
    import ast
    import inspect
    tree = ast.parse(inspect.getsource(pipeline))
    names = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    names += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    assert not [n for n in names if n.startswith(("rlvstab.commands", "rlvstab.cli"))]
    assert "importlib" not in names


def test_stage_failure_is_a_failure_result_and_the_rest_runs():
    ctx = pipeline.PipelineContext(pipeline.ReportOptions())
    seen = []

    def boom(ctx):
        raise ValueError("no trajectory")
    stages = [pipeline.Stage("a", "gains", boom),
              pipeline.Stage("b", "missions.drl", lambda ctx: "flight")]
    failures = pipeline.run_stages(ctx, stages, on_end=lambda st, dt, f: seen.append((st.name, f)))
    assert list(failures) == ["a"] and "ValueError: no trajectory" in failures["a"].error
    assert ctx.results.gains is failures["a"] and ctx.results.missions == {"drl": "flight"}
    assert [n for n, _ in seen] == ["a", "b"] and seen[1][1] is None


@pytest.mark.slow
def test_real_command_writes_valid_pdf(tmp_path, shared_cache_dir):
    """The installed command end to end (whatever analyses exist now): a valid PDF, exit 0
    when every stage ran, 1 when some are still failing or not available.  The flights
    come from the session's command-line cache where other tests stored them
    (tests/cli/conftest.py); the report document itself is not cached there yet."""
    from pypdf import PdfReader
    p = subprocess.Popen([sys.executable, "-m", "rlvstab", "report", "--format", "pdf",
                          "--out", str(tmp_path)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True,
                         env=dict(os.environ, RLVSTAB_CACHE=str(shared_cache_dir)))
    try:
        out, err = p.communicate(timeout=600)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)  # the command and any worker it started
        p.communicate()
        pytest.fail("rlvstab report took more than 600 s (a hang guard; its speed is "
                    "measured by benchmarks/bench_report.py)")
    proc = subprocess.CompletedProcess(p.args, p.returncode, out, err)
    assert proc.returncode in (0, 1), proc.stderr
    assert "Traceback" not in proc.stderr
    pdf = tmp_path / "drl-stability.pdf"
    reader = PdfReader(io.BytesIO(pdf.read_bytes()))
    text = "\n".join(p.extract_text() for p in reader.pages)
    assert len(reader.pages) >= 3
    assert "Summary" in text and "Configuration" in text
    if proc.returncode == 1:
        assert "failed" in proc.stderr and "This analysis failed" in text
    # the default report as a reader gets it (issue 14): no path of this machine, no page
    # left mostly empty, figure text selectable, the known words whole, one Table 4
    from fixtures.pdf_checks import absolute_paths, read_pages, sparse_pages
    pages = read_pages(pdf.read_bytes())
    assert absolute_paths(text) == []
    assert sparse_pages(pages) == []
    assert text.count("Time t (s)") >= 5
    flat = re.sub(r"\s+", " ", text)
    assert "trimmabl e" not in flat and "boostback_th rust" not in flat
    assert flat.count("Nominal launch and recovery performance indicators") == 1
    assert "Table 4: nominal launch and recovery indicators" not in flat  # not repeated


def test_unreadable_vehicle_file_exit_2(tmp_path, capsys):
    bad = tmp_path / "vehicle.toml"
    bad.write_text("this is = = not toml")
    out = tmp_path / "out"
    assert main(["report", "--vehicle", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "rlvstab report: error:" in err and "Traceback" not in err
    assert not out.exists()


def test_validation_blocks_become_appendix_groups():
    from fixtures.report_results import Block

    from rlvstab.reporting.results import ValidationTables
    from rlvstab.reporting.sections import validation_section
    data = ValidationTables({"launch": Block("launch", "Launch facts", ["q", "paper"],
                                             [["max Q, kPa", 53.0]], ["note"]),
                             "winds": RuntimeError("crashed")}, skipped=("montecarlo",))
    sec = validation_section(data)
    assert sec.status == "failed" and "winds: RuntimeError: crashed" in sec.error
    assert any("montecarlo" in getattr(b, "text", "") for b in sec.content)
    subs = [s for s in sec.walk()][1:]
    assert [s.status for s in subs] == ["ok", "failed"]
    table = subs[0].content[0]
    assert table.rows == (("max Q, kPa", 53.0),) and table.notes == ("note",)
