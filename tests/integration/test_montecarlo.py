"""Monte-Carlo machinery: seeding contract, reproducibility across executors, streaming,
resume after interruption, recorded failures, and refusal of bad input (issue 7)."""

from __future__ import annotations

import io
import math
import json
import os
import re
import sys
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fixtures"))  # mc_fake_physics
import mc_fake_physics as fp  # noqa: E402

import rlvstab.campaign as mc  # noqa: E402
from rlvstab.campaign import Campaign, Dispersion, load_campaign, run_campaign  # noqa: E402
from rlvstab.campaign.progress import format_duration  # noqa: E402
from rlvstab.campaign.report_data import report_data  # noqa: E402
from rlvstab.campaign.seeding import run_seed_sequence  # noqa: E402
from rlvstab.campaign.store import DirLock  # noqa: E402
from rlvstab.errors import ConfigError  # noqa: E402


def _sorted_lines(out_dir: Path) -> list[str]:
    lines = (out_dir / mc.RUNS_FILE).read_text().splitlines()
    return sorted(lines, key=lambda line: json.loads(line)["run"])


def _summary(out_dir: Path) -> dict:
    return json.loads((out_dir / mc.SUMMARY_FILE).read_text())


# ------------------------------------------------------------------ seeding contract
@pytest.mark.parametrize("seed", [0, 1, 123456789])
def test_spawn_key_equals_kth_spawned_child(seed):
    """SeedSequence(seed, spawn_key=(k,)) is SeedSequence(seed).spawn(runs)[k]."""
    children = np.random.SeedSequence(seed).spawn(50)
    for k in (0, 1, 17, 49):
        direct = run_seed_sequence(seed, k)
        assert np.array_equal(direct.generate_state(8), children[k].generate_state(8))
        a = np.random.default_rng(direct).random(5)
        b = np.random.default_rng(children[k]).random(5)
        assert np.array_equal(a, b)


def test_run_inputs_depend_only_on_seed_and_index():
    small, big = Campaign(runs=10, seed=7), Campaign(runs=1000, seed=7)
    for k in range(10):
        assert mc.run_inputs(small, k) == mc.run_inputs(big, k)
    expected = int(np.random.default_rng(np.random.SeedSequence(7).spawn(10)[3])
                   .integers(0, 2 ** 32))
    assert mc.run_inputs(small, 3)["wind_seed"] == expected
    seeds = {mc.run_inputs(big, k)["wind_seed"] for k in range(1000)}
    assert len(seeds) == 1000
    other = Campaign(runs=10, seed=8)
    assert mc.run_inputs(other, 3)["wind_seed"] != expected


def test_dispersion_distributions_have_the_stated_moments():
    disps = (Dispersion("isp_s", 282.0, 2.0, "normal"),
             Dispersion("dry_mass_kg", 2750.0, 30.0, "uniform"),
             Dispersion("mu_alpha_scale", 1.0, 0.1, "lognormal"),
             Dispersion("dry_cg_m", 4.6, 0.0, "normal"))
    c = Campaign(runs=4000, seed=3, dispersions=disps)
    vals = [mc.run_inputs(c, k)["dispersions"] for k in range(c.runs)]
    assert all("dry_cg_m" not in v for v in vals)  # sigma 0: off, not passed
    isp = np.array([v["isp_s"] for v in vals])
    dry = np.array([v["dry_mass_kg"] for v in vals])
    mua = np.array([v["mu_alpha_scale"] for v in vals])
    tol = 4.0 / np.sqrt(c.runs)  # ~4 standard errors, relative to sigma
    assert abs(isp.mean() - 282.0) < tol * 2.0
    assert abs(isp.std() / 2.0 - 1.0) < 0.05
    assert dry.min() >= 2750.0 - 30.0 * np.sqrt(3) and dry.max() <= 2750.0 + 30.0 * np.sqrt(3)
    assert abs(dry.std() / 30.0 - 1.0) < 0.05  # sigma is the uniform's standard deviation
    assert abs(np.median(np.log(mua))) < tol * 0.1 * 1.3  # nominal = median
    assert abs(np.log(mua).std() / 0.1 - 1.0) < 0.05


def test_switching_a_dispersion_on_leaves_the_other_draws_unchanged():
    base = (Dispersion("isp_s", 282.0, 1.0), Dispersion("dry_mass_kg", 2750.0, 0.0))
    more = (Dispersion("isp_s", 282.0, 1.0), Dispersion("dry_mass_kg", 2750.0, 25.0))
    a, b = Campaign(runs=20, dispersions=base), Campaign(runs=20, dispersions=more)
    for k in range(20):
        ia, ib = mc.run_inputs(a, k), mc.run_inputs(b, k)
        assert ia["wind_seed"] == ib["wind_seed"]
        assert ia["dispersions"]["isp_s"] == ib["dispersions"]["isp_s"]
        assert "dry_mass_kg" not in ia["dispersions"] and "dry_mass_kg" in ib["dispersions"]


# ------------------------------------------------------------------ definition
def test_default_campaign_file_is_the_paper_campaign():
    c = load_campaign()
    assert (c.mission, c.attitude, c.wind, c.runs, c.seed) == ("drl", "perfect", "severe", 1000, 1)
    assert c.threshold_speed_mps == 3.5
    names = {d.name for d in c.dispersions}
    assert {"mu_alpha_scale", "mu_f_scale", "propellant_mass_scale", "dry_mass_kg",
            "dry_cg_m", "isp_s"} <= names
    assert all(not d.active for d in c.dispersions)  # the paper disperses the wind only
    assert mc.run_inputs(c, 0)["dispersions"] == {}


def test_definition_hash_identifies_the_campaign():
    a = Campaign(runs=10)
    assert a.definition_hash() == Campaign(runs=10).definition_hash()
    assert Campaign.from_dict(json.loads(json.dumps(a.to_dict()))).definition_hash() == \
        a.definition_hash()
    variants = [a.replace(runs=11), a.replace(seed=2), a.replace(wind="light"),
                a.replace(mission="rtls"), a.replace(threshold_speed_mps=3.0),
                a.replace(dispersions=(Dispersion("isp_s", 282.0, 1.0),))]
    hashes = {v.definition_hash() for v in variants} | {a.definition_hash()}
    assert len(hashes) == len(variants) + 1


@pytest.mark.parametrize("field,value,allowed", [
    ("runs", 0, ">= 1"), ("runs", 2.5, ">= 1"), ("wind", "hurricane", "severe"),
    ("mission", "mars", "rtls"), ("attitude", "wobbly", "closed-loop"), ("seed", -1, ">= 0")])
def test_bad_campaign_values_name_flag_value_and_allowed(field, value, allowed):
    with pytest.raises(ConfigError) as err:
        load_campaign(None, {field: (value, f"--{field}")})
    msg = str(err.value)
    assert msg.startswith(f"--{field}: ") and repr(value) in msg and allowed in msg


@pytest.mark.parametrize("text, message", [
    ('[campaign]\nwind = "gale"\n', r"c\.toml: campaign\.wind: 'gale' is not allowed"),
    ('[campaign]\nrunz = 3\n', r"campaign\.runz.*allowed: mission"),
    ('[dispersions.isp_s]\nnominal = 282.0\nsigma = -1.0\n', r"dispersions\.isp_s\.sigma"),
    ('[dispersions.warp_factor]\nnominal = 1.0\n', r"unknown dispersion 'warp_factor'"),
])
def test_bad_campaign_file_names_file_and_key(tmp_path, text, message):
    p = tmp_path / "c.toml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_campaign(p)


def test_campaign_file_values_and_flag_overrides(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text('[campaign]\nruns = 12\nseed = 4\n[dispersions.isp_s]\nnominal = 280.0\n'
                 'sigma = 1.5\ndistribution = "uniform"\n')
    c = load_campaign(p, {"runs": (None, "--runs"), "seed": (9, "--seed")})
    assert (c.runs, c.seed, c.dispersions) == (12, 9, (Dispersion("isp_s", 280.0, 1.5, "uniform"),))


# ------------------------------------------------------------------ reproducibility
def test_identical_runs_serial_two_workers_and_dask(tmp_path):
    distributed = pytest.importorskip("distributed")
    c = Campaign(runs=40, seed=11)
    run_campaign(c, fp.fake_run_one, tmp_path / "serial", workers=1, progress=False)
    run_campaign(c, fp.fake_run_one, tmp_path / "pool", workers=2, progress=False)
    with distributed.LocalCluster(processes=False, n_workers=2, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        run_campaign(c, fp.fake_run_one, tmp_path / "dask", scheduler=cluster.scheduler_address,
                     progress=False)
    ref = _sorted_lines(tmp_path / "serial")
    assert len(ref) == 40 and [json.loads(x)["run"] for x in ref] == list(range(40))
    assert _sorted_lines(tmp_path / "pool") == ref
    assert _sorted_lines(tmp_path / "dask") == ref
    serial = _summary(tmp_path / "serial")
    assert _summary(tmp_path / "pool") == serial == _summary(tmp_path / "dask")


def test_each_record_stores_seed_and_every_sampled_input(tmp_path):
    c = Campaign(runs=5, seed=5, dispersions=(Dispersion("isp_s", 282.0, 3.0),))
    res = run_campaign(c, fp.fake_run_one, tmp_path, workers=1, progress=False)
    for rec in res.records:
        k = rec["run"]
        assert rec["seed"] == {"entropy": 5, "spawn_key": [k]}
        assert rec["inputs"] == mc.run_inputs(c, k)
        assert rec["error"] is None
        # down-sampled to trajectory_points, first and last point kept
        assert len(rec["trajectory"]["z_m"]) == c.trajectory_points
        assert rec["trajectory"]["z_m"][0] == 2000.0 and rec["trajectory"]["z_m"][-1] == 0.0
    # a physical fact of the fake: x carries 0.01 m per second of Isp offset
    full = fp.fake_run_one(mc.run_inputs(c, 2))
    assert res.records[2]["touchdown"] == full["touchdown"]


# ------------------------------------------------------------------ failures and crashes
def test_failed_runs_are_recorded_results(tmp_path):
    res = run_campaign(Campaign(runs=30), fp.flaky_run_one, tmp_path, workers=2, progress=False)
    failed = [r for r in res.records if r["error"]]
    assert sorted(r["run"] for r in failed) == [3, 7, 13, 17, 23, 27]
    assert all(r["landed"] is False and "RuntimeError: diverged" in r["error"] for r in failed)
    assert res.summary["failed"] == 6 and res.summary["runs"] == 30
    assert res.summary["touchdown_runs"] == 24


def test_a_crashed_worker_process_is_a_recorded_result(tmp_path):
    c = Campaign(runs=16)
    res = run_campaign(c, fp.crashing_run_one, tmp_path, workers=2, progress=False)
    assert [r["run"] for r in res.records] == list(range(16))
    bad = [r for r in res.records if r["error"]]
    assert [r["run"] for r in bad] == [5] and "worker process died" in bad[0]["error"]
    ref = fp.fake_run_one(mc.run_inputs(c, 6))
    assert res.records[6]["touchdown"] == ref["touchdown"]


# ------------------------------------------------------------------ interruption and resume
@pytest.mark.parametrize("workers", [1, 2])
def test_interrupted_campaign_resumes_to_the_uninterrupted_summary(tmp_path, monkeypatch, workers):
    c = Campaign(runs=30, seed=2)
    run_campaign(c, fp.fake_run_one, tmp_path / "ref", workers=1, progress=False)
    monkeypatch.setenv("RLVSTAB_FAKE_INTERRUPT_AT", "12")
    out = tmp_path / "cut"
    with pytest.raises(KeyboardInterrupt):
        run_campaign(c, fp.interrupting_run_one, out, workers=workers, progress=False)
    text = (out / mc.RUNS_FILE).read_text()
    assert text.endswith("\n")
    done = [json.loads(x)["run"] for x in text.splitlines()]  # every line is complete JSON
    assert 12 not in done and 0 < len(done) < 30
    assert not (out / mc.SUMMARY_FILE).exists()
    monkeypatch.delenv("RLVSTAB_FAKE_INTERRUPT_AT")
    res = run_campaign(c, fp.fake_run_one, out, workers=workers, resume=True, progress=False)
    assert res.resumed == len(done) and res.executed == 30 - len(done)
    assert _sorted_lines(out) == _sorted_lines(tmp_path / "ref")
    assert _summary(out) == _summary(tmp_path / "ref")


def test_truncated_last_line_is_dropped_and_the_file_rewritten(tmp_path):
    c = Campaign(runs=12, seed=4)
    ref = tmp_path / "ref"
    run_campaign(c, fp.fake_run_one, ref, workers=1, progress=False)
    out = tmp_path / "cut"
    out.mkdir()
    (out / mc.CAMPAIGN_FILE).write_bytes((ref / mc.CAMPAIGN_FILE).read_bytes())
    lines = (ref / mc.RUNS_FILE).read_text().splitlines(keepends=True)
    (out / mc.RUNS_FILE).write_text("".join(lines[:5]) + lines[5][: len(lines[5]) // 2])
    records, truncated = mc.read_runs(out / mc.RUNS_FILE)
    assert truncated and sorted(records) == [0, 1, 2, 3, 4]
    res = run_campaign(c, fp.fake_run_one, out, workers=1, resume=True, progress=False)
    assert res.resumed == 5 and res.executed == 7
    assert (out / mc.RUNS_FILE).read_text() == (ref / mc.RUNS_FILE).read_text()
    assert _summary(out) == _summary(ref)


def test_corrupt_line_inside_the_file_is_refused(tmp_path):
    p = tmp_path / mc.RUNS_FILE
    p.write_text('{"run": 0}\nnot json\n{"run": 2}\n')
    with pytest.raises(ConfigError, match="line 2"):
        mc.read_runs(p)


# ------------------------------------------------------------------ refusing bad --out
def test_out_holding_another_campaign_is_refused_and_untouched(tmp_path):
    run_campaign(Campaign(runs=4), fp.fake_run_one, tmp_path, workers=1, progress=False)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    for resume in (False, True):
        with pytest.raises(ConfigError, match=r"--out: .*different campaign \(runs 4 -> 5\)"):
            run_campaign(Campaign(runs=5), fp.fake_run_one, tmp_path, workers=1,
                         resume=resume, progress=False)
    with pytest.raises(ConfigError, match="already holds this campaign .*--resume"):
        run_campaign(Campaign(runs=4), fp.fake_run_one, tmp_path, workers=1, progress=False)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_unreachable_scheduler_fails_fast_and_writes_nothing(tmp_path):
    pytest.importorskip("distributed")
    out = tmp_path / "never"
    t0 = time.monotonic()
    with pytest.raises(ConfigError, match=r"--scheduler: cannot connect .*tcp://127\.0\.0\.1:1"):
        run_campaign(Campaign(runs=3), fp.fake_run_one, out, scheduler="tcp://127.0.0.1:1",
                     scheduler_timeout_s=2.0, progress=False)
    assert time.monotonic() - t0 < 6.0
    assert not out.exists()


def test_bad_workers_and_unpicklable_run_function(tmp_path):
    with pytest.raises(ConfigError, match="--workers"):
        run_campaign(Campaign(runs=2), fp.fake_run_one, tmp_path / "a", workers=0)
    local = lambda inputs: fp.fake_run_one(inputs)  # noqa: E731
    with pytest.raises(ConfigError, match="picklable"):
        run_campaign(Campaign(runs=4), local, tmp_path / "b", workers=2, progress=False)
    assert not (tmp_path / "b").exists()
    res = run_campaign(Campaign(runs=2), local, tmp_path / "c", workers=1, progress=False)
    assert res.executed == 2  # in-process runs need no pickling
    with pytest.raises(ConfigError, match="--run-function"):
        run_campaign(Campaign(runs=2), "no_such_module_xyz:f", tmp_path / "d")


# ------------------------------------------------------------------ progress
def test_progress_lines_when_not_a_terminal(tmp_path):
    stream = io.StringIO()
    run_campaign(Campaign(runs=6), fp.fake_run_one, tmp_path, workers=1, progress=True,
                 progress_stream=stream, progress_interval_s=0.0)
    lines = stream.getvalue().splitlines()
    pat = re.compile(r"^montecarlo: (\d+)/6 runs, \d+\.\d runs/s, "
                     r"ETA (\d+ s|\d+ min( \d\d s)?|\?)$")
    assert lines and all(pat.match(x) for x in lines)
    assert pat.match(lines[-1]).group(1) == "6"
    assert format_duration(172) == "2 min 52 s" and format_duration(45) == "45 s"
    assert format_duration(3720) == "1 h 02 min"


def test_vehicle_in_the_campaign_file_is_relative_to_the_file(tmp_path):
    sub = tmp_path / "cfg"
    sub.mkdir()
    (sub / "c.toml").write_text('[campaign]\nvehicle = "veh.toml"\nruns = 2\n')
    c = load_campaign(sub / "c.toml")
    assert c.vehicle_path == str((sub / "veh.toml").resolve())
    assert mc.run_inputs(c, 1)["vehicle_path"] == c.vehicle_path
    flagged = load_campaign(sub / "c.toml", {"vehicle_path": ("/other.toml", "--vehicle")})
    assert flagged.vehicle_path == "/other.toml"
    assert flagged.definition_hash() != c.definition_hash()


def test_default_run_function_honours_the_run_one_contract(tmp_path):
    """The mission physics (``run_one=None``: rlvstab.campaign.run, loaded once)."""
    c = Campaign(runs=2, seed=1, wind="severe")
    res = run_campaign(c, None, tmp_path, workers=1, progress=False)
    for rec in res.records:
        assert rec["error"] is None, rec["error"]
        assert isinstance(rec["landed"], bool)
        ind = rec["indicators"]
        assert set(ind) >= {"mission", "attitude", "wind", "seed", "landed", "launch",
                            "recovery", "events"}
        assert set(ind["recovery"]) >= {"propellant_burnt_pct", "max_q_kpa",
                                        "max_heat_flux_kw_m2", "touchdown_vz_mps",
                                        "touchdown_vxy_mps", "touchdown_rxy_m",
                                        "propellant_margin_pct"}
        td = rec["touchdown"]
        assert len(td["r_xy_m"]) == 2 and {"v_z_mps", "v_xy_mps"} <= set(td)
        assert math.hypot(*td["r_xy_m"]) == pytest.approx(ind["recovery"]["touchdown_rxy_m"],
                                                          rel=1e-6, abs=1e-9)
        tr = rec["trajectory"]
        assert {"t_s", "x_m", "y_m", "z_m"} <= set(tr)
        assert 2 <= len(tr["t_s"]) <= c.trajectory_points
    # the wind seed drives the gusts: two runs, two different touchdowns
    assert res.records[0]["touchdown"] != res.records[1]["touchdown"]


def test_retry_failed_reruns_only_the_failed_runs(tmp_path):
    c = Campaign(runs=20, seed=6)
    run_campaign(c, fp.fake_run_one, tmp_path / "ref", workers=1, progress=False)
    out = tmp_path / "mc"
    first = run_campaign(c, fp.flaky_run_one, out, workers=1, progress=False)
    assert first.failed == 4
    with pytest.raises(ConfigError, match="--retry-failed"):
        run_campaign(c, fp.fake_run_one, out, workers=1, retry_failed=True, progress=False)
    again = run_campaign(c, fp.fake_run_one, out, workers=1, resume=True, retry_failed=True,
                         progress=False)
    assert (again.resumed, again.executed, again.failed) == (16, 4, 0)
    assert _sorted_lines(out) == _sorted_lines(tmp_path / "ref")
    assert _summary(out) == _summary(tmp_path / "ref")


def test_a_directory_in_use_by_another_campaign_process_is_refused(tmp_path):
    import threading
    out = tmp_path / "mc"
    held = DirLock(out, 0.0)
    held.acquire()  # what another process running this campaign holds
    try:
        busy = rf"in use by another campaign process \(pid {os.getpid()}\)"
        with pytest.raises(ConfigError, match=busy):
            run_campaign(Campaign(runs=3), fp.fake_run_one, out, workers=1, progress=False)
        assert not (out / mc.RUNS_FILE).exists() and not (out / mc.CAMPAIGN_FILE).exists()
        threading.Timer(0.3, held.release).start()
        res = run_campaign(Campaign(runs=3), fp.fake_run_one, out, workers=1, progress=False,
                           lock_timeout_s=10.0)  # waits for the other process to end
        assert res.executed == 3
    finally:
        held.release()


def test_dispersion_draws_are_independent_of_file_order_and_of_the_others():
    a = (Dispersion("isp_s", 282.0, 1.0), Dispersion("dry_mass_kg", 2750.0, 25.0, "uniform"))
    ca, cb = Campaign(runs=8, seed=4, dispersions=a), Campaign(runs=8, seed=4,
                                                               dispersions=a[::-1])
    assert ca.definition_hash() == cb.definition_hash()
    j = list(mc.KNOWN_DISPERSIONS).index("isp_s")
    for k in range(8):
        assert mc.run_inputs(ca, k) == mc.run_inputs(cb, k)
        # child 1 + j of run k's sequence, i.e. SeedSequence(seed).spawn(runs)[k].spawn(..)[1 + j]
        ss = np.random.SeedSequence(4).spawn(8)[k].spawn(2 + j)[1 + j]
        z = np.random.default_rng(ss).standard_normal()
        assert mc.run_inputs(ca, k)["dispersions"]["isp_s"] == pytest.approx(282.0 + z)


def test_dispersions_that_are_off_do_not_change_the_campaign_identity():
    assert load_campaign().definition_hash() == Campaign().definition_hash()
    off = Campaign(runs=5, dispersions=(Dispersion("isp_s", 300.0, 0.0),))
    assert off.definition_hash() == Campaign(runs=5).definition_hash()
    assert [mc.run_inputs(off, k) for k in range(5)] == \
        [mc.run_inputs(Campaign(runs=5), k) for k in range(5)]


def test_report_data_runs_then_reuses_the_campaign(tmp_path):
    first = report_data(None, runs=6, seed=2, out_dir=tmp_path, run_one=fp.fake_run_one,
                           workers=1, progress=False)
    assert first["summary"]["runs"] == 6 and first["summary"]["seed"] == 2
    rec = first["runs"][3]
    assert rec["run"] == 3 and rec["landing"]["altitude_m"] == rec["trajectory"]["z_m"]
    assert rec["landing"]["r_r_x_m"][-1] == pytest.approx(rec["touchdown"]["r_xy_m"][0])
    again = report_data(None, runs=6, seed=2, out_dir=tmp_path, run_one=fp.fake_run_one,
                           workers=1, progress=False)
    assert again["summary"] == first["summary"]
    assert len((tmp_path / mc.RUNS_FILE).read_text().splitlines()) == 6  # nothing flown twice


def test_report_campaign_runs_inside_the_report_folder(tmp_path, monkeypatch):
    """``rlvstab report --out DIR --mc-runs N`` keeps its campaign under DIR (issue 14)."""
    from rlvstab.campaign.report_data import report_data
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "my-report"
    data = report_data(None, runs=2, run_one=fp.fake_run_one, parent_dir=out, workers=1,
                       progress=False)
    assert Path(data["out_dir"]).parent == out
    assert len(data["runs"]) == 2
    assert not (tmp_path / "reports").exists()
