"""Wall time of the closed-loop 6-DOF DRL (``rlvstab.missions.closed_loop``).

Prints, in seconds:

* the first call (cold: vehicle load, perfect-attitude pad and gain schedule, closed-loop
  ballistic pad, then the flight) and the warm call (store filled: the flight alone,
  3 900 control steps at 10 Hz, RK4 with 4 right-hand sides of Eqs. (7)-(9) each);
* for scale, the perfect-attitude DRL (``simulate_mission``) timed in the same process,
  so that the ratio is meaningful on a loaded machine;
* best of ``N_REPEAT`` runs.

Usage: ``python benchmarks/bench_closed_loop.py`` (timing) or ``python
benchmarks/bench_closed_loop.py --sweep N [--mission drl]`` (issue 13's acceptance sweep:
no wind and severe Dryden gusts for seeds 1-N, one line per flight with the landing and the
flight-quality indicators of :mod:`rlvstab.missions.closed_loop_quality`, then a summary).
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rlvstab.config.loader import load_vehicle  # noqa: E402
from rlvstab.missions import simulate_mission  # noqa: E402
from rlvstab.studies import Store  # noqa: E402
from rlvstab.studies.schedules import simulate_closed_loop  # noqa: E402

N_REPEAT = 5


def main() -> None:
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPU, "
          f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.1f}")
    t0 = time.perf_counter()
    vehicle = load_vehicle()
    store = Store()
    res = simulate_closed_loop(vehicle, "drl", store=store)
    cold = time.perf_counter() - t0
    print(f"cold closed-loop DRL (load + pads + schedule + flight): {cold:.2f} s, "
          f"landed={res.landed}")
    best_cl = best_fly = best_pa = float("inf")
    for _ in range(N_REPEAT):
        t0 = time.perf_counter()
        res = simulate_closed_loop(vehicle, "drl", store=store)
        best_cl = min(best_cl, time.perf_counter() - t0)
        best_fly = min(best_fly, res.meta["wall_time_fly_s"])
        t0 = time.perf_counter()
        simulate_mission(vehicle, "drl", store=store)
        best_pa = min(best_pa, time.perf_counter() - t0)
    n = len(res.trajectory)
    print(f"warm closed-loop DRL (best of {N_REPEAT}): {best_cl:.3f} s total, "
          f"{best_fly:.3f} s in the step loop ({n} samples, "
          f"{1e6 * best_fly / n:.0f} us per 10 Hz step)")
    print(f"perfect-attitude DRL, same process (best of {N_REPEAT}): {best_pa:.3f} s "
          f"(closed loop / perfect = {best_cl / best_pa:.2f})")


def sweep(n_seeds: int, mission: str = "drl") -> None:
    """Acceptance sweep of issue 13 (module docstring)."""
    vehicle = load_vehicle()
    store = Store()
    rows = []
    for wind, seed in [("none", None)] + [("severe", s) for s in range(1, n_seeds + 1)]:
        res = simulate_closed_loop(vehicle, mission, wind, seed, store=store)
        rec, q = res.indicators["recovery"], res.indicators["control"]["quality"]
        ok = (res.landed and rec["touchdown_vxy_mps"] <= 1.0
              and q["touchdown_tilt_deg"] <= 5.0 and q["touchdown_rate_dps"] <= 5.0)
        rows.append((ok, q))
        td = ("-" if rec["touchdown_vz_mps"] is None else
              f"{rec['touchdown_vz_mps']:.2f}/{rec['touchdown_vxy_mps']:.2f}/"
              f"{rec['touchdown_rxy_m']:.2f}")
        print(f"{mission} {wind:6s} {seed!s:4s} landed={int(res.landed)} accept={int(ok)} "
              f"vz/vxy/rxy={td} off_q={q['off_base_first_q_deg']:.1f} "
              f"off_v30={q['off_base_first_airspeed_deg']:.1f} "
              f"at_limit={q['at_limit_pct']:.2f}% rev={q['limit_reversals']} "
              f"tilt={q['touchdown_tilt_deg']:.2f} rate={q['touchdown_rate_dps']:.2f}",
              flush=True)
    worst = {k: max(q[k] for _, q in rows) for k in
             ("off_base_first_q_deg", "off_base_first_airspeed_deg", "at_limit_pct",
              "limit_reversals", "touchdown_tilt_deg", "touchdown_rate_dps")}
    print(f"{sum(ok for ok, _ in rows)} of {len(rows)} meet the landing criteria; worst: "
          + ", ".join(f"{k} {v:.2f}" for k, v in worst.items()))


if __name__ == "__main__":
    if "--sweep" in sys.argv:
        args = sys.argv[sys.argv.index("--sweep") + 1:]
        mission = args[args.index("--mission") + 1] if "--mission" in args else "drl"
        sweep(int(args[0]), mission)
    else:
        main()
