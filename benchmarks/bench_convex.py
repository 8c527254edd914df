"""Convex powered-descent guidance: cost per subproblem, the first plan, full flights.

1. From the default DRL's nominal re-ignition state (perfect attitude, no wind, the pad
   moved uprange by ``--pad-offset-m``), the time-of-flight search with the stage's lift
   (the law's first plan): convex subproblems, solver time per subproblem (mean / median /
   max), the rest of an SCvx iteration (linearisation, assembly), wall time.
2. Full missions under perfect attitude with ``[recovery] guidance = "convex"``: cold (a
   fresh memo: the search runs) and warm (the same memo, median of ``--reps`` runs: the
   first plan is a memo hit), the re-plans and their SCvx iterations, and the warm
   ``ctv-drag`` flight of the same mission in the same process (the ratio); the
   flyability of the commands (:func:`flyability`: largest body-axis turn and thrust
   step per 0.1 s sample, samples over the rate bounds, commands the follower's rate
   limits clipped).

Run: ``python benchmarks/bench_convex.py [--pad-offset-m -8000] [--reps 3]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import clarabel
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "fixtures"))
from convex_flights import convex_flight  # noqa: E402

from rlvstab.config.loader import load_vehicle  # noqa: E402
from rlvstab.guidance.convex import linearise  # noqa: E402
from rlvstab.missions import load_mission  # noqa: E402
from rlvstab.missions.convex_law import ConvexLaw  # noqa: E402
from rlvstab.missions.runner import build_setup, recovery_pad  # noqa: E402
from rlvstab.studies.store import Store  # noqa: E402


def flyability(res, mission, law=None) -> dict:
    """Flyability of a flight's recovery commands from its trajectory (perfect attitude:
    the body axis is the commanded thrust direction), per sample step from the sample
    before re-ignition (the body axis then) to touchdown.

    ``max_turn_deg`` (largest turn of the body axis, from theta/psi as unit vectors),
    ``max_dthrust_kn`` (largest thrust change, ignition and cut-off excepted),
    ``turn_over`` / ``thrust_over`` (steps above the mission's bounds times the interval,
    + 1e-6 relative), and from the law the commands its rate limits clipped."""
    tr = res.trajectory
    from rlvstab.missions.setup import PHASES
    rec = np.nonzero(tr["phase"] >= PHASES.index("recovery"))[0]
    if not len(rec):
        return {}
    i = np.arange(rec[0] - 1, len(tr.time_s) - 1)
    dt = np.diff(tr.time_s)[i]
    th, ps = tr["theta_rad"], tr["psi_rad"]
    x = np.column_stack([np.cos(th) * np.cos(ps), np.cos(th) * np.sin(ps), np.sin(th)])
    turn = np.arccos(np.clip(np.einsum("ki,ki->k", x[i + 1], x[i]), -1.0, 1.0))
    thrust = tr["thrust_n"]
    on = (thrust[i] > 0.0) & (thrust[i + 1] > 0.0)
    dthr = np.abs(thrust[i + 1] - thrust[i])
    c = mission.recovery.convex
    out = {"max_turn_deg": float(np.degrees(turn.max())),
           "max_dthrust_kn": float(dthr[on].max() / 1e3) if on.any() else 0.0,
           "turn_over": int(np.sum(turn > c.turn_rate_rad_s * dt * (1 + 1e-6))),
           "thrust_over": int(np.sum(on & (dthr > c.thrust_rate_nps * dt * (1 + 1e-6)))),
           "steps": int(len(i))}
    if law is not None:
        s = law.summary()
        out.update({k: s.get(k) for k in ("commands", "turn_limited", "thrust_limited",
                                          "cone_exceeded")})
    return out


def _mission(name: str, law: str, offset_m: float | None):
    m = load_mission(name)
    m = m.replace(recovery=dataclasses.replace(m.recovery, guidance=law))
    if offset_m is not None:
        m = m.replace(pad=dataclasses.replace(m.pad, mode="ballistic",
                                              offset_downrange_m=offset_m))
    return m


def _first_plan_cost(vehicle, mission) -> None:
    plan_r = recovery_pad(vehicle, mission)
    setup = build_setup(vehicle, mission, pad=plan_r.pad)
    setup.nominal_reignition = plan_r.ballistic["reignition"]
    law = ConvexLaw(setup, mission.recovery, n_nodes=mission.recovery.convex.n_nodes)
    r, v, m, g = law._nominal_start()
    t0 = time.perf_counter()
    plan = law._search(r, v, m, g)
    wall = time.perf_counter() - t0
    if plan is None:
        print(f"first plan: infeasible ({wall:.1f} s)")
        return
    st = np.asarray(plan.solve_times_s) * 1e3
    print(f"first plan (t_f search, 9 times of flight, N = {law.n_nodes}): wall {wall:.2f} s; "
          f"best t_f {plan.t_s[-1]:.1f} s, propellant {plan.propellant_kg:.0f} kg, "
          f"{plan.iterations} subproblems at that t_f")
    print(f"  per subproblem at that t_f: Clarabel {st.mean():.1f} mean / "
          f"{np.median(st):.1f} median / {st.max():.1f} max ms; whole SCvx iteration "
          f"{1e3 * plan.wall_time_s / plan.iterations:.1f} ms")
    # CPU time of one subproblem about the converged plan, by part (20 repetitions)
    ref = {"r": plan.r_m, "v": plan.v_mps, "u": plan.u_mps2, "m": plan.m_kg}
    socp, reps = law.socp, 20
    parts = {
        "linearisation": lambda: linearise(ref, law.spec, law.atmosphere, law.cd_of_mach,
                                           coefficients=law.coefficients)}
    lin = parts["linearisation"]()
    kw = dict(r0_m=r, v0_mps=v, m0_kg=m, t_flight_s=plan.t_s[-1], g_mps2=g, ref=ref, lin=lin)
    parts["assembly"] = lambda: socp.assemble(socp.coefficients(**kw))
    data = parts["assembly"]()
    parts["Clarabel"] = lambda: clarabel.DefaultSolver(*data, socp.settings).solve()
    cpu = {}
    for name, fn in parts.items():
        c0 = time.process_time()
        for _ in range(reps):
            fn()
        cpu[name] = 1e3 * (time.process_time() - c0) / reps
    print("  CPU per subproblem: " + ", ".join(f"{k} {x:.1f} ms" for k, x in cpu.items())
          + f"; total {sum(cpu.values()):.1f} ms")


def _fly(vehicle, mission, store):
    """``(wall s, CPU s, MissionResult, law)`` of one flight."""
    t0, c0 = time.perf_counter(), time.process_time()
    res, law = convex_flight(vehicle, mission, store)
    return time.perf_counter() - t0, time.process_time() - c0, res, law


def _flights(vehicle, name: str, offset_m, reps: int) -> None:
    store = Store()
    conv = _mission(name, "convex", offset_m)
    cold, _, res, law = _fly(vehicle, conv, store)
    runs = [_fly(vehicle, conv, store) for _ in range(reps)]
    _, _, res, law = runs[-1]
    ctv = _mission(name, "ctv-drag", offset_m)
    _fly(vehicle, ctv, store)
    ctv_runs = [_fly(vehicle, ctv, store) for _ in range(reps)]
    ctv_w = statistics.median(x[0] for x in ctv_runs)
    ctv_cpu = statistics.median(x[1] for x in ctv_runs)
    warm, warm_cpu = [x[0] for x in runs], [x[1] for x in runs]
    rec = res.indicators["recovery"]
    s = law.summary()
    w, cpu = statistics.median(warm), statistics.median(warm_cpu)
    fl = flyability(res, conv, law)
    print(f"| {name} | {offset_m if offset_m is not None else 'file'} | "
          f"{res.meta['outcome']} | {rec['touchdown_vz_mps'] or float('nan'):.2f} / "
          f"{rec['touchdown_vxy_mps'] or float('nan'):.3f} / "
          f"{rec['touchdown_rxy_m'] or float('nan'):.3f} | {cold:.2f} | {w:.2f} ({cpu:.2f}) | "
          f"{ctv_w:.3f} ({ctv_cpu:.3f}) | {w / ctv_w:.1f} ({cpu / ctv_cpu:.1f}) | "
          f"{s.get('replans')} ({s.get('failed_replans')} "
          f"failed) | {sum(s.get('replan_iterations', []))} | "
          f"{s.get('replan_solver_s', 0.0):.2f} | {rec['propellant_burnt_pct']:.2f} | "
          f"{fl.get('max_turn_deg', float('nan')):.2f} / "
          f"{fl.get('max_dthrust_kn', float('nan')):.1f} | {fl.get('turn_over')} / "
          f"{fl.get('thrust_over')} of {fl.get('steps')} | {fl.get('turn_limited')} / "
          f"{fl.get('thrust_limited')} of {fl.get('commands')} |")


def _campaign(runs: int, workers: int, offset_m: float) -> None:
    """A severe-wind DRL campaign with the convex law, through the campaign driver."""
    import shutil
    import tempfile
    from pathlib import Path

    from rlvstab.campaign import Campaign, run_campaign
    from rlvstab.campaign.run import CampaignInputs
    tmp = Path(tempfile.mkdtemp(prefix="bench-convex-mc-"))
    try:
        mission = _mission("drl", "convex", offset_m)
        inputs = CampaignInputs(load_vehicle(), mission)
        t0 = time.perf_counter()
        res = run_campaign(Campaign(mission="drl", wind="severe", runs=runs, seed=1), None,
                           tmp / "mc", workers=workers, progress=False, inputs=inputs,
                           memo=Store())
        wall = time.perf_counter() - t0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"campaign: {runs} severe-wind DRL runs on {workers} workers in {wall:.1f} s "
          f"(first plan and nominal flight included), run_one {res.run_time_s:.2f} s, "
          f"landed {res.summary['landed']}/{runs}, failed {res.failed}; 1000 runs ~ "
          f"{1000 * res.run_time_s / workers / 60:.1f} min")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pad-offset-m", type=float, default=-8000.0,
                    help="DRL pad moved along the ground track, m (negative: uprange)")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--skip-search", action="store_true")
    ap.add_argument("--skip-flights", action="store_true")
    ap.add_argument("--campaign", type=int, default=0, metavar="N",
                    help="also time an N-run severe-wind campaign on --workers workers")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    os.environ.setdefault("RLVSTAB_CACHE", "off")
    vehicle = load_vehicle()
    load = os.getloadavg()[0]
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} {platform.node()} "
          f"{os.cpu_count()} CPUs, python {platform.python_version()}, load {load:.1f}")
    if not args.skip_search:
        _first_plan_cost(vehicle, _mission("drl", "convex", args.pad_offset_m))
    if args.campaign:
        _campaign(args.campaign, args.workers, args.pad_offset_m)
    if args.skip_flights:
        return
    print("| mission | pad offset (m) | outcome | touchdown v_z / v_xy / r_xy | cold (s) | "
          "warm wall (CPU) (s) | ctv-drag warm wall (CPU) (s) | ratio | re-plans | "
          "SCvx iterations | re-plan solver (s) | recovery propellant (%) | max axis "
          "turn (deg) / thrust step (kN) per sample | samples over the bounds (turn / "
          "thrust) | commands rate-limited (turn / thrust) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    _flights(vehicle, "drl", args.pad_offset_m, args.reps)
    _flights(vehicle, "rtls", None, args.reps)
    print(f"load at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
