"""Benchmark of the Monte-Carlo machinery with fake physics (tests/fixtures/mc_fake_physics.py).

Prints, for 1 and 2 local workers: the machinery overhead per run (a no-op run_one:
input sampling, pickling, JSON line + fsync, progress), runs/s of the fast fake model and
of a CPU-bound fake of BUSY s per run (a stand-in for the real mission), the time of the
summary and of the figures of a 1000-run campaign, and peak memory (getrusage).

With ``--convex-against REV``: instead, the convex law's severe-wind campaigns (``rlvstab
montecarlo --guidance convex --workers 2``, the packaged default campaign otherwise: DRL,
perfect attitude, severe Dryden, seed 1) of ``--convex-runs`` runs (default 20 and 100),
each flown by the git revision ``REV`` (an exported snapshot) and by this tree, in one
process one after the other: wall time, CPU of the campaign processes (parent and
workers), CPU per run, the largest process's peak RSS, their ratios, the fixed and the
per-run CPU from the two campaign sizes and the projected 1000-run wall time on 2
workers; and whether the two flew the same flights (touchdown v_z, v_xy, r_xy and
recovery propellant of every run, largest relative difference).  ``--concurrent``: the two
campaigns of a size run at the same time, so that on a shared machine both see the same
load (their CPU times are then comparable; their wall times are not the campaign's).

Usage: python benchmarks/bench_montecarlo.py [--busy 0.05] [--runs 1000] [--real 40]
       python benchmarks/bench_montecarlo.py --convex-against main [--convex-runs 20,100]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "fixtures"))
import mc_fake_physics as fp  # noqa: E402

from rlvstab.campaign import Campaign, load_runs, run_campaign  # noqa: E402
from rlvstab.campaign.stats import summarize_runs  # noqa: E402


def _campaign(tmp: Path, name: str, fn, runs: int, workers: int):
    out = tmp / name
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    res = run_campaign(Campaign(runs=runs, seed=1), fn, out, workers=workers, progress=False)
    wall = time.perf_counter() - t0
    return res, wall


ROOT = Path(__file__).resolve().parents[1]


def _start_campaign(tree: Path, runs: int, out: Path) -> tuple:
    """Start one ``rlvstab montecarlo --guidance convex --workers 2`` of ``runs`` runs
    flown by the code in ``tree``: ``(process, start time, out)``."""
    shutil.rmtree(out, ignore_errors=True)
    env = dict(os.environ, PYTHONPATH=str(tree), RLVSTAB_CACHE="off")   # (and the cwd:
    # ``-m`` puts it first on the path)
    proc = subprocess.Popen([sys.executable, "-m", "rlvstab", "montecarlo", "--runs",
                             str(runs), "--guidance", "convex", "--workers", "2", "--out",
                             str(out), "--no-figures", "--quiet"], env=env, cwd=str(tree),
                            stdout=subprocess.DEVNULL)
    return proc, time.perf_counter(), out


def _finish_campaign(started: tuple) -> dict:
    """Wait for a campaign of :func:`_start_campaign`: wall s, CPU s of its processes
    (``os.wait4``: the campaign and its workers), peak RSS MB (the largest), its records by
    run index."""
    proc, t0, out = started
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode:
        raise RuntimeError(f"rlvstab montecarlo failed (exit {proc.returncode})")
    recs = {}
    for line in (out / "runs.jsonl").read_text().splitlines():
        rec = json.loads(line)
        recs[rec["run"]] = rec
    return {"wall": wall, "cpu": usage.ru_utime + usage.ru_stime, "rss": usage.ru_maxrss / 1024,
            "records": recs}


def _touchdown(rec) -> dict:
    """Touchdown v_z, v_xy, r_xy and recovery propellant of a run record."""
    rec_ind = (rec.get("indicators") or {}).get("recovery") or {}
    return {k: rec_ind.get(k) for k in ("touchdown_vz_mps", "touchdown_vxy_mps",
                                        "touchdown_rxy_m", "propellant_burnt_pct")}


def _same_flights(a: dict, b: dict) -> tuple:
    """``(runs compared, runs bit-identical, largest relative difference)``."""
    same, worst = 0, 0.0
    for k in sorted(set(a) & set(b)):
        ta, tb = _touchdown(a[k]), _touchdown(b[k])
        diffs = [abs(x - y) / max(abs(x), 1e-300) for x, y in zip(ta.values(), tb.values())
                 if x is not None and y is not None]
        nones = [x is None for x in ta.values()] == [y is None for y in tb.values()]
        same += int(nones and ta == tb)
        worst = max([worst, *diffs]) if nones else float("inf")
    return len(set(a) & set(b)), same, worst


def convex_against(rev: str, sizes, concurrent: bool = False) -> int:
    """The convex severe-wind campaigns of revision ``rev`` and of this tree (see the
    module docstring); ``concurrent``: the two of each size at the same time."""
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} CPUs, Python "
          f"{platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    tmp = Path(tempfile.mkdtemp(prefix="bench-mc-convex-"))
    try:
        base = tmp / "base"
        base.mkdir()
        sha = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", rev],
                             check=True, capture_output=True, text=True).stdout.strip()
        here = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                              check=True, capture_output=True, text=True).stdout.strip()
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", sha],
                                 check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(base)], input=archive, check=True)
        trees = {f"{rev} {sha}": base, f"this tree ({here}+)": ROOT}
        for tree in trees.values():      # bytecode and the numba cache of each tree
            _finish_campaign(_start_campaign(tree, 2, tmp / "warm"))
        cpu = {}
        for runs in sizes:
            res = {}
            load = os.getloadavg()[0]
            if concurrent:   # both at once: the same load on both (wall times then shared)
                started = {label: _start_campaign(tree, runs, tmp / f"{runs}-{i}")
                           for i, (label, tree) in enumerate(trees.items())}
                res = {label: _finish_campaign(st) for label, st in started.items()}
            else:
                for i, (label, tree) in enumerate(trees.items()):
                    res[label] = _finish_campaign(_start_campaign(tree, runs,
                                                                  tmp / f"{runs}-{i}"))
            for label, r in res.items():
                landed = sum(bool(x.get("landed")) for x in r["records"].values())
                print(f"{runs:4d} runs  {label:24s} wall {r['wall']:7.1f} s  CPU {r['cpu']:7.1f} "
                      f"s  {r['cpu'] / runs:6.3f} s CPU/run  peak RSS {r['rss']:5.0f} MB  "
                      f"landed {landed}/{runs}  (load before {load:.1f}"
                      f"{', both at once' if concurrent else ''})")
                cpu[(label, runs)] = r["cpu"]
            (la, a), (lb, b) = res.items()
            n, same, worst = _same_flights(a["records"], b["records"])
            print(f"{'':10s} ratio this/{rev}: CPU {b['cpu'] / a['cpu']:.3f}, wall "
                  f"{b['wall'] / a['wall']:.3f}; flights: {same}/{n} bit-identical, largest "
                  f"relative touchdown difference {worst:.1e}")
        if len(sizes) >= 2:
            lo, hi = min(sizes), max(sizes)
            for label in trees:
                per = (cpu[(label, hi)] - cpu[(label, lo)]) / (hi - lo)
                fixed = cpu[(label, lo)] - lo * per
                print(f"{label:24s} CPU per run {per:.3f} s + fixed {fixed:.1f} s: 1000 runs "
                      f"on 2 workers ~ {(fixed + 1000 * per / 2.0) / 60:.1f} min "
                      f"(fixed part serial, runs on two quiet cores)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--busy", type=float, default=0.05, help="CPU seconds per busy run")
    ap.add_argument("--busy-runs", type=int, default=100)
    ap.add_argument("--real", type=int, default=0, metavar="N",
                    help="also time N runs of the real DRL mission (severe wind) on 1 and 2 "
                         "workers, through the mission physics (rlvstab.campaign.run)")
    ap.add_argument("--convex-against", metavar="REV",
                    help="compare the convex law's severe-wind campaigns of git revision REV "
                         "and of this tree (see the module docstring) instead")
    ap.add_argument("--convex-runs", default="20,100", help="campaign sizes (comma-separated)")
    ap.add_argument("--concurrent", action="store_true",
                    help="fly the two trees' campaigns of a size at the same time (on a shared "
                         "machine both then see the same load; CPU comparable, wall shared)")
    args = ap.parse_args(argv)
    if args.convex_against:
        return convex_against(args.convex_against,
                              [int(x) for x in args.convex_runs.split(",")], args.concurrent)
    os.environ["RLVSTAB_FAKE_BUSY_S"] = str(args.busy)
    print(f"machine: {platform.node()} {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}, "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    tmp = Path(tempfile.mkdtemp(prefix="bench-mc-"))
    try:
        rates = {}
        for label, fn, runs in (("no-op", fp.noop_run_one, args.runs),
                                ("fake", fp.fake_run_one, args.runs),
                                (f"busy {args.busy:g} s", fp.busy_run_one, args.busy_runs)):
            for workers in (1, 2):
                res, wall = _campaign(tmp, f"{label}-{workers}", fn, runs, workers)
                rate = runs / wall
                rates[(label, workers)] = rate
                over = (wall - res.run_time_s * runs / workers) / runs
                print(f"{label:>12s}  workers={workers}  {runs:5d} runs  {wall:7.2f} s  "
                      f"{rate:8.1f} runs/s  run_one {1e3 * res.run_time_s:7.3f} ms  "
                      f"overhead/run {1e3 * over:6.3f} ms (wall per run minus run_one/workers)")
            print(f"{'':>12s}  speed-up 1 -> 2 workers: "
                  f"{rates[(label, 2)] / rates[(label, 1)]:.2f}x")
        if args.real:
            for workers in (1, 2):
                res, wall = _campaign(tmp, f"real-{workers}", None, args.real, workers)
                rates[("real", workers)] = args.real / wall
                print(f"{'real DRL':>12s}  workers={workers}  {args.real:5d} runs  {wall:7.2f} s  "
                      f"{args.real / wall:8.2f} runs/s  run_one {1e3 * res.run_time_s:7.1f} ms  "
                      f"landed {res.summary['landed']}/{args.real}, failed {res.failed}, "
                      f"3-sigma {res.summary['touchdown_rxy_3sigma_m']:.3g} m")
            print(f"{'':>12s}  speed-up 1 -> 2 workers: "
                  f"{rates[('real', 2)] / rates[('real', 1)]:.2f}x; 1000 runs on 2 workers "
                  f"~ {1000 / rates[('real', 2)] / 60:.1f} min")
        # summary and figures of the 1000-run fake campaign
        from rlvstab.reporting.figures.montecarlo import save_campaign_figures
        out = tmp / "fake-2"
        recs = load_runs(out)
        t0 = time.perf_counter()
        summary = summarize_runs(recs)
        t1 = time.perf_counter()
        save_campaign_figures(recs, summary, out)
        t2 = time.perf_counter()
        size = (out / "runs.jsonl").stat().st_size
        print(f"summary of {len(recs)} runs: {1e3 * (t1 - t0):.1f} ms; figures (PNG+SVG): "
              f"{t2 - t1:.2f} s; runs.jsonl {size / 1e6:.2f} MB "
              f"({size / len(recs) / 1e3:.1f} kB per run, 100-point trajectory)")
        me = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        print(f"peak RSS: parent {me:.0f} MB, largest worker {kids:.0f} MB")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
