"""Convex powered-descent planner: cost per subproblem, iterations, time-of-flight search.

From the default DRL's re-ignition state (perfect attitude, no wind: 25 km, 1.41 km/s,
11.7 t), with the first stage's base-first drag (C_D at alpha_eff = 180 deg) and the
US 1976 atmosphere, the pad moved uprange along the ground track by each offset: the
minimum-propellant plan for the pointing cone kappa, its time of flight, propellant,
iterations, mean/max solver time per convex subproblem and the wall time of the search.

Run: ``python benchmarks/bench_convex.py [--kappa 20] [--nodes 40]``.
"""

from __future__ import annotations

import argparse
import math
import platform
import time

import numpy as np

from rlvstab.config.loader import load_vehicle
from rlvstab.environment.atmosphere import default_table
from rlvstab.guidance.convex import DescentSOCP, DescentSpec, plan_free_time
from rlvstab.missions import simulate_mission


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kappa", type=float, default=20.0, help="pointing cone, deg")
    ap.add_argument("--nodes", type=int, default=40)
    ap.add_argument("--offsets-km", default="0,5,10,15", help="pad moved uprange, km")
    args = ap.parse_args()
    veh = load_vehicle()
    res = simulate_mission(veh, "drl")
    tr = res.trajectory
    i = int(np.searchsorted(tr.time_s, res.indicators["events"]["reignition_s"]))
    r0 = np.array([tr[f"r_r_{a}_m"][i] for a in "xyz"])
    v0 = np.array([tr[f"v_r_{a}_mps"][i] for a in "xyz"])
    m0 = float(tr["mass_kg"][i])
    m_prop0 = veh.tanks.fuel_mass_kg + veh.tanks.oxidizer_mass_kg
    atm = default_table()
    table = veh.aero.first_stage

    def cd_base_first(mach):
        return table.coefficients(math.pi, mach)[0]

    spec = DescentSpec(isp_s=veh.engine.isp_s, thrust_min_n=veh.engine.thrust_min_n,
                       thrust_max_n=veh.engine.thrust_max_n, dry_mass_kg=veh.dry.mass_kg,
                       s_ref_m2=veh.aero.s_ref_m2,
                       pointing_half_angle_rad=math.radians(args.kappa))
    t0 = time.perf_counter()
    socp = DescentSOCP(spec, n_nodes=args.nodes)
    t_build = time.perf_counter() - t0
    print(f"# {time.strftime('%Y-%m-%d')} {platform.node()} {platform.processor() or ''} "
          f"python {platform.python_version()}")
    print(f"re-ignition: r_r = {np.round(r0, 1)} m, v_r = {np.round(v0, 1)} m/s, "
          f"m = {m0:.0f} kg; kappa = {args.kappa:g} deg, N = {args.nodes}; "
          f"problem built in {t_build:.2f} s")
    print("| pad uprange (km) | t_f (s) | propellant (% of initial) | iterations | "
          "subproblem mean / max (ms) | search wall (s) |")
    print("|---|---|---|---|---|---|")
    g = np.array([0.0, 0.0, -9.79])
    for off in (float(x) for x in args.offsets_km.split(",")):
        r = r0 + np.array([off * 1e3, 0.0, 0.0])
        t0 = time.perf_counter()
        plan, tried = plan_free_time(socp, r, v0, m0, g, atm.density_sound, cd_base_first,
                                     t_bounds_s=(40.0, 160.0), n_scan=7, n_refine=6)
        wall = time.perf_counter() - t0
        if plan is None:
            print(f"| {off:g} | infeasible ({len(tried)} times of flight tried) | | | | "
                  f"{wall:.1f} |")
            continue
        st = np.array(plan.solve_times_s) * 1e3
        print(f"| {off:g} | {plan.t_flight_s:.1f} | {100 * plan.propellant_kg / m_prop0:.2f} | "
              f"{plan.iterations} | {st.mean():.1f} / {st.max():.1f} | {wall:.1f} |")


if __name__ == "__main__":
    main()
