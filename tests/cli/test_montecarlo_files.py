"""``rlvstab montecarlo`` and its files (issue 14): bad output paths and bad inputs refused
before anything runs (exit 2, one line, nothing written), ``--resume`` from the folder's
stored definition, and the directory lock (removed at the end, a stale one taken over)."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fixtures.mc_cli import FAKE, mc_env, run_montecarlo

QUICK = ["--workers", "1", "--quiet", "--no-figures", *FAKE]


def _one_line_exit_2(proc, *needles):
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    err = proc.stderr.strip()
    assert err.count("\n") == 0 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, err
    assert proc.stdout == ""


def _tree(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


def _dead_pid() -> int:
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    return int(proc.stdout)  # exited and reaped: not running


@pytest.mark.parametrize("case", ["proc", "under-a-file", "a-file", "deep-under-a-file"])
def test_bad_out_path_is_one_line_exit_2_and_creates_nothing(tmp_path, case):
    (tmp_path / "notes.txt").write_text("x\n")
    out = {"proc": "/proc/rlvstab-mc", "under-a-file": "notes.txt/sub",
           "a-file": "notes.txt", "deep-under-a-file": "notes.txt/a/b"}[case]
    before = _tree(tmp_path)
    proc = run_montecarlo("--runs", "2", "--out", out, *QUICK, cwd=tmp_path)
    _one_line_exit_2(proc, "--out:", repr(out), "allowed:")
    assert _tree(tmp_path) == before and not Path("/proc/rlvstab-mc").exists()


def test_bad_vehicle_is_refused_before_any_run_nothing_written(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[engine]\nisp_s = "282"\n')
    out = tmp_path / "mc"
    proc = run_montecarlo("--runs", "3", "--out", str(out), "--vehicle", str(bad), *QUICK)
    _one_line_exit_2(proc, str(bad))
    assert not out.exists()


def test_resume_of_a_missing_folder_is_refused(tmp_path):
    out = tmp_path / "never-run"
    proc = run_montecarlo("--out", str(out), "--resume", *QUICK)
    _one_line_exit_2(proc, "--resume:", str(out), "does not exist")
    assert not out.exists()
    out.mkdir()  # a folder, but no campaign in it
    _one_line_exit_2(run_montecarlo("--out", str(out), "--resume", *QUICK), "--resume:",
                     "holds no campaign.json")
    assert list(out.iterdir()) == []


def _interrupted_campaign(out: Path, runs: int, seed: int, at: int):
    """A campaign of ``runs`` runs stopped by Ctrl-C at run ``at`` (the runs before it
    recorded), as ``rlvstab montecarlo`` leaves it."""
    proc = run_montecarlo("--runs", str(runs), "--seed", str(seed), "--out", str(out),
                          "--workers", "1",
               "--quiet", "--no-figures", "--run-function",
               "mc_fake_physics:interrupting_run_one",
               env=mc_env(RLVSTAB_FAKE_INTERRUPT_AT=str(at)))
    assert proc.returncode == 130, proc.stderr
    assert len((out / "runs.jsonl").read_text().splitlines()) == at
    assert not (out / "summary.json").exists()


def test_resume_without_runs_continues_the_stored_campaign(tmp_path):
    ref, out = tmp_path / "ref", tmp_path / "cut"
    assert run_montecarlo("--runs", "12", "--seed", "4", "--out", str(ref), *QUICK).returncode == 0
    _interrupted_campaign(out, 12, 4, at=5)
    assert not (out / "montecarlo.lock").exists()  # removed on Ctrl-C
    proc = run_montecarlo("--out", str(out), "--resume", *QUICK)  # no --runs, no --seed
    assert proc.returncode == 0, proc.stderr
    assert "12 runs (5 resumed, 7 run now, 0 failed)" in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary == json.loads((ref / "summary.json").read_text())
    assert (summary["runs"], summary["seed"]) == (12, 4)
    assert not (out / "montecarlo.lock").exists()  # removed at the end of a finished run
    # a flag that contradicts the stored definition is refused, naming the difference
    _one_line_exit_2(run_montecarlo("--out", str(out), "--resume", "--runs", "13", *QUICK),
                     "different campaign", "runs 12 -> 13")


def test_stale_lock_of_a_dead_process_is_taken_over(tmp_path):
    out = tmp_path / "mc"
    _interrupted_campaign(out, 8, 1, at=3)
    pid = _dead_pid()
    (out / "montecarlo.lock").write_text(f"{pid}\n")  # as a killed (SIGKILL) run leaves it
    proc = run_montecarlo("--out", str(out), "--resume", *QUICK)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip() == (f"montecarlo: taking over the stale lock "
                                   f"{out / 'montecarlo.lock'} of pid {pid} (not running)")
    assert "8 runs (3 resumed, 5 run now" in proc.stdout
    assert not (out / "montecarlo.lock").exists()


def test_held_lock_naming_a_dead_process_is_taken_over(tmp_path):
    """The lock file is still locked (e.g. by a leftover child of the dead writer) but the
    pid it names is not running: taken over, not refused."""
    out = tmp_path / "mc"
    _interrupted_campaign(out, 6, 1, at=2)
    pid = _dead_pid()
    holder = subprocess.Popen(
        [sys.executable, "-c", "import fcntl, sys, time\n"
         f"fh = open({str(out / 'montecarlo.lock')!r}, 'a+')\n"
         "fcntl.flock(fh.fileno(), fcntl.LOCK_EX)\n"
         f"fh.write('{pid}\\n'); fh.flush(); print('held', flush=True); time.sleep(60)\n"],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        t0 = time.monotonic()
        proc = run_montecarlo("--out", str(out), "--resume", *QUICK)
        assert proc.returncode == 0, proc.stderr
        assert f"of pid {pid} (not running)" in proc.stderr
        assert proc.stderr.strip().count("\n") == 0
        assert time.monotonic() - t0 < 20
        assert json.loads((out / "summary.json").read_text())["runs"] == 6
    finally:
        holder.kill()
        holder.wait()


def test_lock_of_a_live_process_is_still_refused(tmp_path):
    out = tmp_path / "mc"
    _interrupted_campaign(out, 6, 1, at=2)
    holder = subprocess.Popen(
        [sys.executable, "-c", "import fcntl, os, time\n"
         f"fh = open({str(out / 'montecarlo.lock')!r}, 'a+')\n"
         "fcntl.flock(fh.fileno(), fcntl.LOCK_EX)\n"
         "fh.write(f'{os.getpid()}\\n'); fh.flush(); print('held', flush=True)\n"
         "time.sleep(60)\n"], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        _one_line_exit_2(run_montecarlo("--out", str(out), "--resume", *QUICK),
                         f"in use by another campaign process (pid {holder.pid})")
    finally:
        holder.kill()
        holder.wait()
