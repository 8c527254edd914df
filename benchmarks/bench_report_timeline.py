#!/usr/bin/env python3
"""Where a cold ``rlvstab report`` spends its time: a timeline of every process.

Runs ``rlvstab report`` in this process with an empty temporary ``$RLVSTAB_CACHE`` (or
``--cache DIR``), its stages, its validation workers' blocks and flights-ahead, every
flight simulated (``studies.flights._simulate``: a cache miss), every closed-loop flight,
every numba kernel compiled or loaded from numba's disk cache (``compile``: the kernels
of :func:`rlvstab.vehicle.compiled.one_compile_at_a_time`), the figures drawn ahead, the
HTML and the PDF timed (wall and CPU, per process: the validation workers are forked, so
they are timed too).  Prints:

- the timeline of each process (``--all``: with the flights),
- the CPU per kind of work and per process, and the tail (what the main process does
  after the last worker result: the report's serial part),
- flights simulated more than once (the same content key: a flight flown twice), which
  should be none.

Run: ``python benchmarks/bench_report_timeline.py [--all] [--log FILE]``; ``PYTHONPATH=DIR``
times the sources in DIR (the first report after an install: DIR a copy of the sources
without numba's cache, ``bench_report.fresh_copy``).  Do not edit the sources while it
runs: the code fingerprint of the disk cache is read per process, an edit gives the
workers other keys.
"""

from __future__ import annotations

import argparse
import collections
import functools
import json
import os
import sys
import tempfile
import time

T0 = time.time()


def _patch(log_path: str) -> None:
    """Wrap the functions of interest so that each call appends a line to ``log_path``."""
    import fcntl

    from rlvstab.vehicle import compiled

    def log(kind, name, t0, t1, cpu):
        with open(log_path, "a") as f:
            f.write(json.dumps({"pid": os.getpid(), "kind": kind, "name": str(name)[:90],
                                "t0": t0 - T0, "t1": t1 - T0, "cpu": cpu}) + "\n")

    serial = compiled.one_compile_at_a_time

    def timed_serial(dispatcher):  # every numba compile or load of rlvstab's kernels
        dispatcher = serial(dispatcher)
        compile_ = dispatcher._compile_alone
        name = dispatcher.py_func.__name__

        def timed_compile(sig):
            loaded = sum(dispatcher.stats.cache_hits.values())
            n = len(dispatcher.overloads)
            t0, c0 = time.time(), time.process_time()
            try:
                return compile_(sig)
            finally:
                if len(dispatcher.overloads) > n:
                    what = "load" if sum(dispatcher.stats.cache_hits.values()) > loaded \
                        else "compile"
                    log("compile", f"{name} {what}", t0, time.time(),
                        time.process_time() - c0)
        dispatcher._compile_alone = timed_compile
        return dispatcher
    compiled.one_compile_at_a_time = timed_serial  # before the kernels' modules import it

    from rlvstab.missions import closed_loop as cl
    from rlvstab.reporting import pdf, pipeline, render
    from rlvstab.studies import flights
    from rlvstab.studies.store import content_key
    from rlvstab.validation import runner

    def wrap(mod, attr, kind, namef):
        orig = getattr(mod, attr)

        @functools.wraps(orig)  # picklable by name: the pool's tasks are these functions
        def timed(*a, **k):
            t0, c0 = time.time(), time.process_time()
            try:
                return orig(*a, **k)
            finally:
                log(kind, namef(a, k), t0, time.time(), time.process_time() - c0)
        setattr(mod, attr, timed)

    def flight_name(a, k):
        vehicle, mission, attitude, wind, seed, opts = a[:6]
        law = getattr(getattr(mission, "recovery", None), "guidance", "?")
        key = content_key(vehicle, mission, attitude, wind, seed, opts)[:12]
        return f"{getattr(mission, 'name', mission)} {law} {attitude} {wind} {seed} #{key}"

    wrap(runner, "_run_one_block", "block", lambda a, k: a[0])
    wrap(runner, "_preflight", "ahead", lambda a, k: f"{a[0]}[{a[1]}]")
    wrap(flights, "_simulate", "flight", flight_name)
    wrap(cl, "simulate_closed_loop", "cl-flight", lambda a, k: "")
    wrap(pipeline, "_run_cached", "stage", lambda a, k: a[1].name)
    wrap(pipeline, "prebuild_sections", "figures", lambda a, k: "drawn ahead")
    wrap(pipeline, "assemble", "assemble", lambda a, k: "")
    wrap(render, "render_html", "html", lambda a, k: k.get("svg_mode", "inline"))
    wrap(pdf, "html_to_pdf", "pdf", lambda a, k: "")
    wrap(fcntl, "flock", "wait", lambda a, k: "cache entry lock")


def _summary(rows: list, show_all: bool) -> None:
    main_pid = rows[0]["pid"] if rows else None
    pids = sorted({r["pid"] for r in rows},
                  key=lambda p: (p != main_pid, min(r["t0"] for r in rows if r["pid"] == p)))
    # the figures drawn ahead are inside the validation stage: not counted twice
    top = ("stage", "block", "ahead", "assemble", "html", "pdf")
    for p in pids:
        print(f"process {p}{' (main)' if p == main_pid else ''}:")
        for r in sorted((r for r in rows if r["pid"] == p), key=lambda r: r["t0"]):
            if r["kind"] == "wait" and r["t1"] - r["t0"] < 0.5:
                continue
            if not show_all and r["kind"] in ("flight", "cl-flight", "ahead"):
                continue
            print(f"  {r['t0']:6.1f}-{r['t1']:6.1f} s  {r['t1'] - r['t0']:5.1f} s wall "
                  f"{r['cpu']:5.1f} s CPU  {r['kind']:9s} {r['name']}")
    print("CPU by kind of work (s):")
    for p in pids:
        cpu = collections.Counter()
        for r in rows:
            if r["pid"] == p and r["kind"] in top:
                cpu[r["kind"]] += r["cpu"]
        ahead = sum(r["cpu"] for r in rows if r["pid"] == p and r["kind"] == "figures")
        print(f"  {p}: " + ", ".join(f"{k} {v:.1f}" for k, v in cpu.items())
              + (f" (of which figures drawn ahead {ahead:.1f})" if ahead else "")
              + f"; total {sum(cpu.values()):.1f}")
    last = max((r["t1"] for r in rows if r["pid"] != main_pid), default=0.0)
    end = max(r["t1"] for r in rows)
    print(f"last worker result at {last:.1f} s, report written at {end:.1f} s: serial tail "
          f"{end - last:.1f} s")
    keys = collections.Counter(r["name"].split("#")[-1] for r in rows if r["kind"] == "flight")
    twice = {k: n for k, n in keys.items() if n > 1}
    print(f"flights simulated: {sum(keys.values())}, of which flown more than once: "
          f"{len(twice)}")
    for r in rows:
        if r["kind"] == "flight" and r["name"].split("#")[-1] in twice:
            print(f"  {r['pid']} {r['name']} {r['cpu']:.1f} s CPU")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--all", action="store_true", help="list every flight in the timeline")
    ap.add_argument("--log", default=None, help="keep the JSON-lines timeline in this file")
    ap.add_argument("--cache", default=None, help="cache folder (default: a new empty one)")
    a, rest = ap.parse_known_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        log_path = a.log or os.path.join(tmp, "timeline.jsonl")
        open(log_path, "w").close()
        os.environ["RLVSTAB_CACHE"] = a.cache or os.path.join(tmp, "cache")
        _patch(log_path)
        from rlvstab.cli import main as cli
        c0 = time.process_time()
        rc = cli(["report", "--out", os.path.join(tmp, "out"), *rest])
        wall = time.time() - T0
        import resource
        kids = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = time.process_time() - c0 + kids.ru_utime + kids.ru_stime
        rows = [json.loads(line) for line in open(log_path)]
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    print(f"rlvstab report (exit {rc}): {wall:.1f} s wall, {cpu:.1f} s CPU (all processes), "
          f"load average {os.getloadavg()[0]:.1f}, {stamp}")
    _summary(rows, a.all)
    return 0


if __name__ == "__main__":
    sys.exit(main())
