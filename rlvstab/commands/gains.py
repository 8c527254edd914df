"""``rlvstab gains``: effectiveness histories, pole-placement gain schedule and linear
stability analysis along a mission trajectory (paper Sec. IV.A, Eqs. 50-52, Fig. 8).

Pipeline (each step is a function of :mod:`rlvstab.analysis`, nothing is re-derived here):

1. trajectory: :func:`rlvstab.studies.flights.fly` (perfect attitude by default, the
   closed-loop DRL with ``--attitude closed-loop``; the on-disk cache is keyed on the input
   hash, so a repeated command does not re-simulate);
2. effectiveness mu_alpha, mu_f, mu_alpha', mu_c, mu_t (Eqs. 17, 24, 32, 33, 36) about
   undeflected fins (:func:`~rlvstab.analysis.effectiveness.effectiveness_from_trajectory`);
3. gains ``k_p = w_n^2 + mu_alpha'``, ``k_d = 2 zeta w_n`` (pole placement of the 2nd-order
   factor of Eq. 52, :func:`~rlvstab.analysis.gains.gain_schedule`; ``--verify N`` re-places
   N poles with ``control.acker`` and checks the closed form);
4. loop margins and closed-loop poles at every time, phase minima and flagged regions
   (:func:`~rlvstab.analysis.linear.linear_analysis`; ``--verify N`` checks N points with
   ``control.stability_margins``);
5. allocation mode of Table 3 at every time (recorded by the closed loop, otherwise
   :func:`rlvstab.control.allocation.mode_sequence`).

``import control`` costs ~1.5 s, so python-control is only imported with ``--verify`` > 0 or
``--iterate`` (where it is not needed either: the closed form is exact and is tested
against python-control in ``tests/unit/test_gains.py`` and ``test_linear.py``).

The data returned by :func:`gains_report_data` is the ``gains`` mapping of
:func:`rlvstab.reporting.sections.stability_section`.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field

import numpy as np

from rlvstab.cli import add_vehicle_argument
from rlvstab.errors import ConfigError
from rlvstab.studies import flights

NAME = "gains"
HELP = "gain schedule by pole placement, effectiveness and stability margins (Fig. 8)"
DESCRIPTION = ("Compute the effectiveness coefficients (mu_alpha, mu_f, mu_alpha', mu_c, "
               "mu_t) along a mission trajectory, the PD gain schedule placing the poles of "
               "Eq. (52) at natural frequency --wn and damping --zeta, and the loop's gain "
               "and phase margins; print them at key times with the per-phase minima and "
               "the flagged regions.  Exit 1 if --iterate does not converge.")

#: Columns of ``--csv`` (issue 5 item 7), in this order.
CSV_COLUMNS = ("t_s", "q_pa", "mach", "alpha_eff_deg", "thrust_n", "mass_kg", "x_cg_m",
               "x_cp_m", "j_n_kgm2", "c_n_alpha_per_rad", "mu_alpha", "mu_f",
               "mu_alpha_prime", "mu_c", "mu_t", "kp", "kd", "gain_margin_db",
               "phase_margin_deg", "mode", "q_alpha_pa_rad", "stable", "flagged",
               "delay_margin_s")

#: Dynamic pressure defining "re-entry" among the key times (first time after apogee), Pa.
REENTRY_Q_PA = 1.0e3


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
    p.add_argument("--attitude", default="perfect", choices=("perfect", "closed-loop"),
                   help="trajectory to schedule on (default: perfect attitude; the paper's "
                        "Fig. 8 uses the closed-loop DRL)")
    p.add_argument("--iterate", action="store_true",
                   help="iterate design -> closed-loop simulation -> redesign until "
                        "mu_alpha' converges (needs the closed-loop simulator)")
    p.add_argument("--max-iter", type=int, default=5, dest="max_iter",
                   help="closed-loop simulations at most with --iterate (default 5)")
    p.add_argument("--tol", type=float, default=0.02,
                   help="convergence threshold of --iterate on max|d mu_alpha'| / "
                        "max|mu_alpha'| (default 0.02)")
    p.add_argument("--gm-min", type=float, default=6.0, dest="gm_min",
                   help="gain-margin flag threshold, dB (default 6)")
    p.add_argument("--pm-min", type=float, default=30.0, dest="pm_min",
                   help="phase-margin flag threshold, deg (default 30)")
    p.add_argument("--verify", type=int, default=0, metavar="N",
                   help="check N scheduled points (plus the extreme ones) against "
                        "python-control's acker and stability_margins (default 0: closed "
                        "form only; importing python-control costs ~1.5 s)")
    add_vehicle_argument(p)
    p.add_argument("--csv", metavar="PATH", help="write the whole schedule as CSV")
    p.add_argument("--json", metavar="PATH",
                   help="write the schedule, margins, phase minima and flags as JSON")
    p.add_argument("--plot", metavar="PATH",
                   help="write Fig. 8a/8b with the margins (.png, .svg or .pdf)")


# --------------------------------------------------------------------------------------
# Trajectory
# --------------------------------------------------------------------------------------

def load_result(vehicle, mission: str, attitude: str = "perfect"):
    """The mission result to analyse, from the cache when possible.

    Parameters
    ----------
    vehicle : Vehicle
    mission : str
        ``'drl'``, ``'rtls'`` or a mission TOML path.
    attitude : str
        ``'perfect'`` or ``'closed-loop'``; the latter falls back to the perfect-attitude
        trajectory when the closed-loop simulator is not available.

    Returns
    -------
    (MissionResult, str)
        The result and a one-line description of the trajectory used.

    Raises
    ------
    ConfigError
        The mission cannot be loaded, or has no usable trajectory.
    SimulationError
        The simulation failed (one line, exit 2 in the CLI).
    """
    from rlvstab.cache import DiskCache
    from rlvstab.missions import load_mission

    m = load_mission(mission)
    note = ""
    used = attitude
    if attitude == "closed-loop" and not flights.closed_loop_available():
        used = "perfect"
        note = " (closed-loop simulator not available: perfect attitude used instead)"
    res = flights.fly(vehicle, m, attitude=used, disk=DiskCache.from_env())
    tr = getattr(res, "trajectory", None)
    if tr is None or len(tr.time_s) < 2:
        raise ConfigError("the mission has no trajectory to schedule on", source="--mission",
                          value=mission)
    desc = (f"{m.name} {used} attitude, no wind, {tr.time_s[0]:.1f}-{tr.time_s[-1]:.1f} s, "
            f"{_outcome(res)}{note}")
    return res, desc


def _outcome(res) -> str:
    """``"outcome: touchdown, landed"`` (or NOT landed) of a mission result."""
    outcome = (getattr(res, "meta", None) or {}).get("outcome") or "?"
    try:
        landed = bool(res.landed)
    except (AttributeError, KeyError, TypeError):
        landed = False
    return f"outcome: {outcome}, {'landed' if landed else 'NOT landed'}"


def trajectory_columns(tr) -> dict:
    """Trajectory columns with ``t_s``, without repeated times (the touchdown row may repeat
    the last time)."""
    t = np.asarray(tr.time_s, float)
    keep = np.concatenate([[True], np.diff(t) > 0])
    cols = {k: np.asarray(v)[keep] for k, v in tr.columns.items() if np.ndim(v) == 1}
    cols["t_s"] = t[keep]
    return cols


# --------------------------------------------------------------------------------------
# Analysis
# --------------------------------------------------------------------------------------

@dataclass
class GainsAnalysis:
    """Everything ``rlvstab gains`` prints and writes (one trajectory, one design)."""

    columns: dict
    history: object
    schedule: object
    linear: object
    mode: np.ndarray
    phases: list
    events: dict
    key_times: list
    flags: list
    trajectory: str
    iterations: list = field(default_factory=list)
    converged: bool | None = None

    def schedule_columns(self) -> dict:
        """The ``--csv`` columns (:data:`CSV_COLUMNS`) as arrays."""
        c, h, s, lin = self.columns, self.history, self.schedule, self.linear
        return {
            "t_s": c["t_s"], "q_pa": c["q_pa"], "mach": c["mach"],
            "alpha_eff_deg": np.degrees(c["alpha_eff_rad"]), "thrust_n": c["thrust_n"],
            "mass_kg": c["mass_kg"], "x_cg_m": c["x_cg_m"], "x_cp_m": c["x_cp_m"],
            "j_n_kgm2": c["j_lateral_kgm2"], "c_n_alpha_per_rad": h.c_n_alpha_per_rad,
            "mu_alpha": h.mu_alpha, "mu_f": h.mu_f, "mu_alpha_prime": h.mu_alpha_prime,
            "mu_c": h.mu_c, "mu_t": h.mu_t, "kp": s.kp, "kd": s.kd,
            "gain_margin_db": lin.gain_margin_db, "phase_margin_deg": lin.phase_margin_deg,
            "mode": self.mode, "q_alpha_pa_rad": h.q_alpha,
            "stable": lin.stable.astype(int), "flagged": lin.flagged.astype(int),
            "delay_margin_s": lin.delay_margin_s}

    def report_data(self) -> dict:
        """The ``gains`` mapping of :func:`rlvstab.reporting.sections.stability_section`."""
        return {
            "wn_radps": self.schedule.wn, "zeta": self.schedule.zeta,
            "sigma_d_s": self.schedule.sigma_d, "schedule": self.schedule_columns(),
            "poles": {"t_s": self.linear.t_s, "poles": self.linear.poles},
            "thresholds": {"gain_margin_db": self.linear.gm_min_db,
                           "phase_margin_deg": self.linear.pm_min_deg},
            "phases": [tuple(p) for p in self.phases],
            "key_times_s": [k["t_s"] for k in self.key_times],
            "key_times": self.key_times,
            "iterations": self.iterations,
            "converged": self.converged,
            "phase_minima": [p.to_dict() for p in self.linear.phase_minima],
            "flagged_regions": [{"t_start_s": a, "t_end_s": b, "reason": r}
                                for a, b, r in self.flags],
            "trajectory": self.trajectory,
            "verified_points": int(self.schedule.verified_points
                                   + self.linear.verified_points),
        }

    def to_json(self) -> dict:
        """``--json`` document: :meth:`report_data` with the poles as real/imag arrays."""
        d = self.report_data()
        p = np.asarray(self.linear.poles)
        d["poles"] = {"t_s": self.linear.t_s, "real": p.real, "imag": p.imag}
        return d


#: Flagged intervals closer than this are merged into one region, s.
FLAG_MERGE_GAP_S = 1.0


def _flag_regions(t, lin, merge_gap_s: float = FLAG_MERGE_GAP_S) -> list:
    """Flagged intervals ``(t0, t1, reason)`` of a linear analysis; intervals separated by
    less than ``merge_gap_s`` of unflagged samples are merged (sample-to-sample chatter)."""
    gm_low = np.isfinite(lin.gain_margin_db) & (np.abs(lin.gain_margin_db) < lin.gm_min_db)
    pm_low = np.abs(lin.phase_margin_deg) < lin.pm_min_deg
    unstable = ~lin.stable
    out = []
    f = np.asarray(lin.flagged, bool)
    i = 0
    n = f.size
    while i < n:
        if not f[i]:
            i += 1
            continue
        j = i
        while True:
            while j + 1 < n and f[j + 1]:
                j += 1
            nxt = np.flatnonzero(f[j + 1:])
            if nxt.size and t[j + 1 + nxt[0]] - t[j] <= merge_gap_s:
                j = j + 1 + int(nxt[0])
                continue
            break
        sl = slice(i, j + 1)
        reasons = []
        if unstable[sl].any():
            reasons.append("unstable closed loop")
        if gm_low[sl].any():
            reasons.append(f"|GM| < {lin.gm_min_db:g} dB "
                           f"(min {np.min(np.abs(lin.gain_margin_db[sl])):.1f} dB)")
        if pm_low[sl].any():
            reasons.append(f"|PM| < {lin.pm_min_deg:g} deg "
                           f"(min {np.min(np.abs(lin.phase_margin_deg[sl])):.1f} deg)")
        out.append((float(t[i]), float(t[j]), "; ".join(reasons)))
        i = j + 1
    return out


def key_times(columns: dict, events: dict, q_alpha) -> list:
    """Key times of the flight: ``[{"name", "t_s", "index"}]`` (sample indices).

    lift-off+ (first sample >= 1 s), max Q of the launch, MECO- (last powered sample),
    separation, re-entry (first time after apogee with Q >= :data:`REENTRY_Q_PA`),
    re-ignition (``recovery_start``), max recovery Q-alpha (:func:`default_trim_times`) and
    touchdown- (last sample before touchdown, or the end of the trajectory).
    """
    from rlvstab.analysis.trim import default_trim_times

    t = np.asarray(columns["t_s"], float)
    q = np.asarray(columns["q_pa"], float)
    out = []

    def add(name, i):
        if i is not None and 0 <= i < t.size:
            out.append({"name": name, "t_s": float(t[i]), "index": int(i)})

    add("lift-off+", int(np.searchsorted(t, t[0] + 1.0)))
    sep = events.get("separation", events.get("meco"))
    launch = t <= (sep if sep is not None else t[-1])
    if launch.any():
        add("max Q", int(np.argmax(np.where(launch, q, -np.inf))))
    if events.get("meco") is not None:
        add("MECO-", max(int(np.searchsorted(t, events["meco"] - 1e-9)) - 1, 0))
    if sep is not None and "separation" in events:
        add("separation", min(int(np.searchsorted(t, sep - 1e-9)), t.size - 1))
    apo = events.get("apogee")
    if apo is not None:
        after = np.flatnonzero((t > apo) & (q >= REENTRY_Q_PA))
        if after.size:
            add("re-entry", int(after[0]))
    d = default_trim_times(t, q_alpha, columns["thrust_n"], events)
    if d["reignition_s"] is not None:
        add("re-ignition", min(int(np.searchsorted(t, d["reignition_s"] - 1e-9)), t.size - 1))
    if d["max_recovery_q_alpha_s"] is not None:
        add("max rec. Q-alpha", int(np.argmin(np.abs(t - d["max_recovery_q_alpha_s"]))))
    td = events.get("touchdown")
    if td is not None:
        add("touchdown-", max(int(np.searchsorted(t, td - 1e-9)) - 1, 0))
    else:
        add("end (no touchdown)", t.size - 1)
    return out


def _modes(vehicle, columns, history, events, mission_meco, mission_sep):
    from rlvstab.control.allocation import AllocationConfig, mode_sequence

    if "allocation_mode" in columns:
        return np.asarray(columns["allocation_mode"], float).round().astype(int)
    cfg = AllocationConfig.from_vehicle(vehicle)
    return mode_sequence(columns["t_s"], history.mu_f, columns["thrust_n"],
                         events.get("meco", mission_meco), events.get("separation", mission_sep),
                         cfg)


def analyse(vehicle, result, wn: float = 4.0, zeta: float = 0.8, sigma_d: float = 0.2,
            gm_min_db: float = 6.0, pm_min_deg: float = 30.0, verify_points: int = 0,
            trajectory: str = "") -> GainsAnalysis:
    """Effectiveness, schedule, linear analysis, modes and key times on one mission result.

    Parameters
    ----------
    vehicle : Vehicle
    result : MissionResult
        Anything with ``.trajectory`` (a :class:`~rlvstab.sim.trajectory.Trajectory`).
    wn, zeta, sigma_d : float
        Design of Eq. (52) (rad/s, -, s).
    gm_min_db, pm_min_deg : float
        Flag thresholds.
    verify_points : int
        Points checked with python-control (0: none, python-control not imported).
    trajectory : str
        Description of the trajectory (kept in the outputs).

    Returns
    -------
    GainsAnalysis
    """
    from rlvstab.analysis.effectiveness import c_n_alpha_history, effectiveness_history
    from rlvstab.analysis.gains import check_design, gain_schedule
    from rlvstab.analysis.linear import linear_analysis

    check_design(wn, zeta, sigma_d)
    if verify_points < 0:
        raise ConfigError("must be >= 0", source="--verify", value=verify_points)
    tr = result.trajectory
    cols = trajectory_columns(tr)
    hist = effectiveness_history(cols, vehicle, c_n_alpha_history(cols, vehicle))
    sched = gain_schedule(cols["t_s"], hist.mu_alpha_prime, wn, zeta, sigma_d,
                          verify_points=verify_points)
    lin = linear_analysis(sched, phases=tr.phases, gm_min_db=gm_min_db, pm_min_deg=pm_min_deg,
                          verify_points=verify_points)
    events = dict(tr.events)
    meco = events.get("meco", math.inf)
    mode = _modes(vehicle, cols, hist, events, meco, events.get("separation", meco))
    return GainsAnalysis(columns=cols, history=hist, schedule=sched, linear=lin, mode=mode,
                         phases=list(tr.phases), events=events,
                         key_times=key_times(cols, events, hist.q_alpha),
                         flags=_flag_regions(cols["t_s"], lin), trajectory=trajectory)


class _ClosedLoopHistory:
    """What the ``simulate`` callback of :func:`iterate_schedule` returns."""

    def __init__(self, result, vehicle):
        from rlvstab.analysis.effectiveness import c_n_alpha_history, effectiveness_history
        self.result = result
        cols = trajectory_columns(result.trajectory)
        h = effectiveness_history(cols, vehicle, c_n_alpha_history(cols, vehicle))
        self.t_s, self.mu_alpha_prime = h.t_s, h.mu_alpha_prime


#: Design of the default closed-loop schedule (``closed_loop.default_schedule``).
DEFAULT_DESIGN = (4.0, 0.8, 0.2)


def _cached_first_flight(vehicle, mission, schedule, fly):
    """The first closed-loop flight of the iteration from the mission cache.

    With the default design, the first schedule of the iteration is the closed loop's
    default one (pole placement on the perfect-attitude mu_alpha'), i.e. the flight
    ``flights.fly(attitude='closed-loop')`` stores; it is reused only if the gains it
    recorded (column ``kp``) are those of ``schedule``, else None (fly it again).
    """
    from rlvstab.cache import DiskCache

    try:
        res = flights.fly(vehicle, mission, attitude="closed-loop", disk=DiskCache.from_env())
    except (OSError, ValueError):
        return None
    tr = res.trajectory
    if "kp" not in tr:
        return None
    t = np.asarray(tr.time_s, float)
    kp = np.asarray(tr["kp"], float)
    # the gains are held between control samples: compare on the control grid only (the
    # touchdown row inside the last step holds the previous sample's gains)
    dt = float((res.meta or {}).get("dt_s") or 0.1)
    on_grid = np.abs(t / dt - np.round(t / dt)) < 1e-6
    want = np.interp(t[on_grid], schedule.t_s, schedule.kp)
    if on_grid.sum() < 2 or not np.allclose(kp[on_grid], want, rtol=1e-6, atol=1e-6):
        return None
    return res


def iterate(vehicle, mission: str, wn=4.0, zeta=0.8, sigma_d=0.2, tol=0.02, max_iter=5,
            gm_min_db=6.0, pm_min_deg=30.0, verify_points=0, progress=None) -> GainsAnalysis:
    """Design -> closed-loop simulation -> redesign (Sec. IV.A) from the perfect-attitude
    schedule, with :func:`rlvstab.analysis.gains.iterate_schedule`.

    The analysis returned is that of the last closed-loop trajectory with the schedule
    redesigned on it; ``iterations`` lists the relative change of mu_alpha' after each
    simulation.

    Raises
    ------
    ConfigError
        The closed-loop simulator is not available, or bad tolerances.
    """
    from rlvstab.analysis.gains import check_design, iterate_schedule
    from rlvstab.missions import load_mission

    check_design(wn, zeta, sigma_d)
    if not flights.closed_loop_available():
        raise ConfigError("--iterate needs the closed-loop simulator "
                          "(rlvstab.missions.closed_loop.simulate_closed_loop), which is not "
                          "available in this installation", source="--iterate")
    from rlvstab.missions.closed_loop import simulate_closed_loop

    base, desc = load_result(vehicle, mission, "perfect")
    m = load_mission(mission)
    h0 = _ClosedLoopHistory(base, vehicle)      # the perfect-attitude mu_alpha'
    count = [0]

    def fly(schedule):
        return simulate_closed_loop(vehicle=vehicle, mission=m, wind="none", seed=None,
                                    schedule=schedule, wn=wn, zeta=zeta, sigma_d_s=sigma_d)

    def simulate(schedule):
        count[0] += 1
        res = None
        if count[0] == 1 and (wn, zeta, sigma_d) == DEFAULT_DESIGN:
            res = _cached_first_flight(vehicle, m, schedule, fly)
        if res is None:
            res = fly(schedule)
        out = _ClosedLoopHistory(res, vehicle)
        if progress:
            progress(count[0], res)
        return out

    it = iterate_schedule(simulate, h0.t_s, h0.mu_alpha_prime, tol=tol, max_iter=max_iter,
                          wn=wn, zeta=zeta, sigma_d=sigma_d, verify_points=0)
    last = it.last_output.result
    ga = analyse(vehicle, last, wn, zeta, sigma_d, gm_min_db, pm_min_deg, verify_points,
                 trajectory=f"{m.name} closed loop after {it.n_iter} design iteration(s) from "
                            f"the perfect-attitude schedule, {_outcome(last)}")
    ga.iterations = [{"iteration": i + 1, "relative_change_mu_alpha_prime": c}
                     for i, c in enumerate(it.changes)]
    ga.converged = bool(it.converged)
    return ga


def gains_report_data(vehicle, mission_result=None, wn_radps: float = 4.0, zeta: float = 0.8,
                      mission: str = "drl") -> dict:
    """The report's ``gains`` dict (see :mod:`rlvstab.commands.report`'s stage table).

    Parameters
    ----------
    vehicle : Vehicle
    mission_result : MissionResult, optional
        Default: the cached perfect-attitude ``mission``.
    wn_radps, zeta : float
        Design.
    mission : str
        Used when ``mission_result`` is None.
    """
    if mission_result is None:
        mission_result, desc = load_result(vehicle, mission, "perfect")
    else:
        meta = getattr(mission_result, "meta", {}) or {}
        desc = f"{meta.get('mission', '?')} {meta.get('attitude', '?')} attitude"
    return analyse(vehicle, mission_result, wn_radps, zeta, trajectory=desc).report_data()


# --------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------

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
    """Write the whole schedule (:data:`CSV_COLUMNS`) atomically (inf written as 'inf')."""
    import io

    from rlvstab.io_utils import atomic_write_text

    c = ga.schedule_columns()
    arr = np.column_stack([np.asarray(c[n], float) for n in CSV_COLUMNS])
    buf = io.StringIO()
    np.savetxt(buf, arr, delimiter=",", fmt="%.10g", header=",".join(CSV_COLUMNS),
               comments="")
    lines = [buf.getvalue().rstrip("\n")]
    atomic_write_text(path, "\n".join(lines) + "\n")


def _jsonable(obj):
    """JSON-ready copy (arrays as lists, non-finite -> None), vectorised per array."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind == "f":
            if np.all(np.isfinite(obj)):
                return obj.tolist()
            return np.where(np.isfinite(obj), obj, None).tolist()
        if obj.dtype.kind == "b":
            return obj.tolist()
        if obj.dtype.kind in "iu":
            return obj.tolist()
        return [_jsonable(v) for v in obj.tolist()]
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        return f if math.isfinite(f) else None
    return obj


def write_json_fast(path, obj) -> None:
    """Atomic compact JSON write of arrays-heavy documents (~10x faster than indenting)."""
    import json

    from rlvstab.io_utils import atomic_write_text

    atomic_write_text(path, json.dumps(_jsonable(obj), separators=(",", ":"),
                                       allow_nan=False) + "\n")


def save_figure(fig, path, flag: str = "--plot") -> None:
    """Save a figure atomically, format from the extension (png, svg, pdf)."""
    import io
    from pathlib import Path

    from rlvstab.io_utils import atomic_write_bytes

    ext = Path(path).suffix.lower().lstrip(".")
    if ext not in ("png", "svg", "pdf"):
        raise ConfigError("figure file must end in .png, .svg or .pdf", source=flag,
                          value=str(path))
    buf = io.BytesIO()
    kw = {"dpi": 150} if ext == "png" else {"metadata": {"Date": None}} if ext == "svg" else {}
    fig.savefig(buf, format=ext, **kw)
    atomic_write_bytes(path, buf.getvalue())


def _check_outputs(args):
    """Fail on a bad figure extension before any work."""
    from pathlib import Path
    if args.plot and Path(args.plot).suffix.lower() not in (".png", ".svg", ".pdf"):
        raise ConfigError("figure file must end in .png, .svg or .pdf", source="--plot",
                          value=args.plot)


def run(args) -> int:
    """Entry point."""
    from rlvstab.analysis.gains import check_design
    from rlvstab.config.loader import load_vehicle

    check_design(args.wn, args.zeta, args.sigma_d)
    for flag, v in (("--gm-min", args.gm_min), ("--pm-min", args.pm_min)):
        if not (math.isfinite(v) and v >= 0):
            raise ConfigError(f"must be a finite number >= 0, got {v!r}", source=flag, value=v)
    if args.verify < 0:
        raise ConfigError(f"must be >= 0, got {args.verify}", source="--verify",
                          value=args.verify)
    if args.iterate:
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
            print(f"gains: closed-loop simulation {k} done ({_outcome(res)})",
                  file=sys.stderr)
        ga = iterate(vehicle, args.mission, args.wn, args.zeta, args.sigma_d, args.tol,
                     args.max_iter, args.gm_min, args.pm_min, args.verify, progress)
    else:
        res, desc = load_result(vehicle, args.mission, args.attitude)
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
        ch = ", ".join(f"{it['relative_change_mu_alpha_prime']:.3g}" for it in ga.iterations)
        print(f"iterations: {len(ga.iterations)} closed-loop simulation(s), relative change of "
              f"mu_alpha' per iteration: {ch}; final change "
              f"{ga.iterations[-1]['relative_change_mu_alpha_prime']:.3g}, "
              f"{'converged' if ga.converged else 'NOT converged'} (tol {args.tol:g})")
    print()
    print(format_table(ga))
    if args.csv:
        write_csv(args.csv, ga)
        print(f"wrote {args.csv}", file=sys.stderr)
    if args.json:
        write_json_fast(args.json, ga.to_json())
        print(f"wrote {args.json}", file=sys.stderr)
    if args.plot:
        from rlvstab.reporting.figures.stability import stability_figure
        save_figure(stability_figure(ga.report_data()), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    if ga.iterations and not ga.converged:
        return 1
    return 0
