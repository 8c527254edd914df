"""Benchmark of the ``rlvstab gains`` and ``rlvstab trim`` commands (issues 5, 6 and 13).

Timed, each as a fresh ``python -m rlvstab`` process (import time included, bytecode cache
on as on a user's machine) on a cached trajectory (a private ``RLVSTAB_CACHE`` warmed
first); the commands' default trajectory is the closed-loop DRL (issue 13):

* ``rlvstab gains`` (target <= 0.5 s), also with ``--verify 8`` (python-control imported),
  with ``--csv/--json`` and ``--attitude perfect``;
* ``rlvstab trim --corners`` (target <= 0.5 s), also ``--t 335`` and ``--json``;
* ``rlvstab --help`` (start-up alone), and ``gains`` and ``trim --corners`` with
  ``OPENBLAS_NUM_THREADS=1`` (numpy's import starts OpenBLAS's thread pool, whose
  threads spin for a while: on a loaded 2-core machine that costs CPU and wall time);

and in-process: the steps of one command (trajectory from the disk cache, analysis), the
trim grid 121 fin x 61 TVC x 13 winds with the nine corners at the command's default time.

``--baseline DIR`` times the same command lines with ``PYTHONPATH=DIR`` (a checkout of an
older commit, e.g. ``git worktree add /tmp/base <commit>``) in the same run, and prints the
ratio new / baseline (a like-for-like line runs the baseline on the closed loop too).

Run: ``python benchmarks/bench_gains_trim.py [--repeat 5] [--baseline DIR]``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _env(cache, root):
    env = dict(os.environ, RLVSTAB_CACHE=cache, PYTHONPATH=root)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def _time_cmd(args, env, repeat, extra_env=None):
    """Median wall and CPU (user + system) times of ``python -m rlvstab ARGS`` over
    ``repeat`` runs, s (on a loaded machine the CPU time is what the command costs; the
    wall time adds the wait for a core)."""
    walls, cpus = [], []
    env = dict(env, **(extra_env or {}))
    for _ in range(repeat):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        # cwd: the checkout timed (``python -m`` puts the working folder first on
        # sys.path, before PYTHONPATH: run from another checkout, it would time that one)
        p = subprocess.run([sys.executable, "-m", "rlvstab", *args], env=env,
                           cwd=env["PYTHONPATH"], capture_output=True, text=True)
        walls.append(time.perf_counter() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
        if p.returncode not in (0, 1):
            raise SystemExit(f"rlvstab {' '.join(args)} failed ({p.returncode}): "
                             f"{p.stderr.strip()}")
    return float(np.median(walls)), float(np.median(cpus))


def _in_process(repeat):
    """Median times of the steps of ``gains`` and ``trim`` in this process, s."""
    from rlvstab.analysis.gain_study import analyse, trajectory_columns
    from rlvstab.analysis.trim_study import run_trim, time_at
    from rlvstab.config.loader import load_vehicle
    from rlvstab.studies.gains import load_result

    veh = load_vehicle()
    load_result(veh, "drl", "closed-loop")
    rows = []

    def med(fn):
        ts = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            out = fn()
            ts.append(time.perf_counter() - t0)
        return float(np.median(ts)), out

    t, (res, _) = med(lambda: load_result(veh, "drl", "closed-loop"))
    rows.append(("closed-loop DRL from the disk cache", t, None))
    t, _ = med(lambda: analyse(veh, res, 4.0, 0.8))
    rows.append(("gains analysis (effectiveness, schedule, margins)", t, None))
    cols = trajectory_columns(res.trajectory)
    ev = dict(res.trajectory.events)
    t, t_qa = med(lambda: time_at("max-qalpha", cols, ev, veh))
    rows.append(("max recovery Q-alpha search", t, None))
    winds = np.arange(-15.0, 46.0, 5.0)
    t, _ = med(lambda: run_trim(veh, cols, ev, t_qa, winds, corners=True))
    rows.append((f"trim 121x61x13 + 9 corners at {t_qa:.1f} s", t, 0.5))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--baseline", metavar="DIR", help="older checkout timed in the same run")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="bench-gains-")
    new = _env(os.path.join(tmp, "cache"), HERE)
    base = _env(os.path.join(tmp, "cache-base"), a.baseline) if a.baseline else None
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}, load average "
          f"{os.getloadavg()[0]:.1f}; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    for env in (new, base):
        if env is not None:     # warm the caches (flies the trajectories once)
            for att in ("closed-loop", "perfect"):
                _time_cmd(["gains", "--attitude", att], env, 1)
            _time_cmd(["trim", "--t", "335"], env, 1)
    lines = [(["gains"], 0.5), (["gains", "--attitude", "closed-loop"], 0.5),
             (["gains", "--attitude", "perfect"], None),
             (["gains", "--csv", os.path.join(tmp, "g.csv"), "--json",
               os.path.join(tmp, "g.json")], None),
             (["gains", "--verify", "8"], None),
             (["trim", "--corners"], 0.5), (["trim", "--corners", "--attitude", "closed-loop"],
                                            0.5),
             (["trim", "--t", "335"], None), (["--help"], None)]
    one_thread = {"OPENBLAS_NUM_THREADS": "1"}
    lines += [(["gains"], 0.5, one_thread), (["trim", "--corners"], 0.5, one_thread)]
    rows = []
    nan2 = (math.nan, math.nan)
    for args, target, *extra in lines:
        extra_env = extra[0] if extra else None
        t = _time_cmd(args, new, a.repeat, extra_env)
        tb = _time_cmd(args, base, a.repeat, extra_env) if base is not None else nan2
        name = "rlvstab " + " ".join(x if "/" not in x else os.path.basename(x) for x in args)
        if extra_env:
            name += " (" + ", ".join(f"{k}={v}" for k, v in extra_env.items()) + ")"
        rows.append((name, t, tb, target))
    os.environ.update(RLVSTAB_CACHE=new["RLVSTAB_CACHE"])
    for name, t, target in _in_process(a.repeat):
        rows.append((f"in-process: {name}", (t, math.nan), nan2, target))
    print(f"{'what':<52} {'wall':>7} {'cpu':>7} {'base wall':>9} {'base cpu':>8} "
          f"{'ratio':>6} {'target':>7}   (s; ratio: cpu / base cpu)")

    def f(x, w):
        return f"{x:{w}.3f}" if math.isfinite(x) else " " * (w - 1) + "-"
    for name, (t, c), (tb, cb), target in rows:
        tg = f"<= {target:g}" if target else "-"
        cost = c if math.isfinite(c) else t
        flag = "" if target is None or cost <= target else "  OVER"
        ratio = f"{c / cb:6.2f}" if math.isfinite(cb) and math.isfinite(c) else "     -"
        print(f"{name:<52} {f(t, 7)} {f(c, 7)} {f(tb, 9)} {f(cb, 8)} {ratio} {tg:>7}{flag}")


if __name__ == "__main__":
    main()
