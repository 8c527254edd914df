"""Benchmark of the trim analysis (issue 6): nominal grid 121 fin x 61 TVC x 13 winds with
all nine (mu_alpha, mu_f) corners, key points included, on the default vehicle's first-stage
aero table at a recovery condition like the paper's maximum Q alpha (335 s).

Run: ``/work/venv/bin/python benchmarks/bench_trim.py``.  Target: < 0.5 s.
"""

from __future__ import annotations

import math
import platform
import time

import numpy as np

from rlvstab.analysis import trim


def main() -> None:
    from rlvstab import load_vehicle

    veh = load_vehicle()
    table = veh.aero.first_stage
    cond = trim.FlightCondition(
        t_s=335.0, q_pa=30e3, mach=0.8, alpha0_rad=math.radians(172.0), airspeed_mps=270.0,
        thrust_n=250e3, x_cg_m=8.0, x_cp_m=float(table.coefficients(math.radians(8), 0.8)[2]),
        x_pvp_m=veh.engine.x_pvp_m, x_fin_m=veh.fins.x_fin_m, s_ref_m2=veh.aero.s_ref_m2,
        s_fin_m2=veh.fins.area_m2, c_fin_max=veh.fins.c_fin_max)
    c_n = table.c_n
    fin_max, tvc_max = veh.fins.max_deflection_rad, veh.engine.tvc_max_rad   # the one source

    def x_cp(a, m):
        return table.coefficients_array(a, m)[2]

    winds = np.arange(-15.0, 46.0, 5.0)            # 13 winds
    for label, xcp in (("constant x_cp", None), ("x_cp(alpha) from the table", x_cp)):
        best = math.inf
        for _ in range(5):
            t0 = time.perf_counter()
            res = trim.analyse_trim(cond, c_n, wind_mps=winds, corners=True, x_cp=xcp,
                                    residual_grid=True, fin_max_rad=fin_max,
                                    tvc_max_rad=tvc_max)
            best = min(best, time.perf_counter() - t0)
        kp = res.key_points.to_dict()
        print(f"trim, 121 fin x 61 TVC x 13 winds, nominal + 9 corners (curves, residual grid,"
              f" key points), {label}: {best * 1e3:.1f} ms (best of 5)")
        print("  nominal key points:", {k: (round(v, 2) if isinstance(v, float) else v)
                                        for k, v in kp.items() if k != "notes"})
    bench_schedule()
    print(f"machine: {platform.processor() or platform.machine()}, python "
          f"{platform.python_version()}, numpy {np.__version__}")


def bench_schedule(n: int = 3901) -> None:
    """For reference: gain schedule and linear analysis on a 3 901-point schedule."""
    from rlvstab.analysis import gains, linear

    t = np.linspace(0.0, 390.0, n)
    mu = 30.0 * np.sin(t / 30.0)
    t0 = time.perf_counter()
    import control  # noqa: F401  (import cost, paid once per process)
    t_imp = time.perf_counter() - t0
    rows = []
    for label, fn in (
            ("gain_schedule, closed form only", lambda: gains.gain_schedule(t, mu,
                                                                            verify_points=0)),
            ("gain_schedule, + control.acker on 16 points",
             lambda: gains.gain_schedule(t, mu, verify_points=16)),
            ("gain_schedule, + control.acker on all points",
             lambda: gains.gain_schedule(t, mu, verify_points=n)),
    ):
        best = min(_timed(fn) for _ in range(3))
        rows.append((label, best))
    sched = gains.gain_schedule(t, mu, verify_points=0)
    for label, vp in (("linear_analysis, closed form only", 0),
                      ("linear_analysis, + control.stability_margins/poles on 16 points", 16)):
        best = min(_timed(lambda: linear.linear_analysis(sched, verify_points=vp))
                   for _ in range(3))
        rows.append((label, best))
    print(f"import control: {t_imp * 1e3:.0f} ms (once per process)")
    for label, sec in rows:
        print(f"{label} ({n} points): {sec * 1e3:.1f} ms")


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
