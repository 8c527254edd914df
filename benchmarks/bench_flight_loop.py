#!/usr/bin/env python3
"""Warm wall time of the perfect-attitude and closed-loop DRL, before/after ratio.

Times, in one process per source tree, ``N`` warm runs (recovery pad, gain schedule and
closed-loop pad already computed: kept in a ``Store``, or in the module caches of trees
that still had them) of the perfect-attitude DRL (``ctv-drag``) and of the closed-loop DRL,
and prints best and median wall time and the best CPU time of the process (less
sensitive to other processes on a shared machine).  With ``--before DIR`` (a checkout of an earlier commit) the
same measurement runs there too, interleaved, and the ratio is printed: on a shared
machine the ratio measured in one run is what to compare.

Usage: ``python benchmarks/bench_flight_loop.py [--runs 5] [--before DIR]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--before", type=Path, help="source tree of the earlier commit")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(_measure(args.runs)))
        return
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPU, "
          f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.1f}")
    after = _child(ROOT, args.runs)
    before = _child(args.before.resolve(), args.runs) if args.before else None
    for name, a in after.items():
        line = (f"{name:12s} warm best {a['best_s']:.3f} s, median {a['median_s']:.3f} s, "
                f"CPU best {a['cpu_best_s']:.3f} s ({a['flight_s'] / a['best_s']:.0f}x real "
                f"time), cold {a['cold_s']:.2f} s, landed {a['landed']}")
        if before:
            b = before[name]
            line += (f"\n{'':12s} before: best {b['best_s']:.3f} s, median {b['median_s']:.3f}"
                     f" s, CPU best {b['cpu_best_s']:.3f} s; after/before: best "
                     f"{a['best_s'] / b['best_s']:.2f}, CPU {a['cpu_best_s'] / b['cpu_best_s']:.2f}")
        print(line)


if __name__ == "__main__":
    main()
