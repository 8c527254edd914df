"""``rlvstab montecarlo``: files written, bad input as one line with exit 2, and a campaign
killed mid-way (SIGKILL, SIGINT, SIGTERM) that resumes to the uninterrupted summary."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS / "fixtures"))  # mc_fake_physics, for in-process runs

from fixtures.mc_cli import FAKE, run_montecarlo as _cli  # noqa: E402
from fixtures.mc_cli import mc_env as _env  # noqa: E402
from rlvstab.cli import main  # noqa: E402


def test_campaign_writes_runs_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "mc"
    rc = main(["montecarlo", "--runs", "25", "--seed", "3", "--workers", "1", "--out", str(out),
               "--quiet", *FAKE])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    for key in ("runs", "landed", "landed_fraction", "touchdown_rxy_3sigma_m",
                "touchdown_speed_above_3p5_fraction", "seed"):
        assert key in s
    assert (s["runs"], s["seed"], s["mission"], s["wind"]) == (25, 3, "drl", "severe")
    lines = (out / "runs.jsonl").read_text().splitlines()
    assert sorted(json.loads(x)["run"] for x in lines) == list(range(25))
    meta = json.loads((out / "campaign.json").read_text())
    assert meta["definition"]["runs"] == 25 and len(meta["definition_hash"]) == 64
    for name in ("mc_landing_trajectories", "mc_touchdown_dispersion", "mc_touchdown_speed"):
        assert (out / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert "<svg" in (out / f"{name}.svg").read_text()[:500]
    text = capsys.readouterr().out
    assert "landed" in text and "3-sigma" in text


def test_vehicle_path_reaches_the_run_inputs(tmp_path):
    from rlvstab.config.loader import default_vehicle_path
    veh = default_vehicle_path()  # a valid vehicle file: it is loaded before any run
    out = tmp_path / "mc"
    assert main(["montecarlo", "--runs", "2", "--workers", "1", "--out", str(out), "--quiet",
                 "--no-figures", "--vehicle", str(veh), *FAKE]) == 0
    rec = json.loads((out / "runs.jsonl").read_text().splitlines()[0])
    assert rec["inputs"]["vehicle_path"] == str(veh.resolve())


@pytest.mark.parametrize("args,needle", [
    (["--runs", "0"], "--runs: value 0 out of range; allowed: an integer >= 1"),
    (["--wind", "hurricane"], "--wind: 'hurricane' is not allowed; allowed: none, light"),
    (["--mission", "mars"], "--mission: 'mars' is not allowed; allowed: drl, rtls"),
    (["--workers", "0"], "--workers"),
    (["--vehicle", "/no/such/vehicle.toml"], "--vehicle: vehicle file not found"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, args, needle):
    out = tmp_path / "mc"
    rc = main(["montecarlo", "--out", str(out), "--quiet", *FAKE, *args])
    err = capsys.readouterr().err
    assert rc == 2 and needle in err and err.strip().count("\n") == 0
    assert not out.exists()


def test_unreachable_scheduler_clear_message_within_seconds(tmp_path):
    out = tmp_path / "mc"
    t0 = time.monotonic()
    proc = _cli("--runs", "3", "--scheduler", "tcp://127.0.0.1:1", "--scheduler-timeout", "2",
                "--out", str(out), *FAKE)
    assert time.monotonic() - t0 < 8.0
    assert proc.returncode == 2
    assert "--scheduler: cannot connect to the Dask scheduler" in proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and "Traceback" not in proc.stderr
    assert not out.exists()


def test_out_with_a_different_campaign_is_refused(tmp_path, capsys):
    out = tmp_path / "mc"
    base = ["montecarlo", "--out", str(out), "--quiet", "--no-figures", "--workers", "1", *FAKE]
    assert main(base + ["--runs", "5"]) == 0
    before = (out / "runs.jsonl").read_bytes()
    capsys.readouterr()
    for extra in (["--runs", "6"], ["--runs", "6", "--resume"], ["--runs", "5", "--wind", "light",
                                                                  "--resume"]):
        assert main(base + extra) == 2
        err = capsys.readouterr().err
        assert "--out:" in err and "different campaign" in err
    assert main(base + ["--runs", "5"]) == 2
    assert "pass --resume" in capsys.readouterr().err
    assert (out / "runs.jsonl").read_bytes() == before
    assert main(base + ["--runs", "5", "--resume"]) == 0  # same definition: allowed, no-op
    assert (out / "runs.jsonl").read_bytes() == before


def _default_sigint():
    """Give the child the default SIGINT disposition: a CI job started in the background
    of a non-interactive shell inherits SIGINT ignored, and Python then installs no
    KeyboardInterrupt handler (the test would not be testing Ctrl-C)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start_and_wait(out: Path, n_lines: int, *args):
    proc = subprocess.Popen([sys.executable, "-m", "rlvstab", "montecarlo", "--runs", "60",
                             "--seed", "5", "--out", str(out), "--no-figures", "--quiet",
                             *FAKE, *args], env=_env(RLVSTAB_FAKE_SLEEP_S="0.2"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, preexec_fn=_default_sigint)
    runs = out / "runs.jsonl"
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        if runs.exists() and runs.read_bytes().count(b"\n") >= n_lines:
            return proc
        if proc.poll() is not None:
            break
        time.sleep(0.01)
    proc.kill()
    pytest.fail(f"campaign did not reach {n_lines} runs: {proc.communicate()}")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT, signal.SIGTERM])
def test_killed_campaign_resumes_to_the_uninterrupted_summary(tmp_path, sig):
    ref, out = tmp_path / "ref", tmp_path / "cut"
    common = ["--runs", "60", "--seed", "5", "--no-figures", "--quiet", *FAKE]
    assert main(["montecarlo", "--out", str(ref), "--workers", "1", *common]) == 0
    proc = _start_and_wait(out, 10, "--workers", "2")
    os.killpg(proc.pid, sig)  # the whole group we started: parent and its workers
    _, err = proc.communicate(timeout=30)
    lock = out / "montecarlo.lock"
    if sig == signal.SIGINT:
        assert proc.returncode == 130 and "interrupted" in err.decode()
    elif sig == signal.SIGTERM:
        assert proc.returncode == 143 and "terminated" in err.decode()
    else:
        assert proc.returncode == -signal.SIGKILL
    assert lock.exists() == (sig == signal.SIGKILL)  # removed unless the run was killed
    text = (out / "runs.jsonl").read_text()
    done = len(text.splitlines())
    assert 10 <= done < 60 and not (out / "summary.json").exists()
    proc = _cli("--out", str(out), "--resume", "--workers", "2", *common)
    assert proc.returncode == 0, proc.stderr
    assert "resumed" in proc.stdout
    assert ("taking over the stale lock" in proc.stderr) == (sig == signal.SIGKILL)
    assert not lock.exists()
    assert (json.loads((out / "summary.json").read_text())
            == json.loads((ref / "summary.json").read_text()))
    key = lambda line: json.loads(line)["run"]  # noqa: E731
    assert (sorted((out / "runs.jsonl").read_text().splitlines(), key=key)
            == sorted((ref / "runs.jsonl").read_text().splitlines(), key=key))


def test_campaign_file_with_dispersions_and_flag_overrides(tmp_path):
    camp = tmp_path / "c.toml"
    camp.write_text('[campaign]\nruns = 4\nseed = 2\nwind = "light"\n'
                    '[dispersions.isp_s]\nnominal = 282.0\nsigma = 1.5\n'
                    '[dispersions.dry_mass_kg]\nnominal = 2750.0\nsigma = 0.0\n')
    out = tmp_path / "mc"
    assert main(["montecarlo", "--campaign", str(camp), "--seed", "3", "--workers", "1",
                 "--out", str(out), "--quiet", "--no-figures", *FAKE]) == 0
    meta = json.loads((out / "campaign.json").read_text())["definition"]
    assert (meta["runs"], meta["seed"], meta["wind"]) == (4, 3, "light")  # flag beats file
    recs = [json.loads(x) for x in (out / "runs.jsonl").read_text().splitlines()]
    assert all(set(r["inputs"]["dispersions"]) == {"isp_s"} for r in recs)
    assert len({r["inputs"]["dispersions"]["isp_s"] for r in recs}) == 4
    bad = tmp_path / "bad.toml"
    bad.write_text('[campaign]\nruns = 0\n')
    assert main(["montecarlo", "--campaign", str(bad), "--out", str(tmp_path / "x"), *FAKE]) == 2


def test_workers_end_when_the_parent_is_killed(tmp_path):
    out = tmp_path / "cut"
    proc = _start_and_wait(out, 5, "--workers", "2")
    os.kill(proc.pid, signal.SIGKILL)  # the parent only: its workers must not be orphaned
    proc.communicate(timeout=30)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.killpg(proc.pid, 0)  # anything left of the group we started?
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail("worker processes survived their parent")
    # and the directory lock died with them: the campaign resumes at once
    res = _cli("--runs", "60", "--seed", "5", "--out", str(out), "--resume", "--workers", "2",
               "--no-figures", "--quiet", *FAKE)
    assert res.returncode == 0, res.stderr


@pytest.mark.parametrize("cache", ["folder", "off"])
def test_the_nominal_setup_goes_through_the_disk_cache(tmp_path, monkeypatch, cache):
    """The campaign's memo keeps the persisted kinds (pad, convex first plan, iterated
    schedule) in ``$RLVSTAB_CACHE`` like ``simulate`` and ``report``: a later campaign of
    the same inputs reads them instead of searching again; ``off`` keeps them in memory.
    The closed loop's schedule is designed through the same memo."""
    import rlvstab.campaign as campaign_pkg
    from rlvstab.commands import montecarlo as mc
    folder = tmp_path / "cache"
    monkeypatch.setenv("RLVSTAB_CACHE", str(folder) if cache == "folder" else "off")
    seen = {}

    def fake_run_campaign(campaign, run_function, out, **kw):
        seen.update(kw)
        raise KeyboardInterrupt       # stop before anything is flown

    monkeypatch.setattr(campaign_pkg, "run_campaign", fake_run_campaign)
    rc = main(["montecarlo", "--runs", "1", "--workers", "1", "--out", str(tmp_path / "mc"),
               "--quiet", "--no-figures"])
    assert rc != 0                    # interrupted, as a Ctrl-C
    memo = seen["memo"]
    if cache == "folder":
        assert memo.disk is not None and memo.disk.folder == folder
        assert "convex-first-plan" in memo.persist and "schedule-iterated" in memo.persist
    else:
        assert memo.disk is None
    calls = []
    monkeypatch.setattr("rlvstab.studies.schedules.iterated_schedule",
                        lambda v, m, store=None: calls.append(store) or ("schedule", None))
    assert seen["design_schedule"]("vehicle", "mission") == "schedule"
    assert calls == [memo] and mc._nominal_schedule("v", "m") == "schedule"
