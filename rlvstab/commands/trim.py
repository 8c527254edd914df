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
from typing import TYPE_CHECKING

from rlvstab.cli import add_vehicle_argument
from rlvstab.commands.common import add_guidance_argument
from rlvstab.errors import ConfigError

if TYPE_CHECKING:
    import numpy as np

# numpy and the analysis are imported where they are used, not at start-up: the CLI
# imports every command module to list them (``rlvstab --help``, :mod:`rlvstab.cli`).

NAME = "trim"
#: OpenBLAS threads (:func:`rlvstab.cli.limit_blas_threads`): one, for arrays of a few
#: thousand samples; a second thread would only spin through this short command.
BLAS_THREADS = 1
HELP = "trim curves, key points and corner cases under wind at one time (Figs. 14-16)"
DESCRIPTION = ("Solve the pitch-moment balance of Eq. (56) for fin and TVC deflections under "
               "normal winds (Eq. 57) at time --t (or --at) of a mission flown in closed loop "
               "(default: the maximum recovery Q-alpha found on the trajectory), print the "
               "trajectory used, the flight condition and the "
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
    from rlvstab.analysis.trim_study import AT_TIMES

    p._negative_number_matcher = _NEGATIVE_VALUE   # argparse's hook for "-number" values
    when = p.add_mutually_exclusive_group()
    when.add_argument("--t", type=float, default=None, metavar="T_S",
                      help="time of the trajectory, s (the paper uses 288 and 335 s)")
    when.add_argument("--at", choices=tuple(AT_TIMES), default=None,
                      help="a time found on the trajectory: the re-ignition or the maximum "
                           "recovery Q-alpha (default when --t is not given: max-qalpha)")
    p.add_argument("--mission", default="drl",
                   help="drl, rtls or a mission TOML file (default: drl)")
    p.add_argument("--attitude", default="closed-loop", choices=("closed-loop", "perfect"),
                   help="trajectory (default: closed loop, as the paper's Figs. 14-16)")
    p.add_argument("--wind", default="-15:45:5", metavar="START:STOP:STEP",
                   help="normal wind grid v_w of Eq. (57), m/s, stop included "
                        "(default -15:45:5); a single number is one wind")
    p.add_argument("--fin-max", type=float, default=None, dest="fin_max",
                   help="fin authority for key points (1)-(5), deg (default and at most: the "
                        "vehicle file's fin limit; the paper supposes 30)")
    p.add_argument("--tvc-max", type=float, default=None, dest="tvc_max",
                   help="TVC authority for key points (4)-(5), deg (default and at most: the "
                        "vehicle file's gimbal limit)")
    p.add_argument("--split-tvc", type=float, default=10.0, dest="split_tvc",
                   help="TVC deflection of split point (2), deg (default 10)")
    p.add_argument("--corners", action="store_true",
                   help="also the 3x3 grid of mu_alpha, mu_f scales {0.7, 1, 1.3} (Fig. 16)")
    add_guidance_argument(p)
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
    import numpy as np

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

#: Key-point table columns: (header, key of ``KeyPoints.to_dict()``).
_COLUMNS = (("(1) fin deg", "fin_only_no_wind_deg"), ("(3) fins", "max_wind_fins_only_mps"),
            ("(4) fin fixed+TVC", "max_wind_fixed_fin_tvc_mps"),
            ("(5) both", "max_wind_both_mps"))


def _wind(kp: dict, key: str) -> str:
    """A wind key point with its one-sign parts: ``16.0 m/s (+16.0/-40.2)``."""
    from rlvstab.analysis.trim import key_point_text

    text = key_point_text(kp, key)
    if not text[0].isdigit():
        return text
    pos, neg = (key.replace("_mps", s) for s in ("_pos_mps", "_neg_mps"))
    part = [key_point_text(kp, k).replace(" m/s (search limit)", "") for k in (pos, neg)]
    return f"{text} m/s (+{part[0]}/-{part[1]})"


def _split(kp: dict) -> str:
    from rlvstab.analysis.trim import key_point_text

    if kp["split_fin_deg"] is None:
        return key_point_text(kp, "split_fin_deg")
    return f"{kp['split_tvc_deg']:.1f} / {kp['split_fin_deg']:.2f}"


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
    from rlvstab.analysis.trim import key_point_text

    kp0 = an.key_points
    head = ("case", "(1) fin deg", "(2) TVC/fin deg", "(3) fins", "(4) fin fixed+TVC",
            "(5) both")
    rows = []

    def row(name, kp):
        d = kp.to_dict()
        return (name, key_point_text(d, "fin_only_no_wind_deg", 2), _split(d),
                *(_wind(d, k) for _, k in _COLUMNS[1:]))

    rows.append(row("nominal", kp0))
    for c in an.corners:
        name = f"mu_a x{c.mu_alpha_scale:g} mu_f x{c.mu_f_scale:g}"
        if c.label:
            name += f" [{c.label.split(':')[0]}]"
        rows.append(row(name, c.key_points))
    w = [max(len(r[j]) for r in (head, *rows)) for j in range(len(head))]
    lines = [f"key points (fin authority {math.degrees(kp0.fin_max_rad):g} deg, TVC "
             f"{math.degrees(kp0.tvc_max_rad):g} deg: the vehicle file's limits unless "
             f"--fin-max/--tvc-max; split TVC {split_tvc_deg:g} deg); winds: both signs "
             "(+positive/-negative):"]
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


def _time(args, cols, events, vehicle) -> tuple[float, str]:
    """The analysed time and how it was chosen."""
    from rlvstab.analysis.trim_study import time_at

    if args.t is not None:
        if not math.isfinite(args.t):
            raise ConfigError(f"must be a finite time in s, got {args.t!r}", source="--t",
                              value=args.t)
        return float(args.t), "--t"
    at = args.at or "max-qalpha"
    t = time_at(at, cols, events, vehicle)
    what = {"reignition": "re-ignition (first thrust of the recovery burn)",
            "max-qalpha": "maximum recovery Q-alpha (median-smoothed, away from transients, "
                          "manoeuvres and actuator saturation)"}[at]
    print(f"t = {t:.1f} s: {what} found on the trajectory (the paper: 288 s re-ignition, "
          "335 s max Q-alpha)")
    return t, "--at"


def run(args) -> int:
    """Entry point."""
    from rlvstab.analysis.gain_study import trajectory_columns
    from rlvstab.analysis.trim_study import (
        check_limits,
        q_alpha_sweep,
        run_trim,
        trim_plot_cases,
    )
    from rlvstab.commands.gains import _check_outputs
    from rlvstab.config.loader import load_vehicle
    from rlvstab.studies.gains import load_result

    winds = parse_wind_grid(args.wind)
    _check_outputs(args, *([q_alpha_path(args.plot)] if args.plot else []))
    vehicle = load_vehicle(args.vehicle)
    check_limits(vehicle, args.fin_max, args.tvc_max, args.split_tvc)
    res, desc = load_result(vehicle, args.mission, args.attitude, guidance=args.guidance)
    cols = trajectory_columns(res.trajectory)
    events = dict(res.trajectory.events)
    print(f"trajectory: {desc}")
    t, source = _time(args, cols, events, vehicle)
    an, c_n = run_trim(vehicle, cols, events, t, winds, args.fin_max, args.tvc_max,
                       args.split_tvc, args.corners, source=source)
    print(format_condition(an.condition))
    print(f"winds: {winds.size} from {winds[0]:g} to {winds[-1]:g} m/s; trimmable within the "
          f"ranges for {sum(1 for c in an.curves.to_list() if c['fin_deg'])} of them")
    print()
    print(format_key_points(an, args.split_tvc))
    if args.json:
        from rlvstab.io_utils import write_json
        write_json(args.json, dict(an.to_dict(), trajectory=desc))  # names the guidance
        print(f"wrote {args.json}", file=sys.stderr)
    if args.plot:
        from rlvstab.reporting.figures import save_figure
        from rlvstab.reporting.figures.trim import q_alpha_sweep_figure, trim_figure
        save_figure(trim_figure(trim_plot_cases(an, c_n)), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
        qpath = q_alpha_path(args.plot)
        sweep = q_alpha_sweep(cols, events, winds, vehicle)
        save_figure(q_alpha_sweep_figure(sweep, phases=res.trajectory.phases,
                                         mark_t_s=float(t)), qpath)
        print(f"wrote {qpath}", file=sys.stderr)
    return 0
