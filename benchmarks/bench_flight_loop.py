#!/usr/bin/env python3
"""Warm wall time of the DRL, RTLS and closed-loop DRL, before/after ratio, a campaign.

Times, in one process per source tree, ``N`` warm runs (recovery pad, gain schedule and
closed-loop pad already computed: kept in a ``Store``, or in the module caches of trees
that still had them) of the perfect-attitude DRL (``ctv-drag``), the perfect-attitude
RTLS and the closed-loop DRL, and prints median and best wall time and the best CPU time
of the process (less sensitive to other processes on a shared machine).  With
``--before REV`` (a git revision, checked out into a temporary worktree and removed
afterwards, or the directory of a checkout) the same measurement runs there too and the
ratio is printed: on a shared machine the ratio measured in one run is what to compare.
With ``--campaign N`` (0: none) the run ends with an ``N``-run severe-wind DRL
Monte-Carlo campaign on ``--workers`` processes (``rlvstab montecarlo``, this tree),
timed wall clock.  The load average is printed at the start and at the end.

Usage: ``python benchmarks/bench_flight_loop.py [--runs 5] [--before 1515e57]
[--campaign 100] [--workers 2]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _checkout import checkout_tree

ROOT = Path(__file__).resolve().parents[1]


def _measure(runs: int) -> dict:
    """Warm timings in this process (the tree on sys.path)."""
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions import simulate_mission
    vehicle = load_vehicle()
    try:
        from rlvstab.studies import Store
        from rlvstab.studies.schedules import simulate_closed_loop
        store = Store()
        kw = {"store": store}
    except ImportError:           # an earlier tree: module-level caches
        from rlvstab.missions.closed_loop import simulate_closed_loop
        kw = {}
    out = {}
    for name, fly in (("perfect", lambda: simulate_mission(vehicle, "drl", **kw)),
                      ("rtls", lambda: simulate_mission(vehicle, "rtls", **kw)),
                      ("closed-loop", lambda: simulate_closed_loop(vehicle, "drl", **kw))):
        t0 = time.perf_counter()
        res = fly()
        cold = time.perf_counter() - t0
        times, cpu = [], []
        for _ in range(runs):
            t0, c0 = time.perf_counter(), time.process_time()
            res = fly()
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        out[name] = {"cold_s": cold, "best_s": min(times), "median_s": statistics.median(times),
                     "cpu_best_s": min(cpu), "flight_s": float(res.trajectory.time_s[-1]),
                     "landed": res.landed}
    return out


def _child(tree: Path, runs: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), RLVSTAB_CACHE="off")
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", "--runs", str(runs)]
    done = subprocess.run(cmd, env=env, cwd=str(tree), capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _campaign(runs: int, workers: int) -> dict:
    """Wall time of an ``runs``-run severe-wind DRL campaign (``rlvstab montecarlo``)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), RLVSTAB_CACHE="off")
    with tempfile.TemporaryDirectory(prefix="bench-mc-") as tmp:
        cmd = [sys.executable, "-m", "rlvstab", "montecarlo", "--runs", str(runs),
               "--wind", "severe", "--workers", str(workers), "--out", str(Path(tmp) / "mc"),
               "--quiet"]
        t0 = time.perf_counter()
        subprocess.run(cmd, env=env, cwd=str(ROOT), capture_output=True, text=True,
                       check=True)
        wall = time.perf_counter() - t0
    return {"runs": runs, "workers": workers, "wall_s": wall, "runs_per_s": runs / wall}


def _print_flights(after: dict, before: dict | None) -> None:
    for name, a in after.items():
        line = (f"{name:12s} warm median {a['median_s']:.3f} s, best {a['best_s']:.3f} s, "
                f"CPU best {a['cpu_best_s']:.3f} s ({a['flight_s'] / a['median_s']:.0f}x real "
                f"time), cold {a['cold_s']:.2f} s, landed {a['landed']}")
        if before:
            b = before[name]
            line += (f"\n{'':12s} before: median {b['median_s']:.3f} s, best {b['best_s']:.3f}"
                     f" s, CPU best {b['cpu_best_s']:.3f} s; after/before: median "
                     f"{a['median_s'] / b['median_s']:.2f}, best {a['best_s'] / b['best_s']:.2f}"
                     f", CPU {a['cpu_best_s'] / b['cpu_best_s']:.2f}")
        print(line, flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--before", help="git revision (or checkout directory) to compare with")
    ap.add_argument("--campaign", type=int, default=0, help="runs of the campaign (0: none)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(_measure(args.runs)))
        return
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPU, "
          f"Python {platform.python_version()}, load average "
          f"{' '.join(f'{v:.2f}' for v in os.getloadavg())} at "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}", flush=True)
    cleanup: list = []
    try:
        before = _child(checkout_tree(args.before, cleanup), args.runs) if args.before else None
        after = _child(ROOT, args.runs)
    finally:
        for fn in cleanup:
            fn()
    _print_flights(after, before)
    if args.campaign > 0:
        c = _campaign(args.campaign, args.workers)
        print(f"campaign     {c['runs']} runs, severe wind, DRL, {c['workers']} workers: "
              f"{c['wall_s']:.1f} s wall, {c['runs_per_s']:.2f} runs/s", flush=True)
    print(f"load average at the end {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
