#!/usr/bin/env python3
"""The convex follower's command compiled (issue 12, speed): cost per command and per flight.

1. Per command: the arguments of every command between re-plans of one severe-gust DRL
   flight (perfect attitude, the default convex law) are recorded, then given again to
   the Python :func:`~rlvstab.guidance.convex.follower.follow_command` and to the
   compiled one (:mod:`rlvstab.guidance.convex.follower_kernel`, with the wrapper that
   packs the follower's state): microseconds per command, best of 5 passes, and whether
   every output is the same float.
2. Per flight, in one process: ``--seeds`` severe-gust flights (``rlvstab.campaign.run.
   MissionRun``, the campaign's own run; pad and first plan memoised), each flown with the
   Python command and with the compiled one, alternately (A B B A ...: both see the same
   machine), CPU per flight of each, their ratio, and whether the trajectories are equal
   column for column.  The Python command is the path every flight took before the
   kernel (bit-identical to it, checked against the CSVs of the revision before).
3. ``--closed-loop N``: ``N`` warm closed-loop DRL flights (no wind; the schedule and the
   closed loop's pad memoised, as in ``bench_flight_loop.py``) with each command,
   alternately: wall and CPU per flight (issue 13's target: <= 1.5 s wall warm).

Run: ``python benchmarks/bench_follower.py [--mission drl] [--seeds 1-8] [--closed-loop 3]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np


def _seeds(text: str) -> list:
    if "-" in text:
        lo, hi = (int(x) for x in text.split("-"))
        return list(range(lo, hi + 1))
    return [int(x) for x in text.split(",")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mission", default="drl")
    ap.add_argument("--seeds", default="1-8", help="severe-gust seeds, e.g. 1-8 or 3,5")
    ap.add_argument("--closed-loop", type=int, default=0, metavar="N",
                    help="warm closed-loop DRL flights per command kind (0: none)")
    args = ap.parse_args(argv)
    import numba  # noqa: F401  (loaded, as in a campaign worker after its first flight)

    from rlvstab.campaign.run import MissionRun
    from rlvstab.guidance.convex import follower as fol
    from rlvstab.guidance.convex import follower_kernel as fk
    from rlvstab.missions import convex_law as cl
    from rlvstab.studies.store import Store

    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} CPUs, Python "
          f"{platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
          f", load {' '.join(f'{v:.2f}' for v in os.getloadavg())}", flush=True)
    run = MissionRun.prepare(attitude="perfect", mission=args.mission, memo=Store())
    chosen = cl._compiled_command
    run.fly(None, "severe", 1)                     # compile / load the kernels, warm caches

    # 1. per command
    calls = []

    def recording(guidance):
        kernel = chosen(guidance)

        def command(gd, *a):
            calls.append((gd, a, (gd.active, gd.previous, gd.t_switch_s, gd.t_final_s,
                                  gd._e_cmd, gd._thrust_cmd, gd._t_cmd)))
            return kernel(gd, *a)
        return command

    def restore(gd, state):
        (gd.active, gd.previous, gd.t_switch_s, gd.t_final_s, gd._e_cmd, gd._thrust_cmd,
         gd._t_cmd) = state

    cl._compiled_command = recording
    run.fly(None, "severe", 3)
    cl._compiled_command = chosen
    kernel = fk.compiled_command(calls[0][0])
    best = {"python": float("inf"), "compiled": float("inf")}
    outs = {}
    for _ in range(5):
        for mode in best:
            out = []
            t0 = time.perf_counter()
            for gd, a, state in calls:
                restore(gd, state)
                if mode == "python":
                    out.append(fol.follow_command(*a, gd._plans(), gd._cmd(), gd._prm,
                                                  gd.atmosphere, (), gd.coefficients, (),
                                                  True, fol.bisect_right))
                else:
                    out.append(kernel(gd, *a))
            best[mode] = min(best[mode], time.perf_counter() - t0)
            outs[mode] = out
    same = all(np.array_equal(np.array([*x[0], *x[1:]]).view(np.int64),
                              np.array([*y[0], *y[1:]]).view(np.int64))
               for x, y in zip(outs["python"], outs["compiled"]))
    n = len(calls)
    print(f"per command ({n} commands of severe seed 3, re-plans excluded, the follower's "
          f"state set back for each): Python {best['python'] / n * 1e6:.1f} us, compiled "
          f"{best['compiled'] / n * 1e6:.1f} us (ratio {best['compiled'] / best['python']:.3f});"
          f" outputs bit-identical: {same}", flush=True)

    # 2. per flight, alternately
    cpu = {"python": [], "compiled": []}
    identical = 0
    seeds = _seeds(args.seeds)
    for i, seed in enumerate(seeds):
        order = ("python", "compiled") if i % 2 == 0 else ("compiled", "python")
        flown = {}
        for mode in order:
            cl._compiled_command = (lambda g: None) if mode == "python" else chosen
            c0 = time.process_time()
            flown[mode] = run.fly(None, "severe", seed)
            cpu[mode].append(time.process_time() - c0)
        cl._compiled_command = chosen
        a, b = flown["python"].trajectory, flown["compiled"].trajectory
        identical += int(a.names == b.names and a.time_s.size == b.time_s.size and all(
            np.array_equal(a[k], b[k], equal_nan=True) for k in a.names))
    py, nb = sum(cpu["python"]), sum(cpu["compiled"])
    print(f"per flight ({args.mission}, severe seeds {args.seeds}, alternately): Python "
          f"command {py / len(seeds):.3f} s CPU, compiled {nb / len(seeds):.3f} s CPU, ratio "
          f"{nb / py:.3f} (saved {(py - nb) / len(seeds) * 1e3:.0f} ms per flight); "
          f"trajectories identical {identical}/{len(seeds)}; load "
          f"{' '.join(f'{v:.2f}' for v in os.getloadavg())}", flush=True)
    if args.closed_loop > 0:
        _closed_loop(args.closed_loop, cl, chosen)
    return 0


def _closed_loop(n: int, cl, chosen) -> None:
    """Warm closed-loop DRL flights (no wind), the Python and the compiled command
    alternately: wall and CPU per flight, best and median."""
    import statistics

    from rlvstab.config.loader import load_vehicle
    from rlvstab.studies import Store
    from rlvstab.studies.schedules import simulate_closed_loop
    vehicle, store = load_vehicle(), Store()
    simulate_closed_loop(vehicle, "drl", store=store)             # design (cold)
    times = {"python": [], "compiled": []}
    flown = {}
    for i in range(2 * n):
        mode = ("python", "compiled")[(i + i // 2) % 2]           # P C C P P C ...
        cl._compiled_command = (lambda g: None) if mode == "python" else chosen
        t0, c0 = time.perf_counter(), time.process_time()
        flown[mode] = simulate_closed_loop(vehicle, "drl", store=store)
        times[mode].append((time.perf_counter() - t0, time.process_time() - c0))
    cl._compiled_command = chosen
    a, b = flown["python"].trajectory, flown["compiled"].trajectory
    same = a.names == b.names and a.time_s.size == b.time_s.size and all(
        np.array_equal(a[k], b[k], equal_nan=True) for k in a.names)
    for mode, t in times.items():
        wall, cpu = zip(*t)
        print(f"closed-loop DRL warm, {mode} command: wall median {statistics.median(wall):.3f}"
              f" s, best {min(wall):.3f} s; CPU median {statistics.median(cpu):.3f} s, best "
              f"{min(cpu):.3f} s ({n} flights)", flush=True)
    cp = statistics.median(c for _, c in times["compiled"])
    pp = statistics.median(c for _, c in times["python"])
    print(f"closed-loop CPU ratio compiled/Python {cp / pp:.3f}; trajectories identical: "
          f"{same}; load {' '.join(f'{v:.2f}' for v in os.getloadavg())}", flush=True)


if __name__ == "__main__":
    sys.exit(main())
