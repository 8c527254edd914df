"""``rlvstab trim``: attitude trim under wind at one time of a mission, Eqs. (56)-(57),
key points of Fig. 15b and the corner cases of Fig. 16 (paper Sec. V.B).

This module parses and checks the flags, prints the flight condition and the key-point
tables, writes ``run_trim(...).to_dict()`` as JSON (issue 6) and draws the trim curves
(Figs. 15-16) and the Q-alpha wind sweep (Fig. 14).  The analysis is
:mod:`rlvstab.analysis.trim_study` (physics: :mod:`rlvstab.analysis.trim`); the trajectory
comes from :func:`rlvstab.studies.gains.load_result`.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path

import numpy as np

from rlvstab.analysis.trim_study import (
    check_limits,
    q_alpha_sweep,
    run_trim,
    trajectory_times,
    trim_plot_cases,
)
from rlvstab.cli import add_vehicle_argument
from rlvstab.errors import ConfigError

NAME = "trim"
HELP = "trim curves, key points and corner cases under wind at one time (Figs. 14-16)"
DESCRIPTION = ("Solve the pitch-moment balance of Eq. (56) for fin and TVC deflections under "
               "normal winds (Eq. 57) at time --t of a mission (default: the maximum "
               "recovery Q-alpha found on the trajectory), print the flight condition and the "
               "key points of Fig. 15b (with --corners also the 3x3 mu_alpha x mu_f corner "
               "cases of Fig. 16) and optionally write them as JSON and plot the curves.")

#: Most winds accepted in a --wind grid.
MAX_WINDS = 401


#: Values starting with "-" that are numbers or wind grids (``-15:45:5``), so that
#: ``--wind -15:45:5`` parses like ``--wind=-15:45:5`` (argparse otherwise takes it for an
#: option); also covers negative ``--t`` values.
_NEGATIVE_VALUE = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?(:[-+]?[\d.eE+-]*){0,2}$")


def add_arguments(p):
    """Options of ``rlvstab trim``."""
    p._negative_number_matcher = _NEGATIVE_VALUE   # argparse's hook for "-number" values
    p.add_argument("--t", type=float, default=None, metavar="T_S",
                   help="time of the trajectory, s (default: the time of maximum recovery "
                        "Q-alpha found on the trajectory; the paper uses 288 and 335 s)")
    p.add_argument("--mission", default="drl",
                   help="drl, rtls or a mission TOML file (default: drl)")
    p.add_argument("--attitude", default="perfect", choices=("perfect", "closed-loop"),
                   help="trajectory (default: perfect attitude; the paper's Figs. 14-16 use "
                        "the closed-loop DRL)")
    p.add_argument("--wind", default="-15:45:5", metavar="START:STOP:STEP",
                   help="normal wind grid v_w of Eq. (57), m/s, stop included "
                        "(default -15:45:5); a single number is one wind")
    p.add_argument("--fin-max", type=float, default=30.0, dest="fin_max",
                   help="fin authority for key points (3)-(5), deg (default 30; at most the "
                        "fin range, the vehicle's mechanical limit)")
    p.add_argument("--tvc-max", type=float, default=15.0, dest="tvc_max",
                   help="TVC authority for key points (4)-(5), deg (default 15; at most the "
                        "gimbal limit)")
    p.add_argument("--split-tvc", type=float, default=10.0, dest="split_tvc",
                   help="TVC deflection of split point (2), deg (default 10)")
    p.add_argument("--corners", action="store_true",
                   help="also the 3x3 grid of mu_alpha, mu_f scales {0.7, 1, 1.3} (Fig. 16)")
    add_vehicle_argument(p)
    p.add_argument("--json", metavar="PATH", help="write the analysis as JSON (issue 6 shape)")
    p.add_argument("--plot", metavar="PATH",
                   help="write the trim curves (.png, .svg or .pdf) and, beside it, "
                        "<name>-qalpha<ext> with the Q-alpha wind sweep (Fig. 14)")


# --------------------------------------------------------------------------------------
# Flags
# --------------------------------------------------------------------------------------

def parse_wind_grid(text: str, flag: str = "--wind") -> np.ndarray:
    """Parse ``start:stop:step`` (stop included when on the grid) or a single number, m/s.

    Raises
    ------
    ConfigError
        Not numbers, step <= 0, start > stop (reversed), an empty grid, too many winds.
    """
    s = str(text).strip()
    parts = s.split(":")
    try:
        nums = [float(x) for x in parts]
    except ValueError:
        raise ConfigError(f"expected START:STOP:STEP in m/s (e.g. -15:45:5) or one number, "
                          f"got {text!r}", source=flag, value=text) from None
    if not all(math.isfinite(x) for x in nums):
        raise ConfigError(f"wind values must be finite, got {text!r}", source=flag, value=text)
    if len(nums) == 1:
        return np.array(nums)
    if len(nums) != 3:
        raise ConfigError(f"expected START:STOP:STEP (three numbers), got {text!r}",
                          source=flag, value=text)
    start, stop, step = nums
    if step <= 0:
        raise ConfigError(f"step must be > 0 m/s, got {step:g} (give start <= stop, e.g. "
                          "-15:45:5)", source=flag, value=text)
    if start > stop:
        raise ConfigError(f"reversed grid: start {start:g} > stop {stop:g} m/s (the grid must "
                          "increase, e.g. -15:45:5)", source=flag, value=text)
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > MAX_WINDS:
        raise ConfigError(f"{n} winds: at most {MAX_WINDS} allowed (increase the step)",
                          source=flag, value=text)
    return start + step * np.arange(n)


# --------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------

def _deg(v):
    return "not trimmable" if v is None or not math.isfinite(v) else f"{math.degrees(v):.2f}"


def _wind(both, pos, neg, cap):
    if both is None or not math.isfinite(both):
        return "not trimmable"
    def one(v):
        return f">={cap:g}" if v >= cap else f"{v:.1f}"
    s = one(both)
    return f"{s} (+{one(pos)}/-{one(neg)})" if math.isfinite(pos) and math.isfinite(neg) else s


def format_condition(cond) -> str:
    """One block describing the flight condition."""
    return (f"flight condition at t = {cond.t_s:.1f} s ({cond.configuration}): "
            f"Q = {cond.q_pa / 1e3:.2f} kPa, Mach {cond.mach:.2f}, "
            f"alpha0 = {math.degrees(cond.alpha0_rad):.2f} deg, |v_air| = "
            f"{cond.airspeed_mps:.1f} m/s, T = {cond.thrust_n / 1e3:.1f} kN\n"
            f"  x_CG = {cond.x_cg_m:.3f} m, x_CP = {cond.x_cp_m:.3f} m, x_PVP = "
            f"{cond.x_pvp_m:.3f} m, x_fin = {cond.x_fin_m:.3f} m, S_ref = {cond.s_ref_m2:.3f} "
            f"m^2, S_fin = {cond.s_fin_m2:.3f} m^2, C_fin_max = {cond.c_fin_max:g}")


def format_key_points(an, split_tvc_deg: float = 10.0) -> str:
    """The key-point table: nominal and each corner (named corners labelled)."""
    kp0 = an.key_points
    head = ("case", "(1) fin deg", "(2) TVC/fin deg", "(3) fins m/s", "(4) fin fixed+TVC m/s",
            "(5) both m/s")
    rows = []

    def row(name, kp):
        cap = kp.wind_search_max_mps
        split = ("not trimmable" if not math.isfinite(kp.split_fin_rad) else
                 f"{math.degrees(kp.split_tvc_rad):.1f} / {math.degrees(kp.split_fin_rad):.2f}")
        return (name, _deg(kp.fin_only_no_wind_rad), split,
                _wind(kp.max_wind_fins_only_mps, kp.max_wind_fins_only_pos_mps,
                      kp.max_wind_fins_only_neg_mps, cap),
                _wind(kp.max_wind_fixed_fin_tvc_mps, kp.max_wind_fixed_fin_tvc_pos_mps,
                      kp.max_wind_fixed_fin_tvc_neg_mps, cap),
                _wind(kp.max_wind_both_mps, kp.max_wind_both_pos_mps, kp.max_wind_both_neg_mps,
                      cap))

    rows.append(row("nominal", kp0))
    for c in an.corners:
        name = f"mu_a x{c.mu_alpha_scale:g} mu_f x{c.mu_f_scale:g}"
        if c.label:
            name += f" [{c.label.split(':')[0]}]"
        rows.append(row(name, c.key_points))
    w = [max(len(r[j]) for r in (head, *rows)) for j in range(len(head))]
    lines = [f"key points (fin authority {math.degrees(kp0.fin_max_rad):g} deg, TVC "
             f"{math.degrees(kp0.tvc_max_rad):g} deg, split TVC "
             f"{split_tvc_deg:g} deg; fin range {math.degrees(kp0.fin_range_rad):g} deg); "
             "winds: both signs (+positive/-negative):"]
    lines += ["  ".join(r[j].ljust(w[j]) for j in range(len(head))) for r in (head, *rows)]
    lines.insert(2, "-" * len(lines[1]))
    notes = list(kp0.notes)
    if notes:
        lines.append("notes: " + "; ".join(notes))
    return "\n".join(lines)


def q_alpha_path(plot) -> Path:
    """``<name>-qalpha<ext>`` beside the ``--plot`` file: the Q-alpha wind sweep (Fig. 14)."""
    p = Path(plot)
    return p.with_name(f"{p.stem}-qalpha{p.suffix}")


def run(args) -> int:
    """Entry point."""
    from rlvstab.analysis.gain_study import trajectory_columns
    from rlvstab.commands.gains import _check_outputs
    from rlvstab.config.loader import load_vehicle
    from rlvstab.studies.gains import load_result

    winds = parse_wind_grid(args.wind)
    _check_outputs(args, *([q_alpha_path(args.plot)] if args.plot else []))
    vehicle = load_vehicle(args.vehicle)
    check_limits(vehicle, args.fin_max, args.tvc_max, args.split_tvc)
    res, desc = load_result(vehicle, args.mission, args.attitude)
    cols = trajectory_columns(res.trajectory)
    events = dict(res.trajectory.events)
    print(f"trajectory: {desc}")
    times = trajectory_times(cols, events)
    t = args.t
    re_s = times["reignition_s"]
    if t is None:
        t = times["max_recovery_q_alpha_s"]
        if t is None:
            raise ConfigError("the trajectory has no recovery burn to take the maximum "
                              "recovery Q-alpha from; give the time explicitly", source="--t")
        print(f"t = {t:.1f} s: maximum recovery Q-alpha found on the trajectory (re-ignition "
              f"at {re_s:.1f} s; the paper: 335 s and 288 s)")
    elif not math.isfinite(t):
        raise ConfigError(f"must be a finite time in s, got {t!r}", source="--t", value=t)
    an, c_n = run_trim(vehicle, cols, events, t, winds, args.fin_max, args.tvc_max,
                       args.split_tvc, args.corners)
    print(format_condition(an.condition))
    if an.condition.thrust_n <= 0:
        print("  engine off at this time: the TVC has no authority (points (2) and (4) are "
              "the fin-only values / not trimmable)")
    print(f"winds: {winds.size} from {winds[0]:g} to {winds[-1]:g} m/s; trimmable within the "
          f"ranges for {sum(1 for c in an.curves.to_list() if c['fin_deg'])} of them")
    print()
    print(format_key_points(an, args.split_tvc))
    if args.json:
        from rlvstab.io_utils import write_json
        write_json(args.json, an.to_dict())
        print(f"wrote {args.json}", file=sys.stderr)
    if args.plot:
        from rlvstab.reporting.figures import save_figure
        from rlvstab.reporting.figures.trim import q_alpha_sweep_figure, trim_figure
        save_figure(trim_figure(trim_plot_cases(an, c_n)), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
        qpath = q_alpha_path(args.plot)
        sweep = q_alpha_sweep(cols, events, winds)
        save_figure(q_alpha_sweep_figure(sweep, phases=res.trajectory.phases,
                                         mark_t_s=float(t)), qpath)
        print(f"wrote {qpath}", file=sys.stderr)
    return 0
