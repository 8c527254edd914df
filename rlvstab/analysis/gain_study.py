"""One gains study on one trajectory: effectiveness, gain schedule, loop margins, Table 3
modes, key times and flagged regions (paper Sec. IV.A, Eqs. 50-52, Fig. 8).

Each step is a function of :mod:`rlvstab.analysis` (nothing is re-derived here):

1. effectiveness mu_alpha, mu_f, mu_alpha', mu_c, mu_t (Eqs. 17, 24, 32, 33, 36) about
   undeflected fins (:mod:`rlvstab.analysis.effectiveness`);
2. gains ``k_p = w_n^2 + mu_alpha'``, ``k_d = 2 zeta w_n`` (pole placement of the 2nd-order
   factor of Eq. 52, :func:`~rlvstab.analysis.gains.gain_schedule`);
3. loop margins and closed-loop poles at every time, phase minima and flagged regions
   (:func:`~rlvstab.analysis.linear.linear_analysis`);
4. allocation mode of Table 3 at every time (recorded by the closed loop, otherwise
   :func:`rlvstab.control.allocation.mode_sequence`).

:func:`analyse` returns a :class:`GainsAnalysis`; ``to_dict()`` is the ``gains`` mapping of
the report's stability section, ``to_json()`` the document of ``rlvstab gains --json``.
Choosing and flying the trajectory is :mod:`rlvstab.studies.gains`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from rlvstab.errors import ConfigError

if TYPE_CHECKING:
    from rlvstab.config.schema import Vehicle
    from rlvstab.missions.results import MissionResult
    from rlvstab.sim.trajectory import Trajectory

__all__ = ["CSV_COLUMNS", "REENTRY_Q_PA", "FLAG_MERGE_GAP_S", "GainsAnalysis", "analyse",
           "flag_regions", "key_times", "allocation_modes", "trajectory_columns"]

#: Columns of ``rlvstab gains --csv`` (issue 5 item 7), in this order.
CSV_COLUMNS = ("t_s", "q_pa", "mach", "alpha_eff_deg", "thrust_n", "mass_kg", "x_cg_m",
               "x_cp_m", "j_n_kgm2", "c_n_alpha_per_rad", "mu_alpha", "mu_f",
               "mu_alpha_prime", "mu_c", "mu_t", "kp", "kd", "gain_margin_db",
               "phase_margin_deg", "mode", "q_alpha_pa_rad", "stable", "flagged",
               "delay_margin_s")

#: Dynamic pressure defining "re-entry" among the key times (first time after apogee), Pa.
REENTRY_Q_PA = 1.0e3


def trajectory_columns(tr: Trajectory) -> dict:
    """Trajectory columns with ``t_s``, without repeated times (the touchdown row may repeat
    the last time)."""
    t = np.asarray(tr.time_s, float)
    keep = np.concatenate([[True], np.diff(t) > 0])
    cols = {k: np.asarray(v)[keep] for k, v in tr.columns.items() if np.ndim(v) == 1}
    cols["t_s"] = t[keep]
    return cols


@dataclass
class GainsAnalysis:
    """Everything ``rlvstab gains`` prints and writes (one trajectory, one design).

    Attributes
    ----------
    columns : dict
        Trajectory columns (:func:`trajectory_columns`).
    history, schedule, linear
        Effectiveness history, gain schedule and linear analysis (:mod:`rlvstab.analysis`).
    mode : numpy.ndarray
        Allocation mode (Table 3) at every time.
    phases, events : list, dict
        Flight phases ``(name, t0, t1)`` and event times of the trajectory, s.
    key_times : list of dict
        ``{"name", "t_s", "index"}`` (:func:`key_times`).
    flags : list of tuple
        Flagged regions ``(t0_s, t1_s, reason)`` (:func:`flag_regions`).
    trajectory : str
        Description of the trajectory analysed.
    iterations, converged
        Design iterations on the closed loop (:func:`rlvstab.studies.gains.iterate`).
    """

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
        """The :data:`CSV_COLUMNS` as arrays."""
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

    def to_dict(self) -> dict:
        """The ``gains`` mapping of the report's stability section (arrays kept)."""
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
        """``--json`` document: :meth:`to_dict` with the poles as real/imag arrays."""
        d = self.to_dict()
        p = np.asarray(self.linear.poles)
        d["poles"] = {"t_s": self.linear.t_s, "real": p.real, "imag": p.imag}
        return d


#: Flagged intervals closer than this are merged into one region, s.
FLAG_MERGE_GAP_S = 1.0


def flag_regions(t, lin, merge_gap_s: float = FLAG_MERGE_GAP_S) -> list:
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


def key_times(columns: dict, events: dict, q_alpha, vehicle=None) -> list:
    """Key times of the flight: ``[{"name", "t_s", "index"}]`` (sample indices).

    lift-off+ (first sample >= 1 s), max Q of the launch, MECO- (last powered sample),
    separation, re-entry (first time after apogee with Q >= :data:`REENTRY_Q_PA`),
    re-ignition (the first thrust after ``recovery_start``), max recovery Q-alpha
    (:func:`default_trim_times` as :func:`rlvstab.analysis.trim_study.trajectory_times`:
    away from transients and manoeuvres and, with the ``vehicle``, from saturation) and
    touchdown- (last sample before touchdown, or the end of the trajectory).
    """
    from rlvstab.analysis.trim import default_trim_times
    from rlvstab.analysis.trim_study import design_point_settings, transient_samples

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
    s = design_point_settings()
    d = default_trim_times(t, q_alpha, columns["thrust_n"], events,
                           mode=columns.get("allocation_mode"),
                           transient=transient_samples(columns, vehicle, s),
                           settle_s=s.settle_s, smooth_s=s.smooth_s)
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


def allocation_modes(vehicle, columns, history, events, mission_meco, mission_sep):
    """Allocation mode of Table 3 at every time: the one the closed loop recorded, else
    :func:`rlvstab.control.allocation.mode_sequence` on the effectiveness history."""
    from rlvstab.control.allocation import AllocationConfig, mode_sequence

    if "allocation_mode" in columns:
        return np.asarray(columns["allocation_mode"], float).round().astype(int)
    cfg = AllocationConfig.from_vehicle(vehicle)
    return mode_sequence(columns["t_s"], history.mu_f, columns["thrust_n"],
                         events.get("meco", mission_meco), events.get("separation", mission_sep),
                         cfg)


def analyse(vehicle: Vehicle, result: MissionResult, wn: float = 4.0, zeta: float = 0.8,
            sigma_d: float = 0.2, gm_min_db: float = 6.0, pm_min_deg: float = 30.0,
            verify_points: int = 0, trajectory: str = "") -> GainsAnalysis:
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
    mode = allocation_modes(vehicle, cols, hist, events, meco, events.get("separation", meco))
    return GainsAnalysis(columns=cols, history=hist, schedule=sched, linear=lin, mode=mode,
                         phases=list(tr.phases), events=events,
                         key_times=key_times(cols, events, hist.q_alpha, vehicle),
                         flags=flag_regions(cols["t_s"], lin), trajectory=trajectory)
