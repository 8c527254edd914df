"""Benchmark of the Monte-Carlo machinery with fake physics (tests/fixtures/mc_fake_physics.py).

Prints, for 1 and 2 local workers: the machinery overhead per run (a no-op run_one:
input sampling, pickling, JSON line + fsync, progress), runs/s of the fast fake model and
of a CPU-bound fake of BUSY s per run (a stand-in for the real mission), the time of the
summary and of the figures of a 1000-run campaign, and peak memory (getrusage).

Usage: python benchmarks/bench_montecarlo.py [--busy 0.05] [--runs 1000] [--real 40]
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--busy", type=float, default=0.05, help="CPU seconds per busy run")
    ap.add_argument("--busy-runs", type=int, default=100)
    ap.add_argument("--real", type=int, default=0, metavar="N",
                    help="also time N runs of the real DRL mission (severe wind) on 1 and 2 "
                         "workers, through the mission physics (rlvstab.campaign.run)")
    args = ap.parse_args(argv)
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
