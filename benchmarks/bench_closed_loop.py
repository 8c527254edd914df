"""Wall time of the closed-loop 6-DOF DRL (``rlvstab.missions.closed_loop``).

Prints, in seconds:

* the first call (cold: vehicle load, perfect-attitude pad and gain schedule, closed-loop
  ballistic pad, then the flight) and the warm call (store filled: the flight alone,
  3 900 control steps at 10 Hz, RK4 with 4 right-hand sides of Eqs. (7)-(9) each);
* for scale, the perfect-attitude DRL (``simulate_mission``) timed in the same process,
  so that the ratio is meaningful on a loaded machine;
* best of ``N_REPEAT`` runs.

Usage: ``python benchmarks/bench_closed_loop.py``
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


if __name__ == "__main__":
    main()
