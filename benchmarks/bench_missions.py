#!/usr/bin/env python3
"""Wall time of the full perfect-attitude missions (issue 4 targets: DRL < 0.5 s, RTLS < 0.7 s).

Prints, for each mission, the best and median of N runs with the recovery pad already
placed (the pad is computed once per vehicle/mission and kept in a Store, as in a
Monte-Carlo campaign), the cold first run including the pad computation, the number of steps and the
real-time factor.  Ratios measured in one run are what to compare on a noisy machine.
"""

import argparse
import platform
import statistics
import time

from rlvstab import load_vehicle
from rlvstab.missions import simulate_mission
from rlvstab.studies import Store


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    vehicle = load_vehicle()
    print(f"machine: {platform.processor() or platform.machine()}, python "
          f"{platform.python_version()}")
    for mission in ("drl", "rtls"):
        store = Store()
        t = time.perf_counter()
        res = simulate_mission(vehicle, mission, store=store)
        cold = time.perf_counter() - t
        times = []
        for _ in range(args.runs):
            t = time.perf_counter()
            res = simulate_mission(vehicle, mission, store=store)
            times.append(time.perf_counter() - t)
        flight_s = float(res.trajectory.time_s[-1])
        best, med = min(times), statistics.median(times)
        print(f"{mission}: {len(res.trajectory.time_s)} steps, {flight_s:.1f} s of flight; "
              f"cold (with pad) {cold:.3f} s; warm best {best:.3f} s, median {med:.3f} s; "
              f"real-time factor {flight_s / med:.0f}x; landed {res.landed}")


if __name__ == "__main__":
    main()
