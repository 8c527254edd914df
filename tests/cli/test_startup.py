"""Start-up of the command line (issue 13's speed targets: ``gains`` on a cached trajectory
and ``trim --corners`` within 0.5 s, most of which was importing).

Each case runs in a fresh interpreter and reads its ``sys.modules`` afterwards:

* ``rlvstab --help`` lists every command and imports no numpy and none of the layers
  below the commands (each command module imports its analyses inside its functions);
* ``rlvstab gains --help`` adds the options of ``gains`` only: the Monte-Carlo
  campaign (which ``montecarlo``'s options list) is not imported;
* ``rlvstab gains`` and ``rlvstab trim --corners`` on a cached trajectory import neither
  the simulator's compiled kernels (numba), scipy, matplotlib, python-control, nor the
  campaign, reporting and validation layers, and start numpy's OpenBLAS with one thread
  (``BLAS_THREADS``, :func:`rlvstab.cli.limit_blas_threads`) unless the user chose a
  thread count.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import rlvstab
from rlvstab.cli import BLAS_THREAD_VARIABLES, main
from rlvstab.commands import ORDER

#: What a cached ``gains`` or ``trim`` has no use for (imported only to fly, plot, verify
#: with python-control or run a campaign).
HEAVY = ("numba", "llvmlite", "scipy", "matplotlib", "control", "rlvstab.campaign",
         "rlvstab.reporting", "rlvstab.validation")

_PROBE = """
import json, sys
from rlvstab.cli import main
try:
    rc = main(sys.argv[2:])
except SystemExit as exc:
    rc = exc.code
import os
tasks = len(os.listdir("/proc/self/task")) if os.path.isdir("/proc/self/task") else None
with open(sys.argv[1], "w") as fh:
    json.dump({"rc": rc, "modules": sorted(sys.modules), "tasks": tasks,
               "blas": os.environ.get("OPENBLAS_NUM_THREADS")}, fh)
"""


def _run(tmp_path, *args, **env_vars):
    """What the probe wrote for ``rlvstab ARGS`` run in a fresh interpreter (the rlvstab
    this test imported, the caller's ``$RLVSTAB_CACHE``, no BLAS thread variable but
    ``env_vars``): ``rc``, ``stdout``, ``stderr``, ``modules`` (set), ``tasks`` (the
    process's threads at the end, Linux) and ``blas`` (``$OPENBLAS_NUM_THREADS``)."""
    out = tmp_path / "modules.json"
    root = str(Path(rlvstab.__file__).resolve().parents[1])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [root, *filter(None, [os.environ.get("PYTHONPATH")])]))
    for name in BLAS_THREAD_VARIABLES:
        env.pop(name, None)
    env.update(env_vars)
    proc = subprocess.run([sys.executable, "-c", _PROBE, str(out), *args], env=env,
                          capture_output=True, text=True, timeout=300)
    data = json.loads(out.read_text())
    return dict(data, stdout=proc.stdout, stderr=proc.stderr, modules=set(data["modules"]))


def _probe(tmp_path, *args):
    """``(rc, stdout, stderr, modules)`` of :func:`_run`."""
    r = _run(tmp_path, *args)
    return r["rc"], r["stdout"], r["stderr"], r["modules"]


def _loaded(modules, names):
    return sorted(m for m in modules if any(m == n or m.startswith(n + ".") for n in names))


def test_help_lists_every_command_without_importing_numpy(tmp_path):
    rc, out, err, modules = _probe(tmp_path, "--help")
    assert rc == 0, err
    listed = [m.group(1) for m in re.finditer(r"^ {4}(\S+)", out, re.MULTILINE)]
    assert listed == ORDER
    assert _loaded(modules, ("numpy", "rlvstab.studies", "rlvstab.missions",
                             "rlvstab.analysis", "rlvstab.config", *HEAVY)) == []


def test_a_command_help_adds_that_command_options_only(tmp_path):
    rc, out, err, modules = _probe(tmp_path, "gains", "--help")
    assert rc == 0, err
    assert "--wn" in out and "--guidance" in out and "--verify" in out
    assert _loaded(modules, ("rlvstab.campaign", "rlvstab.analysis.trim", *HEAVY)) == []


@pytest.mark.usefixtures("module_cache")
@pytest.mark.parametrize("args", [("gains",), ("trim", "--corners")],
                         ids=["gains", "trim-corners"])
def test_a_cached_analysis_imports_no_simulator_nor_plotting(tmp_path, capsys, args):
    assert main(list(args)) == 0              # flies the closed-loop DRL if not cached
    expected = capsys.readouterr().out
    rc, out, err, modules = _probe(tmp_path, *args)
    assert rc == 0, err
    assert out == expected                    # the same answer, from the disk cache
    assert out.startswith("trajectory: drl mission, closed-loop attitude")
    assert _loaded(modules, HEAVY) == []


@pytest.mark.usefixtures("module_cache")
def test_gains_and_trim_start_numpy_with_one_blas_thread(tmp_path, capsys):
    assert main(["gains"]) == 0               # flies the closed-loop DRL if not cached
    capsys.readouterr()
    for args in (("gains",), ("trim", "--corners")):
        r = _run(tmp_path, *args)
        assert r["rc"] == 0, r["stderr"]
        assert r["blas"] == "1"
        if r["tasks"] is not None:            # Linux: no other thread (OpenBLAS's pool)
            assert r["tasks"] == 1
    assert _run(tmp_path, "--help")["blas"] is None      # the other commands: untouched


@pytest.mark.parametrize("name", BLAS_THREAD_VARIABLES)
def test_the_user_thread_count_wins(tmp_path, name):
    r = _run(tmp_path, "gains", "--help", **{name: "2"})
    assert r["rc"] == 0, r["stderr"]
    assert r["blas"] == ("2" if name == "OPENBLAS_NUM_THREADS" else None)
