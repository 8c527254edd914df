"""``rlvstab gains``: effectiveness histories, pole-placement gain schedule and linear
stability analysis along a mission trajectory (paper Sec. IV.A, Eqs. 50-52, Fig. 8).

This module parses the options, prints and writes.  The trajectory is chosen and flown by
:func:`rlvstab.studies.gains.load_result` (the closed loop by default, as the paper's
Sec. IV.A; ``--attitude perfect`` for the other; the on-disk cache is keyed on every
input, so a repeated command does not re-simulate) or iterated by
:func:`rlvstab.studies.gains.iterate`; the analysis is :func:`rlvstab.analysis.gain_study.analyse`.

``import control`` costs ~1.5 s, so python-control is only imported with ``--verify`` > 0
(the closed form is exact and is tested against python-control in
``tests/unit/test_gains.py`` and ``test_linear.py``).
"""

from __future__ import annotations

import math
import sys
from typing import TYPE_CHECKING

from rlvstab.cli import add_vehicle_argument
from rlvstab.commands.common import add_guidance_argument
from rlvstab.errors import ConfigError

if TYPE_CHECKING:
    from rlvstab.analysis.gain_study import GainsAnalysis

# numpy and the analysis are imported where they are used, not at start-up: the CLI
# imports every command module to list them (``rlvstab --help``, :mod:`rlvstab.cli`).

NAME = "gains"
#: OpenBLAS threads (:func:`rlvstab.cli.limit_blas_threads`): one, for arrays of a few
#: thousand samples; a second thread would only spin through this short command.
BLAS_THREADS = 1
HELP = "gain schedule by pole placement, effectiveness and stability margins (Fig. 8)"
DESCRIPTION = ("Compute the effectiveness coefficients (mu_alpha, mu_f, mu_alpha', mu_c, "
               "mu_t) along a mission trajectory, the PD gain schedule placing the poles of "
               "Eq. (52) at natural frequency --wn and damping --zeta, and the loop's gain "
               "and phase margins; print them at key times with the per-phase minima and "
               "the flagged regions.  Exit 1 if --iterate does not converge.")

def add_arguments(p):
    """Options of ``rlvstab gains``."""
    p.add_argument("--wn", type=float, default=4.0,
                   help="natural frequency of the 2nd-order factor of Eq. (52), rad/s "
                        "(default 4)")
    p.add_argument("--zeta", type=float, default=0.8, help="damping ratio (default 0.8)")
    p.add_argument("--sigma-d", type=float, default=0.2, dest="sigma_d",
                   help="reference-derivative filter time constant of Fig. 7, s (default 0.2)")
    p.add_argument("--mission", default="drl",
                   help="drl, rtls or a mission TOML file (default: drl)")
    p.add_argument("--attitude", default="closed-loop", choices=("closed-loop", "perfect"),
                   help="trajectory to schedule on (default: the closed loop, as the paper's "
                        "Fig. 8)")
    p.add_argument("--iterate", action="store_true",
                   help="iterate design -> closed-loop simulation -> redesign until the "
                        "schedule's mu_alpha' is the flight's (the iteration the closed-loop "
                        "flights are flown with; needs the closed-loop simulator)")
    p.add_argument("--max-iter", type=int, default=None, dest="max_iter",
                   help="closed-loop simulations at most with --iterate (default: "
                        "rlvstab/data/analysis/gain_design.toml, 6)")
    p.add_argument("--tol", type=float, default=None,
                   help="convergence threshold of --iterate on max|mu_flown - mu_design| / "
                        "w_n^2 (default: rlvstab/data/analysis/gain_design.toml, 0.03)")
    p.add_argument("--gm-min", type=float, default=6.0, dest="gm_min",
                   help="gain-margin flag threshold, dB (default 6)")
    p.add_argument("--pm-min", type=float, default=30.0, dest="pm_min",
                   help="phase-margin flag threshold, deg (default 30)")
    p.add_argument("--verify", type=int, default=0, metavar="N",
                   help="check N scheduled points (plus the extreme ones) against "
                        "python-control's acker and stability_margins (default 0: closed "
                        "form only; importing python-control costs ~1.5 s)")
    add_guidance_argument(p)
    add_vehicle_argument(p)
    p.add_argument("--csv", metavar="PATH", help="write the whole schedule as CSV")
    p.add_argument("--json", metavar="PATH",
                   help="write the schedule, margins, phase minima and flags as JSON")
    p.add_argument("--plot", metavar="PATH",
                   help="write Fig. 8a/8b with the margins (.png, .svg or .pdf)")


def _g(v, fmt="{:.3g}"):
    v = float(v)
    if math.isnan(v):
        return "-"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return fmt.format(v)


def format_table(ga: GainsAnalysis) -> str:
    """The compact key-time table, the phase minima and the flagged regions."""
    from rlvstab.control.allocation import Mode

    c = ga.schedule_columns()
    head = ("event", "t (s)", "mu_a", "mu_f", "mu_a'", "mu_c", "mu_t", "kp", "kd",
            "GM (dB)", "PM (deg)", "mode")
    rows = []
    for k in ga.key_times:
        i = k["index"]
        try:
            mode = Mode(int(c["mode"][i])).name
        except ValueError:
            mode = str(int(c["mode"][i]))
        rows.append((k["name"], f"{c['t_s'][i]:.1f}", *(_g(c[n][i]) for n in (
            "mu_alpha", "mu_f", "mu_alpha_prime", "mu_c", "mu_t", "kp", "kd")),
            _g(c["gain_margin_db"][i], "{:.1f}"), _g(c["phase_margin_deg"][i], "{:.1f}"), mode))
    w = [max(len(str(r[j])) for r in (head, *rows)) for j in range(len(head))]
    lines = ["  ".join(str(x).ljust(w[j]) if j in (0, 11) else str(x).rjust(w[j])
                       for j, x in enumerate(r)) for r in (head, *rows)]
    lines.insert(1, "-" * len(lines[0]))
    lines.append("(mu in 1/s^2, kp in 1/s^2, kd in 1/s; GM 'inf': no phase crossover)")
    lines.append("")
    lines.append(f"minimum margins per phase (flags: |GM| < {ga.linear.gm_min_db:g} dB, "
                 f"|PM| < {ga.linear.pm_min_deg:g} deg or unstable):")
    for p in ga.linear.phase_minima:
        lines.append(f"  {p.name:<10} {p.t_start_s:6.1f}-{p.t_end_s:6.1f} s  "
                     f"min|GM| {_g(p.min_abs_gain_margin_db, '{:.1f}'):>6} dB "
                     f"at {p.t_min_gain_margin_s:6.1f} s  "
                     f"min|PM| {_g(p.min_abs_phase_margin_deg, '{:.1f}'):>6} deg "
                     f"at {p.t_min_phase_margin_s:6.1f} s  "
                     f"flagged {p.n_flagged}/{p.n_points}"
                     f"{'  UNSTABLE' if p.any_unstable else ''}")
    if ga.flags:
        lines.append(f"flagged regions ({len(ga.flags)}):")
        for a, b, r in ga.flags[:12]:
            lines.append(f"  {a:6.1f}-{b:6.1f} s  {r}")
        if len(ga.flags) > 12:
            lines.append(f"  ... {len(ga.flags) - 12} more (see --csv/--json)")
    else:
        lines.append("flagged regions: none")
    return "\n".join(lines)


def write_csv(path, ga: GainsAnalysis) -> None:
    """Write the whole schedule (:data:`~rlvstab.analysis.gain_study.CSV_COLUMNS`)
    atomically (inf written as 'inf')."""
    import io

    import numpy as np

    from rlvstab.analysis.gain_study import CSV_COLUMNS
    from rlvstab.io_utils import atomic_write_text

    c = ga.schedule_columns()
    arr = np.column_stack([np.asarray(c[n], float) for n in CSV_COLUMNS])
    buf = io.StringIO()
    np.savetxt(buf, arr, delimiter=",", fmt="%.10g", header=",".join(CSV_COLUMNS),
               comments="")
    lines = [buf.getvalue().rstrip("\n")]
    atomic_write_text(path, "\n".join(lines) + "\n")


def _check_outputs(args, *extra_plots) -> None:
    """Fail on an unusable output path or a bad figure extension before any work.

    Checks ``--csv``, ``--json`` and ``--plot`` when given (those ``args`` has), and the
    further figure files ``extra_plots`` a command writes beside ``--plot``."""
    from rlvstab.commands.outputs import check_output_flags, check_output_path
    if getattr(args, "plot", None):
        from rlvstab.reporting.figures import figure_format
        figure_format(args.plot, "--plot")
    check_output_flags(args, "csv", "json", "plot")
    for path in extra_plots:
        check_output_path(path, "--plot")


def run(args) -> int:
    """Entry point."""
    from rlvstab.analysis.gain_study import analyse
    from rlvstab.analysis.gains import check_design
    from rlvstab.config.loader import load_vehicle
    from rlvstab.studies.gains import iterate, load_result, outcome_text

    check_design(args.wn, args.zeta, args.sigma_d)
    for flag, v in (("--gm-min", args.gm_min), ("--pm-min", args.pm_min)):
        if not (math.isfinite(v) and v >= 0):
            raise ConfigError(f"must be a finite number >= 0, got {v!r}", source=flag, value=v)
    if args.verify < 0:
        raise ConfigError(f"must be >= 0, got {args.verify}", source="--verify",
                          value=args.verify)
    if args.iterate:
        from rlvstab.analysis.gains import iteration_settings
        st = iteration_settings()
        args.tol = st.tol if args.tol is None else args.tol
        args.max_iter = st.max_iter if args.max_iter is None else args.max_iter
        if not (math.isfinite(args.tol) and args.tol > 0):
            raise ConfigError(f"must be a finite number > 0, got {args.tol!r}", source="--tol",
                              value=args.tol)
        if args.max_iter < 1:
            raise ConfigError(f"must be >= 1, got {args.max_iter}", source="--max-iter",
                              value=args.max_iter)
    _check_outputs(args)
    vehicle = load_vehicle(args.vehicle)
    if args.iterate:
        def progress(k, res):
            print(f"gains: closed-loop simulation {k} done ({outcome_text(res)})",
                  file=sys.stderr)
        ga = iterate(vehicle, args.mission, args.wn, args.zeta, args.sigma_d, args.tol,
                     args.max_iter, args.gm_min, args.pm_min, args.verify, progress,
                     guidance=args.guidance)
    else:
        res, desc = load_result(vehicle, args.mission, args.attitude, guidance=args.guidance)
        ga = analyse(vehicle, res, args.wn, args.zeta, args.sigma_d, args.gm_min, args.pm_min,
                     args.verify, trajectory=desc)
    s = ga.schedule
    print(f"trajectory: {ga.trajectory}")
    print(f"design: w_n = {s.wn:g} rad/s, zeta = {s.zeta:g}, sigma_d = {s.sigma_d:g} s "
          f"(k_p = w_n^2 + mu_alpha', k_d = 2 zeta w_n; {s.t_s.size} points)")
    nver = s.verified_points + ga.linear.verified_points
    if nver:
        print(f"python-control check: {s.verified_points} gains (acker) + "
              f"{ga.linear.verified_points} margins (stability_margins), max error "
              f"{max(s.verified_max_abs_error, ga.linear.verified_max_error):.2g}")
    else:
        print("python-control check: off (closed form; --verify N to check N points)")
    if ga.iterations:
        ch = ", ".join(f"{it['stiffness_error_wn2']:.3g}" for it in ga.iterations)
        print(f"iterations: {len(ga.iterations)} closed-loop simulation(s), stiffness error "
              f"max|mu_flown - mu_design| / w_n^2 per iteration: {ch}; final "
              f"{ga.iterations[-1]['stiffness_error_wn2']:.3g}, "
              f"{'converged' if ga.converged else 'NOT converged'} (tol {args.tol:g})")
    print()
    print(format_table(ga))
    if args.csv:
        write_csv(args.csv, ga)
        print(f"wrote {args.csv}", file=sys.stderr)
    if args.json:
        from rlvstab.io_utils import write_json
        write_json(args.json, ga.to_json(), indent=None)
        print(f"wrote {args.json}", file=sys.stderr)
    if args.plot:
        from rlvstab.reporting.figures import save_figure
        from rlvstab.reporting.figures.stability import stability_figure
        save_figure(stability_figure(ga), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    if ga.iterations and not ga.converged:
        return 1
    return 0
