"""Flight condition of the trim analysis at one time of a trajectory (Sec. V.B).

:class:`FlightCondition` holds the inputs of Eq. (56) (Q, Mach, alpha0, |v_air|, thrust, the
stations and areas) and the corner-case factors ``mu_alpha_scale``/``mu_f_scale``;
:func:`condition_at` interpolates one from trajectory columns; :func:`default_trim_times`
finds the paper's two trim times (Fig. 15: re-ignition and the recovery maximum of Q alpha,
robust to transients and isolated samples).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np

from rlvstab.errors import ConfigError
from rlvstab.vehicle.fins import fin_term_m3

__all__ = ["DEG", "CNCallable", "FlightCondition", "default_trim_times", "reignition_time",
           "condition_at", "wrap_pi"]

DEG = math.pi / 180.0

CNCallable = Callable[[np.ndarray, Any], np.ndarray]


@dataclass(frozen=True)
class FlightCondition:
    """Flight condition at one time of a trajectory, the input of Eq. (56).

    Parameters
    ----------
    t_s : float
        Time, s.
    q_pa : float
        Dynamic pressure Q, Pa (> 0).
    mach : float
        Mach number.
    alpha0_rad : float
        Simulated (no-wind) signed pitch-plane angle of attack, rad.
    airspeed_mps : float
        ``|v_air|``, m/s (> 0).
    thrust_n : float
        Thrust T_ref, N (>= 0).
    x_cg_m, x_cp_m, x_pvp_m, x_fin_m : float
        CG, centre of pressure (at alpha0; used when no x_cp callable is given), TVC pivot
        and fin stations, m.
    s_ref_m2, s_fin_m2 : float
        Reference area and area of one fin, m^2.
    c_fin_max : float
        Maximum fin normal-force coefficient (Eq. 27).
    configuration : str
        ``"first_stage"`` or ``"full_vehicle"`` (which aero table applies).
    mu_alpha_scale, mu_f_scale : float
        Multiplicative corner-case factors of mu_alpha and mu_f (see the module docstring).
    """

    t_s: float
    q_pa: float
    mach: float
    alpha0_rad: float
    airspeed_mps: float
    thrust_n: float
    x_cg_m: float
    x_cp_m: float
    x_pvp_m: float
    x_fin_m: float
    s_ref_m2: float
    s_fin_m2: float
    c_fin_max: float
    configuration: str = "first_stage"
    mu_alpha_scale: float = 1.0
    mu_f_scale: float = 1.0

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if f.name == "configuration":
                continue
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v)):
                raise ConfigError(f"must be a finite number, got {v!r}",
                                  key=f"condition.{f.name}", value=v)
        if not self.q_pa > 0:
            raise ConfigError(f"dynamic pressure is {self.q_pa:g} Pa at t = {self.t_s:g} s: "
                              "trim (Eq. 56) needs Q > 0 (choose a time in the atmosphere)",
                              key="condition.q_pa", value=self.q_pa)
        if not self.airspeed_mps > 0:
            raise ConfigError("airspeed must be > 0 m/s for Eq. (57)",
                              key="condition.airspeed_mps", value=self.airspeed_mps)
        if self.thrust_n < 0:
            raise ConfigError("thrust must be >= 0 N", key="condition.thrust_n",
                              value=self.thrust_n)
        if self.mu_alpha_scale < 0 or self.mu_f_scale < 0:
            raise ConfigError("corner scales must be >= 0", key="condition.mu_*_scale",
                              value=(self.mu_alpha_scale, self.mu_f_scale))

    @classmethod
    def from_state(cls, state: Mapping[str, Any], vehicle: Any,
                   configuration: str | None = None) -> "FlightCondition":
        """Build from one trajectory row (``Trajectory.at(t)``) and a vehicle.

        Parameters
        ----------
        state : Mapping
            Needs ``t_s, q_pa, mach, alpha_rad, speed_air_mps, thrust_n, x_cg_m, x_cp_m``;
            ``configuration`` (0 full vehicle, 1 first stage) if present.
        vehicle : object
            ``aero.s_ref_m2, fins.area_m2, fins.c_fin_max, fins.x_fin_m, engine.x_pvp_m`` (or
            an :class:`~rlvstab.analysis.effectiveness.EffectorGeometry`).
        configuration : str, optional
            Overrides the configuration read from ``state``.

        Returns
        -------
        FlightCondition
        """
        from rlvstab.analysis.effectiveness import EffectorGeometry

        g = EffectorGeometry.from_vehicle(vehicle)
        if configuration is None:
            code = state.get("configuration", 1)
            configuration = "full_vehicle" if int(round(float(code))) == 0 else "first_stage"
        return cls(t_s=float(state["t_s"]), q_pa=float(state["q_pa"]),
                   mach=float(state["mach"]), alpha0_rad=float(state["alpha_rad"]),
                   airspeed_mps=float(state["speed_air_mps"]),
                   thrust_n=float(state["thrust_n"]), x_cg_m=float(state["x_cg_m"]),
                   x_cp_m=float(state["x_cp_m"]), x_pvp_m=g.x_pvp_m, x_fin_m=g.x_fin_m,
                   s_ref_m2=g.s_ref_m2, s_fin_m2=g.s_fin_m2, c_fin_max=g.c_fin_max,
                   configuration=configuration)

    def scaled(self, mu_alpha_scale: float, mu_f_scale: float) -> "FlightCondition":
        """Copy with the corner-case factors set (absolute, not compounded)."""
        return dataclasses.replace(self, mu_alpha_scale=float(mu_alpha_scale),
                                   mu_f_scale=float(mu_f_scale))

    @property
    def tvc_coefficient_m3(self) -> float:
        """``T/Q (x_CG - x_PVP)``: the TVC term per unit sin(beta_TVC), m^3."""
        return self.thrust_n / self.q_pa * (self.x_cg_m - self.x_pvp_m)

    @property
    def fin_coefficient_m3(self) -> float:
        """``mu_f_scale 2 S_fin (x_fin - x_CG) C_fin_max`` (the fin term of Eq. 56), m^3."""
        return self.mu_f_scale * fin_term_m3(self.s_fin_m2, self.c_fin_max, self.x_fin_m,
                                             self.x_cg_m)

    def to_dict(self) -> dict:
        """The ``condition`` block of ``rlvstab trim --json`` (degrees for alpha0)."""
        return {"q_pa": self.q_pa, "mach": self.mach,
                "alpha0_deg": math.degrees(self.alpha0_rad),
                "airspeed_mps": self.airspeed_mps, "thrust_n": self.thrust_n,
                "x_cg_m": self.x_cg_m, "x_cp_m": self.x_cp_m, "x_pvp_m": self.x_pvp_m,
                "x_fin_m": self.x_fin_m, "s_ref_m2": self.s_ref_m2,
                "s_fin_m2": self.s_fin_m2, "c_fin_max": self.c_fin_max,
                "configuration": self.configuration,
                "mu_alpha_scale": self.mu_alpha_scale, "mu_f_scale": self.mu_f_scale}


def _running_median(t, x, window_s, at):
    """Centred running median of ``x`` over ``window_s`` seconds at the samples ``at``
    (indices), on the median sample spacing (near the ends: the edge value repeated)."""
    dt = float(np.median(np.diff(t))) if t.size > 1 else window_s
    half = max(int(round(window_s / 2.0 / dt)), 0) if dt > 0 else 0
    padded = np.pad(np.asarray(x, float), half, mode="edge")
    win = np.lib.stride_tricks.sliding_window_view(padded, 2 * half + 1)
    return np.median(win[np.asarray(at)], axis=1)


def _transient_mask(t, starts_s, before_s, after_s):
    """True where ``t`` lies in ``[s - before_s, s + after_s]`` of any ``s`` in ``starts_s``."""
    bad = np.zeros(t.size, bool)
    for s in starts_s:
        bad |= (t >= s - before_s) & (t <= s + after_s)
    return bad


def reignition_time(t_s, thrust_n, events: Mapping[str, float]) -> float | None:
    """Re-ignition: the first sample with thrust > 0 at or after ``recovery_start`` (else
    after ``separation`` or ``meco``), s; None if the engine never lights again.

    The recovery phase may begin with the engine off (a coast under guidance), so the event
    alone is not the re-ignition: at the event T can be 0 and the TVC has no moment.
    """
    t = np.asarray(t_s, float)
    th = np.asarray(thrust_n, float)
    t0 = events.get("recovery_start", events.get("separation", events.get("meco")))
    if t0 is None or not math.isfinite(t0):
        return None
    on = np.flatnonzero((t >= t0) & (th > 0))
    return float(t[on[0]]) if on.size else None


def default_trim_times(t_s, q_alpha_pa_rad, thrust_n, events: Mapping[str, float],
                       mode=None, transient=None, settle_s: float = 5.0,
                       smooth_s: float = 2.0) -> dict:
    """The paper's two trim times (Fig. 15) found on a trajectory, robustly.

    The maximum recovery Q-alpha is a design point, so it must be a real flight condition:
    it is the maximum of the Q-alpha smoothed by a centred running median over ``smooth_s``
    (an isolated sample, or a spike shorter than half the window, cannot win), among the
    samples after the first ``settle_s`` of the burn, at least ``settle_s`` after any
    allocation-mode switch, and away from the ``transient`` samples (``smooth_s`` before to
    ``settle_s`` after each: an actuator at its limit, or a manoeuvre, is not a trim).

    Parameters
    ----------
    t_s, q_alpha_pa_rad, thrust_n : array_like
        Trajectory columns.
    events : Mapping[str, float]
        Mission events (``recovery_start``, ``separation``, ``meco``; see
        :func:`reignition_time`).
    mode : array_like, optional
        Allocation mode (Table 3) at every sample; its switches are transients.
    transient : array_like of bool, optional
        True where the flight is not in trim (a fin or the TVC at its limit, body rates of
        a manoeuvre; :func:`rlvstab.analysis.trim_study.transient_samples`).
    settle_s, smooth_s : float
        Seconds ignored after re-ignition and mode switches; median window, s.

    Returns
    -------
    dict
        ``{"reignition_s": float or None, "max_recovery_q_alpha_s": float or None}`` (the
        paper: 288 s and 335 s).
    """
    t = np.asarray(t_s, float)
    qa = np.asarray(q_alpha_pa_rad, float)
    t_re = reignition_time(t, thrust_n, events)
    t_max = None
    if t_re is not None:
        ok = t >= t_re + settle_s
        if mode is not None:
            m = np.asarray(mode, float)
            switches = t[1:][np.diff(m) != 0]
            ok &= ~_transient_mask(t, switches, 0.0, settle_s)
        if transient is not None:
            ok &= ~_transient_mask(t, t[np.asarray(transient, bool)], smooth_s, settle_s)
        if np.any(ok):
            idx = np.flatnonzero(ok)
            smooth = _running_median(t, qa, smooth_s, idx)
            top = idx[smooth >= smooth.max()]        # ties of the median: the largest sample
            t_max = float(t[top[np.argmax(qa[top])]])
    return {"reignition_s": t_re, "max_recovery_q_alpha_s": t_max}


def condition_at(columns: Mapping[str, Any], t_s: float, vehicle: Any,
                 q_min_pa: float = 1.0, source: str = "--t") -> FlightCondition:
    """Flight condition at time ``t_s`` of a trajectory (linear interpolation of the columns).

    Parameters
    ----------
    columns : Mapping[str, array_like]
        Trajectory columns including ``t_s`` (or ``time_s``) and those of
        :meth:`FlightCondition.from_state`.
    t_s : float
        Time, s.
    vehicle : object
        Geometry (see :meth:`FlightCondition.from_state`).
    q_min_pa : float
        Dynamic pressure below which trim is meaningless (default 1 Pa).
    source : str
        Flag named in errors.

    Raises
    ------
    ConfigError
        ``t_s`` outside the trajectory, or Q < q_min there (the message names the nearest
        time with Q >= q_min).
    """
    t = np.asarray(columns["t_s"] if "t_s" in columns else columns["time_s"], float)
    if not (math.isfinite(t_s) and t[0] <= t_s <= t[-1]):
        raise ConfigError(f"time {t_s:g} s is outside the trajectory [{t[0]:g}, {t[-1]:g}] s",
                          source=source, value=t_s)
    names = ("q_pa", "mach", "alpha_rad", "speed_air_mps", "thrust_n", "x_cg_m", "x_cp_m",
             "configuration")
    row = {"t_s": float(t_s)}
    for n in names:
        if n in columns:
            col = np.asarray(columns[n], float)
            if n == "configuration":
                row[n] = float(col[min(np.searchsorted(t, t_s), t.size - 1)])
            elif n == "alpha_rad":   # interpolate the angle without the +-pi jump
                un = np.unwrap(col)
                row[n] = float(wrap_pi(np.interp(t_s, t, un)))
            else:
                row[n] = float(np.interp(t_s, t, col))
    q = np.asarray(columns["q_pa"], float)
    if row["q_pa"] < q_min_pa:
        ok = np.flatnonzero(q >= q_min_pa)
        hint = ""
        if ok.size:
            j = ok[np.argmin(np.abs(t[ok] - t_s))]
            hint = f"; the nearest time in the atmosphere is {t[j]:.1f} s (Q = {q[j]:.0f} Pa)"
        raise ConfigError(f"dynamic pressure at t = {t_s:g} s is {row['q_pa']:.3g} Pa (< "
                          f"{q_min_pa:g} Pa): no aerodynamic moment to trim{hint}",
                          source=source, value=t_s)
    return FlightCondition.from_state(row, vehicle)


def wrap_pi(a):
    """Wrap angles to (-pi, pi]."""
    a = np.asarray(a, float)
    return np.where((a + math.pi) % (2 * math.pi) == 0, math.pi,
                    (a + math.pi) % (2 * math.pi) - math.pi)
