"""Every output path of every command is checked before any work starts (issue 14, "CLI
and files"): an unusable ``--json``/``--csv``/``--plot``/``--out`` gives exit 2, one line
naming the flag and the value, no traceback, nothing written, and fails fast (before the
mission is flown)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

def _tree(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.fixture
def place(tmp_path):
    (tmp_path / "adir").mkdir()
    (tmp_path / "fig.png").mkdir()          # a folder where a figure file is expected
    (tmp_path / "notes.txt").write_text("x\n")
    return tmp_path


def _run(cwd: Path, *argv: str):
    env = dict(os.environ, RLVSTAB_CACHE=str(cwd / "cache"))
    return subprocess.run([sys.executable, "-m", "rlvstab", *argv], cwd=cwd, env=env,
                          capture_output=True, text=True, check=False)


CASES = [
    ("simulate", "--json", "adir"),
    ("simulate", "--json", "/proc/x.json"),
    ("simulate", "--json", "notes.txt/x.json"),
    ("simulate", "--csv", "adir"),
    ("simulate", "--csv", "/proc/x.csv"),
    ("gains", "--csv", "adir"),
    ("gains", "--json", "/proc/g.json"),
    ("gains", "--plot", "/proc/g.png"),
    ("gains", "--plot", "fig.png"),
    ("trim", "--json", "/proc/t.json"),
    ("trim", "--plot", "/proc/t.png"),
    ("trim", "--plot", "fig.png"),
    ("report", "--out", "/proc/r"),
    ("report", "--out", "notes.txt"),
    ("vehicle", "--json", "/proc/v.json"),
    ("vehicle", "--json", "adir"),
    ("validate", "--out", "/proc/validation.md"),
]


@pytest.mark.parametrize("command,flag,value", CASES,
                         ids=[f"{c}{f}={v}" for c, f, v in CASES])
def test_bad_output_path_fails_fast_one_line_exit_2_nothing_written(place, command, flag,
                                                                    value):
    before = _tree(place)
    proc = _run(place, command, flag, value)
    assert proc.returncode == 2, proc.stderr
    err = proc.stderr.strip()
    assert "\n" not in err and "Traceback" not in err, err
    assert err.startswith(f"rlvstab {command}: error: {flag}: '{value}' "), err
    assert "allowed:" in err
    assert proc.stdout == ""                 # nothing printed: no work was done
    # nothing written, not even the cache: no flight was flown before the check (each
    # flight is stored there; a wall-time bound instead failed on a loaded machine)
    assert _tree(place) == before


def test_the_trim_q_alpha_sweep_beside_the_plot_is_checked_too(place):
    (place / "t-qalpha.png").mkdir()
    before = _tree(place)
    proc = _run(place, "trim", "--plot", "t.png")
    assert proc.returncode == 2 and "--plot: 't-qalpha.png'" in proc.stderr
    assert _tree(place) == before


def test_json_into_a_missing_folder_creates_it(place):
    # like every other output (atomic writes create the folder), not refused
    proc = _run(place, "vehicle", "--json", "new/sub/v.json")
    assert proc.returncode == 0, proc.stderr
    assert (place / "new" / "sub" / "v.json").is_file()
