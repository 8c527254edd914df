"""Files written by ``--json``, ``--csv`` and ``--plot`` have the umask's mode (like every
other file, not the 0600 of a temporary file) and JSON files end with a newline."""

from __future__ import annotations

import os
import stat
import subprocess
import sys

import pytest

UMASK, MODE = 0o027, 0o640     # neither the 0600 of mkstemp nor the usual 0644


def _run(tmp_path, cache, *argv):
    old = os.umask(UMASK)      # inherited by the child process
    try:
        proc = subprocess.run([sys.executable, "-m", "rlvstab", *argv], cwd=tmp_path,
                              env=dict(os.environ, RLVSTAB_CACHE=str(cache)),
                              capture_output=True, text=True, check=False)
    finally:
        os.umask(old)
    assert proc.returncode == 0, proc.stderr
    return proc


def _check(paths):
    for p in paths:
        assert stat.S_IMODE(p.stat().st_mode) == MODE, (p, oct(p.stat().st_mode))
        if p.suffix == ".json":
            assert p.read_text().endswith("\n"), p


@pytest.mark.parametrize("argv, names", [
    (("simulate", "--json", "s.json", "--csv", "s.csv"), ("s.json", "s.csv")),
    (("gains", "--json", "g.json", "--csv", "g.csv", "--plot", "g.png"),
     ("g.json", "g.csv", "g.png")),
    (("vehicle", "--json", "v.json"), ("v.json",)),
])
def test_outputs_have_the_umask_mode_and_json_ends_with_newline(tmp_path, shared_cache_dir,
                                                                argv, names):
    _run(tmp_path, shared_cache_dir, *argv)   # the session's flights (tests/cli/conftest.py)
    _check([tmp_path / n for n in names])
