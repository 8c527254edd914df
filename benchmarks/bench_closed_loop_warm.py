#!/usr/bin/env python3
"""Warm closed-loop DRL (issue 13's speed target: <= 1.5 s wall), this tree against another.

"Warm" as in ``bench_follower.py --closed-loop`` and ``bench_flight_loop.py``: numba's
on-disk cache warm, the gain schedule and the closed loop's pads memoised in a ``Store``
(one cold flight first, not counted), the flight itself flown each time (no wind, the
default guidance and vehicle).  One child process per source tree (``PYTHONPATH`` = the
tree) flies a cold flight, then a warm flight each time it is asked; with ``--before REV``
(a git revision, checked out into a temporary worktree and removed afterwards, or a
directory) the two children fly in turn, A B B A ..., ``--runs`` warm flights each, so
that both see the same machine (the idle one waits on its input).  Per flight: wall and
CPU time, and the CPU spent in the convex subproblems (``DescentSOCP.solve``: assembly,
Clarabel's set-up and solve), with Clarabel's own solve time (its clock: wall); a digest
of every trajectory column tells whether the two trees flew the same flight bit for bit.
The load average is printed at the start and at the end.

Usage: ``python benchmarks/bench_closed_loop_warm.py [--runs 8] [--before fe558e6]``
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _checkout import checkout_tree

ROOT = Path(__file__).resolve().parents[1]


def _serve() -> None:
    """Child: one cold flight, then one warm flight per line read on stdin (a JSON line
    each on stdout), until stdin closes."""
    import numba  # noqa: F401  (loaded, as in a campaign worker after its first flight)

    from rlvstab.config.loader import load_vehicle
    from rlvstab.guidance.convex.problem import DescentSOCP
    from rlvstab.studies import Store
    from rlvstab.studies.schedules import simulate_closed_loop

    socp = {"cpu_s": 0.0, "solver_s": 0.0}
    solve = DescentSOCP.solve

    def timed(self, **kw):
        c0 = time.process_time()
        out = solve(self, **kw)
        socp["cpu_s"] += time.process_time() - c0
        socp["solver_s"] += out.get("solve_time_s", 0.0)
        return out
    DescentSOCP.solve = timed
    vehicle, store = load_vehicle(), Store()
    t0 = time.perf_counter()
    simulate_closed_loop(vehicle, "drl", store=store)
    print(json.dumps({"cold_s": time.perf_counter() - t0}), flush=True)
    for _ in sys.stdin:
        socp.update(cpu_s=0.0, solver_s=0.0)
        t0, c0 = time.perf_counter(), time.process_time()
        res = simulate_closed_loop(vehicle, "drl", store=store)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        tr = res.trajectory
        h = hashlib.sha256()
        for k in tr.names:
            h.update(k.encode())
            h.update(tr[k].tobytes())
        print(json.dumps({"wall_s": wall, "cpu_s": cpu, "socp_cpu_s": socp["cpu_s"],
                          "clarabel_solve_s": socp["solver_s"],
                          "digest": h.hexdigest()[:16], "landed": bool(res.landed)}),
              flush=True)


class _Child:
    """A child process flying warm flights of one source tree on request."""

    def __init__(self, tree: Path):
        env = dict(os.environ, PYTHONPATH=str(tree))
        self.proc = subprocess.Popen([sys.executable, str(Path(__file__).resolve()),
                                      "--child"], env=env, cwd=str(tree), text=True,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self.cold_s = None

    def ready(self) -> None:
        """Wait for the child's cold flight (the children's cold flights run together)."""
        self.cold_s = json.loads(self.proc.stdout.readline())["cold_s"]

    def fly(self) -> dict:
        self.proc.stdin.write("fly\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait()


def _load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=8, help="warm flights per tree")
    ap.add_argument("--before", help="git revision (or checkout directory) to compare with")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _serve()
        return
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python "
          f"{platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
          f", load {_load()}", flush=True)
    cleanup: list = []
    children: dict = {}
    try:
        trees = {"after": ROOT}
        if args.before:
            trees = {"before": checkout_tree(args.before, cleanup), "after": ROOT}
        names = list(trees)
        for n in names:
            children[n] = _Child(trees[n])
        for c in children.values():
            c.ready()
        got: dict = {n: [] for n in names}
        for i in range(args.runs):
            for n in (names if i % 2 == 0 else names[::-1]):      # A B B A ...
                got[n].append(children[n].fly())
    finally:
        for c in children.values():
            c.close()
        for fn in cleanup:
            fn()
    med = {}
    for n in names:
        w, c, s, k = ([g[key] for g in got[n]] for key in
                      ("wall_s", "cpu_s", "socp_cpu_s", "clarabel_solve_s"))
        med[n] = (statistics.median(w), statistics.median(c))
        print(f"{n:6s} wall median {med[n][0]:.3f} s, best {min(w):.3f} s; CPU median "
              f"{med[n][1]:.3f} s, best {min(c):.3f} s; of which convex subproblems "
              f"{statistics.median(s):.3f} s (Clarabel's solve {statistics.median(k):.3f} s)"
              f", the rest {statistics.median(ci - si for ci, si in zip(c, s)):.3f} s ("
              f"{len(w)} flights; cold {children[n].cold_s:.1f} s; landed "
              f"{got[n][-1]['landed']}, digest {got[n][-1]['digest']})", flush=True)
    if args.before:
        same = len({g["digest"] for n in names for g in got[n]}) == 1
        print(f"after/before: wall median {med['after'][0] / med['before'][0]:.3f}, CPU median "
              f"{med['after'][1] / med['before'][1]:.3f}; trajectories bit-identical: {same}")
    print(f"load at the end {_load()}")


if __name__ == "__main__":
    main()
