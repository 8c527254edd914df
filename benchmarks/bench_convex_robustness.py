"""Convex recovery law, perfect attitude: the issue-12 robustness sweep of one mission.

Flies the mission with ``[recovery] guidance = "convex"`` with no wind, under severe
Dryden gusts for seeds 1-N (the mission's wind settings, as ``simulate --wind severe
--seed N``), and with the truth model's base-first drag coefficient scaled by 0.9 and 1.1
(the guidance keeps the table), all from one memo (the time-of-flight search runs once,
from the nominal re-ignition state).  Per flight: outcome, touchdown |v_z| / |v_xy| /
|r_xy|, landed by the acceptance (|v_z| <= 2 m/s, |v_xy| <= 1 m/s, |r_xy| <= 1 m), the
worst angle off base-first while Q > 2 kPa and above 30 m/s of airspeed, recovery
propellant, re-plans (failed) and SCvx iterations, the flyability of the commands
(``bench_convex.flyability``), wall time.

Run: ``python benchmarks/bench_convex_robustness.py [--mission drl] [--pad-offset-m -8000]
[--seeds 20]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "fixtures"))
from convex_flights import convex_flight, scaled_drag_flight  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_convex import flyability  # noqa: E402

from rlvstab.config.loader import load_vehicle  # noqa: E402
from rlvstab.missions import load_mission  # noqa: E402
from rlvstab.studies.store import Store  # noqa: E402


def _row(label, res, law, wall, mission) -> bool:
    rec = res.indicators["recovery"]
    tr = res.trajectory
    t_rec = res.indicators["events"]["reignition_s"]
    recov = tr.time_s >= (t_rec if t_rec is not None else np.inf)
    off = 180.0 - np.degrees(tr["alpha_eff_rad"])
    loaded = recov & (tr["q_pa"] > 2e3)
    fast = recov & (tr["speed_air_mps"] > 30.0)
    td = res.meta["outcome"] == "touchdown"
    vz, vxy, rxy = (rec[k] if td else float("nan") for k in
                    ("touchdown_vz_mps", "touchdown_vxy_mps", "touchdown_rxy_m"))
    ok = bool(td and abs(vz) <= 2.0 and vxy <= 1.0 and rxy <= 1.0
              and rec["propellant_margin_pct"] > 0.0)
    worst_q = off[loaded].max() if loaded.any() else float("nan")
    worst_v = off[fast].max() if fast.any() else float("nan")
    base_first = bool(worst_q <= 20.0 and worst_v <= 30.0)
    s = law.summary() if law is not None else {}
    fl = flyability(res, mission, law)
    print(f"| {label} | {res.meta['outcome']} | {vz:.2f} / {vxy:.3f} / {rxy:.3f} | "
          f"{'yes' if ok else 'NO'} | {worst_q:.1f} / {worst_v:.1f} | "
          f"{'yes' if base_first else 'NO'} | {rec['propellant_burnt_pct']:.2f} | "
          f"{s.get('replans')} ({s.get('failed_replans')}) | "
          f"{sum(s.get('replan_iterations', []))} | "
          f"{fl.get('max_turn_deg', float('nan')):.2f} / "
          f"{fl.get('max_dthrust_kn', float('nan')):.1f} | {fl.get('turn_over')} / "
          f"{fl.get('thrust_over')} | {fl.get('turn_limited')} / "
          f"{fl.get('thrust_limited')} / {fl.get('cone_exceeded')} of "
          f"{fl.get('commands')} | {wall:.2f} |", flush=True)
    return ok and base_first


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mission", default="drl")
    ap.add_argument("--pad-offset-m", type=float, default=None,
                    help="pad moved along the ground track, m (DRL default -8000)")
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    os.environ.setdefault("RLVSTAB_CACHE", "off")
    vehicle = load_vehicle()
    mission = load_mission(args.mission)
    mission = mission.replace(recovery=dataclasses.replace(mission.recovery,
                                                           guidance="convex"))
    offset = args.pad_offset_m
    if offset is None and args.mission == "drl":
        offset = -8000.0
    if offset is not None:
        mission = mission.replace(pad=dataclasses.replace(mission.pad, mode="ballistic",
                                                          offset_downrange_m=offset))
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} {platform.node()} "
          f"{os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}; {args.mission}, pad offset "
          f"{offset} m, kappa {np.degrees(mission.recovery.convex.cone_rad):.0f} deg")
    print("| flight | outcome | touchdown v_z / v_xy / r_xy (m/s, m/s, m) | landed | worst "
          "off base-first, Q > 2 kPa / v_air > 30 m/s (deg) | base first | recovery "
          "propellant (%) | re-plans (failed) | SCvx iterations | max axis turn (deg) / "
          "thrust step (kN) per sample | samples over the bounds (turn / thrust) | "
          "commands clipped (turn / thrust) / beyond kappa | wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    store = Store()
    good = 0
    total = 0
    cases = [("no wind", "none", None)] + [(f"severe, seed {k}", "severe", k)
                                           for k in range(1, args.seeds + 1)]
    for label, wind, seed in cases:
        t0 = time.perf_counter()
        res, law = convex_flight(vehicle, mission, store, wind, seed)
        good += _row(label, res, law, time.perf_counter() - t0, mission)
        total += 1
    for factor in (0.9, 1.1):
        t0 = time.perf_counter()
        res, law = scaled_drag_flight(vehicle, mission, store, factor)
        good += _row(f"truth C_D x{factor:g}", res, law, time.perf_counter() - t0, mission)
        total += 1
    print(f"{good}/{total} flights land base first; load at the end "
          f"{os.getloadavg()[0]:.1f}")
    return 0 if good == total else 1


if __name__ == "__main__":
    raise SystemExit(main())
