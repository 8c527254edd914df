"""Convex recovery law in the closed loop: landings and flight quality, no wind and severe
gusts (issues 12 and 13).

Flies one mission with ``[recovery] guidance = "convex"`` and the attitude dynamics and
control in the loop (``simulate --attitude closed-loop``) with no wind and under severe
Dryden gusts for seeds 1-N, all with one PD gain schedule: ``--schedule iterated`` designs
it for this mission and law as the command does (Sec. IV.A); ``--schedule ctv-drag``
takes the one iterated on the ``ctv-drag`` closed-loop flight (the packaged default law),
to separate the law's behaviour from the schedule's.  Per flight: landed by issue 13's
criteria (|v_z| <= 2 m/s, |v_xy| <= 1 m/s, |r_xy| <= 1 m, propellant left, tilt <= 5 deg,
body rate <= 5 deg/s), the touchdown state, recovery propellant, the flight-quality
indicators of :mod:`rlvstab.missions.closed_loop_quality`, re-plans (failed), wall time.

Run: ``python benchmarks/bench_convex_closed_loop.py [--mission drl] [--seeds 5]
[--schedule iterated|ctv-drag]``.  Results go to ``benchmarks/RESULTS.md`` by hand.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import time

from rlvstab.config.loader import load_vehicle
from rlvstab.missions import convex_law
from rlvstab.missions.config import load_mission
from rlvstab.studies.schedules import resolve_schedule, simulate_closed_loop
from rlvstab.studies.store import Store


def _laws():
    """Record every convex law built (their re-planning summaries)."""
    made = []
    init = convex_law.ConvexLaw.__init__

    def recording(self, *a, **k):
        init(self, *a, **k)
        made.append(self)

    convex_law.ConvexLaw.__init__ = recording
    return made


def landed_13(rec, quality) -> bool:
    """Issue 13's landing: touchdown state, propellant, tilt and body rate."""
    vz, vxy, rxy = (rec.get(k) for k in ("touchdown_vz_mps", "touchdown_vxy_mps",
                                          "touchdown_rxy_m"))
    if vz is None:
        return False
    return (abs(vz) <= 2.0 and vxy <= 1.0 and rxy <= 1.0
            and rec["propellant_margin_pct"] > 0.0 and quality["touchdown_tilt_deg"] <= 5.0
            and quality["touchdown_rate_dps"] <= 5.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mission", default="drl")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--schedule", choices=("iterated", "ctv-drag"), default="iterated")
    args = ap.parse_args()
    print(f"machine: {platform.machine()} {os.cpu_count()} cpus, python "
          f"{platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
          f"load average {os.getloadavg()[0]:.1f}")
    vehicle = load_vehicle()
    base = load_mission(args.mission)
    mission = dataclasses.replace(base, recovery=dataclasses.replace(base.recovery,
                                                                     guidance="convex"))
    store = Store()
    t0 = time.perf_counter()
    design = base if args.schedule == "ctv-drag" else mission
    sched = resolve_schedule(vehicle, design, "iterated", 4.0, 0.8, 0.2, store=store)
    print(f"schedule ({args.schedule}): {time.perf_counter() - t0:.1f} s")
    laws = _laws()
    print("case       landed13  v_z   v_xy  r_xy  prop%  offQ  off30  lim%  rev  tilt  "
          "rate  replans  wall_s")
    n_ok = 0
    cases = [("none", None)] + [("severe", s) for s in range(1, args.seeds + 1)]
    for wind, seed in cases:
        w0 = time.perf_counter()
        res = simulate_closed_loop(vehicle, mission, wind=wind, seed=seed, schedule=sched,
                                   store=store)
        wall = time.perf_counter() - w0
        rec = res.indicators["recovery"]
        q = res.indicators["control"]["quality"]
        ok = landed_13(rec, q)
        n_ok += ok
        law = laws[-1].summary() if laws else {}

        def f(x):
            return float("nan") if x is None else x
        print(f"{wind:6s} {str(seed or '-'):>3s}  {str(ok):8s} "
              f"{f(rec['touchdown_vz_mps']):5.2f} {f(rec['touchdown_vxy_mps']):5.2f} "
              f"{f(rec['touchdown_rxy_m']):5.2f} {rec['propellant_burnt_pct']:5.2f} "
              f"{q['off_base_first_q_deg']:5.1f} {q['off_base_first_airspeed_deg']:5.1f} "
              f"{q['at_limit_pct']:5.2f} {q['limit_reversals']:4d} "
              f"{q['touchdown_tilt_deg']:5.1f} {q['touchdown_rate_dps']:5.1f} "
              f"{law.get('replans', 0):4d}/{law.get('failed_replans', 0):<3d} {wall:6.1f}")
    print(f"landed by issue 13's criteria: {n_ok} of {len(cases)}")


if __name__ == "__main__":
    main()
