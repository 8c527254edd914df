"""Pole-placement gain schedule for the PD attitude law, Eqs. (50)-(52), Fig. 8b.

Controller structure (the one that reproduces Eq. (52) exactly)
---------------------------------------------------------------
The plant is ``theta / m_ctr = 1 / (s^2 - mu)`` (Eq. 50) with ``mu = mu_alpha'``.  The law of
Fig. 7 is a PD whose derivative of the *reference* is taken through the first-order filter
``s / (sigma_d s + 1)`` ("used to calculate the reference pitch rate command", Sec. IV),
while the measured rate is fed back directly::

    m_ctr = k_p (theta_ref - theta) + k_d (s / (sigma_d s + 1) theta_ref - theta_dot).

Then ``theta (s^2 + k_d s + k_p - mu) = (k_p + k_d s / (sigma_d s + 1)) theta_ref``, i.e.

    theta / theta_ref = ((k_d + sigma_d k_p) s + k_p)
                        / ((sigma_d s + 1)(s^2 + k_d s + k_p - mu)),

which is Eq. (52) term by term.  (Filtering the derivative of the error instead gives the
same numerator but the denominator ``sigma_d s^3 + s^2 + (k_d + sigma_d (k_p - mu)) s +
k_p - mu``, which is not Eq. (52).)  The feedback part is the state feedback
``u = -[k_p, k_d] [theta, theta_dot]`` on the state-space model ``A = [[0, 1], [mu, 0]]``,
``B = [0, 1]^T``, so the pole placement of python-control gives ``K = [k_p, k_d]``, and the
closed form is

    k_p = w_n^2 + mu,        k_d = 2 zeta w_n.

The third closed-loop pole of Eq. (52) is the filter's ``-1/sigma_d``.

``control.acker`` and ``control.place`` cost far more per point than the closed form
(``docs/model-costs.md``) and ``place`` fails for the repeated real pair at ``zeta = 1``, so
the schedule is computed with the closed form and verified against ``control.acker`` on an
evenly spaced subsample (``verify_points``).
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from rlvstab.errors import ConfigError

__all__ = ["GainSchedule", "IterationSettings", "ScheduleIteration", "check_design",
           "closed_form_gains", "design_poles", "iteration_settings", "place_gains",
           "gain_schedule", "iterate_schedule", "schedule_change"]


def check_design(wn: float, zeta: float, sigma_d: float = 0.2) -> None:
    """Validate the design parameters.

    Raises
    ------
    ConfigError
        ``wn <= 0`` (flag ``--wn``), ``zeta <= 0`` (flag ``--zeta``) or ``sigma_d <= 0``;
        non-finite values as well.
    """
    if not (math.isfinite(wn) and wn > 0):
        raise ConfigError(f"natural frequency must be a finite number > 0 rad/s, got {wn!r}",
                          source="--wn", value=wn)
    if not (math.isfinite(zeta) and zeta > 0):
        raise ConfigError(f"damping ratio must be a finite number > 0, got {zeta!r}",
                          source="--zeta", value=zeta)
    if not (math.isfinite(sigma_d) and sigma_d > 0):
        raise ConfigError(f"derivative filter time constant must be a finite number > 0 s, "
                          f"got {sigma_d!r}", source="sigma_d", value=sigma_d)


def closed_form_gains(mu, wn: float = 4.0, zeta: float = 0.8):
    """PD gains giving the 2nd-order factor of Eq. (52) frequency ``wn`` and damping ``zeta``.

    Parameters
    ----------
    mu : array_like
        mu_alpha' (Eq. 33), 1/s^2.
    wn : float
        Natural frequency, rad/s.
    zeta : float
        Damping ratio.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``k_p = wn^2 + mu`` (1/s^2) and ``k_d = 2 zeta wn`` (1/s, broadcast to mu's shape).
    """
    mu = np.asarray(mu, float)
    return wn * wn + mu, np.full_like(mu, 2.0 * zeta * wn)


def design_poles(wn: float, zeta: float) -> np.ndarray:
    """The two poles of ``s^2 + 2 zeta wn s + wn^2`` (complex pair for ``zeta < 1``)."""
    return np.roots([1.0, 2.0 * zeta * wn, wn * wn]).astype(complex)


def place_gains(mu: float, wn: float = 4.0, zeta: float = 0.8) -> tuple[float, float]:
    """Gains from python-control's Ackermann pole placement (``control.acker``).

    State-space model of Eq. (50): ``x = [theta, theta_dot]``, ``A = [[0, 1], [mu, 0]]``,
    ``B = [[0], [1]]``, ``u = -K x``; returns ``(K[0], K[1]) = (k_p, k_d)``.
    """
    import control

    k = control.acker(np.array([[0.0, 1.0], [float(mu), 0.0]]), np.array([[0.0], [1.0]]),
                      design_poles(wn, zeta))
    k = np.asarray(k, float).ravel()
    return float(k[0]), float(k[1])


@dataclass(frozen=True)
class GainSchedule:
    """Time-scheduled PD gains (Fig. 8b).

    Parameters
    ----------
    t_s : numpy.ndarray
        Schedule times, s (increasing).
    kp : numpy.ndarray
        Proportional gain, 1/s^2 (specific moment per rad).
    kd : numpy.ndarray
        Derivative gain, 1/s.
    mu_alpha_prime : numpy.ndarray
        The mu_alpha' the gains were designed for, 1/s^2.
    wn : float
        Natural frequency of the design, rad/s.
    zeta : float
        Damping ratio of the design.
    sigma_d : float
        Derivative filter time constant, s.
    verified_max_abs_error : float
        Largest ``|K_control - K_closed_form|`` over the verified subsample (NaN if none).
    verified_points : int
        Number of points verified with python-control.
    """

    t_s: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    mu_alpha_prime: np.ndarray
    wn: float = 4.0
    zeta: float = 0.8
    sigma_d: float = 0.2
    verified_max_abs_error: float = math.nan
    verified_points: int = 0
    _t_list: list = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_t_list", [float(t) for t in np.asarray(self.t_s)])
        # the gains as Python floats for :meth:`at` (the same IEEE operations as on numpy
        # scalars, without their per-operation cost); not fields: the content is the arrays
        object.__setattr__(self, "_kp_list", np.asarray(self.kp, dtype=float).tolist())
        object.__setattr__(self, "_kd_list", np.asarray(self.kd, dtype=float).tolist())
        object.__setattr__(self, "_mu_list",
                           np.asarray(self.mu_alpha_prime, dtype=float).tolist())

    def at(self, t_s: float) -> tuple[float, float]:
        """Gains at time ``t_s`` by linear interpolation (clamped), fast scalar path.

        Returns
        -------
        (float, float)
            ``(k_p, k_d)``.
        """
        ts = self._t_list
        n = len(ts)
        kp, kd = self._kp_list, self._kd_list
        if n == 1 or t_s <= ts[0]:
            return kp[0], kd[0]
        if t_s >= ts[-1]:
            return kp[-1], kd[-1]
        i = bisect.bisect_right(ts, t_s) - 1
        w = (t_s - ts[i]) / (ts[i + 1] - ts[i])
        return (float(kp[i] + w * (kp[i + 1] - kp[i])), float(kd[i] + w * (kd[i + 1] - kd[i])))

    def mu_at(self, t_s: float) -> float:
        """The design's mu_alpha' (Eq. 33) at ``t_s``, 1/s^2, interpolated as :meth:`at`
        interpolates the gains (so ``k_p = w_n^2 + mu`` holds between the knots too)."""
        ts, mu = self._t_list, self._mu_list
        if len(ts) == 1 or t_s <= ts[0]:
            return mu[0]
        if t_s >= ts[-1]:
            return mu[-1]
        i = bisect.bisect_right(ts, t_s) - 1
        w = (t_s - ts[i]) / (ts[i + 1] - ts[i])
        return float(mu[i] + w * (mu[i + 1] - mu[i]))

    def closed_loop_poles(self) -> np.ndarray:
        """Design closed-loop poles of Eq. (52) per time, shape (n, 3): the 2nd-order pair
        (roots of ``s^2 + k_d s + k_p - mu``) and ``-1/sigma_d``."""
        kp, kd, mu = (np.asarray(x, float) for x in (self.kp, self.kd, self.mu_alpha_prime))
        disc = np.sqrt((kd * kd - 4.0 * (kp - mu)).astype(complex))
        return np.column_stack([(-kd + disc) / 2, (-kd - disc) / 2,
                                np.full(kp.shape, -1.0 / self.sigma_d, complex)])

    def to_dict(self) -> dict:
        """Arrays as lists plus the design parameters."""
        return {f.name: (np.asarray(getattr(self, f.name)).tolist()
                         if isinstance(getattr(self, f.name), np.ndarray)
                         else getattr(self, f.name))
                for f in dataclasses.fields(self) if not f.name.startswith("_")}

    def to_csv(self, path) -> None:
        """Write ``t_s, mu_alpha_prime, kp, kd`` as CSV."""
        np.savetxt(path, np.column_stack([self.t_s, self.mu_alpha_prime, self.kp, self.kd]),
                   delimiter=",", header="t_s,mu_alpha_prime,kp,kd", comments="",
                   fmt="%.10g")


def gain_schedule(t_s, mu_alpha_prime, wn: float = 4.0, zeta: float = 0.8,
                  sigma_d: float = 0.2, verify_points: int = 16,
                  verify_tol: float = 1e-6) -> GainSchedule:
    """Pole-placement gain schedule along a trajectory (Sec. IV.A, Fig. 8b).

    Parameters
    ----------
    t_s : array_like
        Times, s.
    mu_alpha_prime : array_like
        mu_alpha'(t) (Eq. 33), 1/s^2, same length as ``t_s``.
    wn : float
        Natural frequency of the 2nd-order factor of Eq. (52), rad/s (``--wn``, > 0).
    zeta : float
        Damping ratio (``--zeta``, > 0).
    sigma_d : float
        Derivative filter time constant, s (Fig. 7: 0.2 s).
    verify_points : int
        Number of evenly spaced points (plus the extreme-mu points) recomputed with
        ``control.acker`` and compared with the closed form; 0 skips the check.
    verify_tol : float
        Allowed ``|K_control - K_closed_form| / max(1, |K|)``.

    Returns
    -------
    GainSchedule

    Raises
    ------
    ConfigError
        Invalid design parameters or inputs (non-finite mu, length mismatch).
    RuntimeError
        python-control disagrees with the closed form (a bug, not a user error).
    """
    check_design(wn, zeta, sigma_d)
    t = np.asarray(t_s, float).ravel()
    mu = np.asarray(mu_alpha_prime, float).ravel()
    if t.shape != mu.shape or t.size == 0:
        raise ConfigError(f"t_s and mu_alpha_prime must be non-empty and of equal length, got "
                          f"{t.size} and {mu.size}", key="mu_alpha_prime", value=mu.size)
    if not np.all(np.isfinite(mu)):
        bad = int(np.flatnonzero(~np.isfinite(mu))[0])
        raise ConfigError(f"mu_alpha_prime must be finite; not finite at t = {t[bad]:.3f} s",
                          key="mu_alpha_prime", value=float(mu[bad]))
    kp, kd = closed_form_gains(mu, wn, zeta)
    err = math.nan
    idx = np.array([], int)
    if verify_points > 0:
        idx = np.unique(np.concatenate([
            np.linspace(0, t.size - 1, min(verify_points, t.size)).round().astype(int),
            [int(np.argmin(mu)), int(np.argmax(mu))]]))
        err = 0.0
        for i in idx:
            k_ctl = place_gains(mu[i], wn, zeta)
            e = max(abs(k_ctl[0] - kp[i]) / max(1.0, abs(kp[i])),
                    abs(k_ctl[1] - kd[i]) / max(1.0, abs(kd[i])))
            err = max(err, e)
        if err > verify_tol:
            raise RuntimeError(f"python-control pole placement differs from the closed form "
                               f"by {err:.3g} (relative)")
    return GainSchedule(t_s=t, kp=kp, kd=kd, mu_alpha_prime=mu, wn=float(wn),
                        zeta=float(zeta), sigma_d=float(sigma_d),
                        verified_max_abs_error=err, verified_points=int(idx.size))


@dataclass(frozen=True)
class ScheduleIteration:
    """Result of the design -> closed-loop simulation -> redesign loop (Sec. IV.A).

    Parameters
    ----------
    schedule : GainSchedule
        The last schedule designed (from the last simulated mu history).
    changes : tuple of float
        Relative change of mu_alpha' after each simulation (see :func:`iterate_schedule`).
    converged : bool
        ``changes[-1] <= tol``.
    n_iter : int
        Number of closed-loop simulations run.
    final_change : float
        ``changes[-1]``.
    last_output : object
        What the last call of ``simulate`` returned (e.g. the trajectory's history).
    """

    schedule: GainSchedule
    changes: tuple
    converged: bool
    n_iter: int
    final_change: float
    last_output: Any = None

    def to_dict(self) -> dict:
        """Summary (without the schedule arrays)."""
        return {"changes": list(self.changes), "converged": self.converged,
                "n_iter": self.n_iter, "final_change": self.final_change}


@dataclass(frozen=True)
class IterationSettings:
    """Closed-loop schedule iteration (``[iteration]`` of
    ``rlvstab/data/analysis/gain_design.toml``).

    Parameters
    ----------
    c_n_alpha : {'knots', 'difference'}
        Gradient of C_N in mu_alpha (Eq. 17) for the design:
        :meth:`~rlvstab.vehicle.aerodynamics.AeroTable.c_n_alpha_knots` (continuous) or
        :meth:`~rlvstab.vehicle.aerodynamics.AeroTable.c_n_alpha` (the flight's difference).
    tol : float
        Convergence threshold of :func:`schedule_change` with ``criterion='stiffness'``.
    max_iter : int
        Largest number of closed-loop flights.
    relaxation : float
        ``lambda`` of ``mu <- mu + lambda (mu_flown - mu)``, in (0, 1].
    """

    c_n_alpha: str
    tol: float
    max_iter: int
    relaxation: float


def iteration_settings() -> IterationSettings:
    """The ``[iteration]`` table of ``rlvstab/data/analysis/gain_design.toml``.

    Raises
    ------
    ConfigError
        A value out of its range.
    """
    import tomllib
    from importlib import resources

    path = resources.files("rlvstab") / "data" / "analysis" / "gain_design.toml"
    d = tomllib.loads(path.read_text(encoding="utf-8"))["iteration"]
    st = IterationSettings(c_n_alpha=str(d["c_n_alpha"]), tol=float(d["tol"]),
                           max_iter=int(d["max_iter"]), relaxation=float(d["relaxation"]))
    if st.c_n_alpha not in ("knots", "difference"):
        raise ConfigError("c_n_alpha must be 'knots' or 'difference'", source=str(path),
                          key="c_n_alpha", value=st.c_n_alpha)
    if not (0.0 < st.relaxation <= 1.0):
        raise ConfigError("relaxation must be in (0, 1]", source=str(path),
                          key="relaxation", value=st.relaxation)
    if not (st.tol > 0) or st.max_iter < 1:
        raise ConfigError("tol must be > 0 and max_iter >= 1", source=str(path), key="tol",
                          value=(st.tol, st.max_iter))
    return st


def schedule_change(mu_design, mu_flown, wn: float = 4.0, criterion: str = "stiffness"
                    ) -> float:
    """How far a flight's mu_alpha' is from the one its schedule was designed for.

    With the gains of Eq. (52), ``k_p = w_n^2 + mu_design`` and ``k_d = 2 zeta w_n``, the
    plant of Eq. (50) with ``mu_flown`` closes the loop on ``s^2 + 2 zeta w_n s + w_n^2
    (1 + e)`` with ``e = (mu_design - mu_flown) / w_n^2``: the designed pair's stiffness is
    off by ``e``, its natural frequency by about ``e / 2`` and its damping ratio by about
    ``-e / 2``.

    Parameters
    ----------
    mu_design, mu_flown : array_like
        mu_alpha' (Eq. 33) on the schedule grid, 1/s^2.
    wn : float
        Design natural frequency, rad/s.
    criterion : {'stiffness', 'relative'}
        ``'stiffness'``: ``max |mu_flown - mu_design| / w_n^2`` (the largest ``|e|``);
        ``'relative'``: ``max |mu_flown - mu_design| / max |mu_design|`` (scale-free, the
        former criterion; it depends on the largest |mu| anywhere in the flight).

    Returns
    -------
    float
    """
    old = np.asarray(mu_design, float)
    d = np.max(np.abs(np.asarray(mu_flown, float) - old))
    if criterion == "stiffness":
        return float(d / (wn * wn))
    if criterion == "relative":
        return float(d / max(float(np.max(np.abs(old))), 1e-12))
    raise ConfigError("criterion must be 'stiffness' or 'relative'", key="criterion",
                      value=criterion)


def _mu_from_output(out, t_ref: np.ndarray) -> np.ndarray:
    """mu_alpha' on ``t_ref`` from a simulator output (array, (t, mu) pair or history)."""
    if hasattr(out, "t_s") and hasattr(out, "mu_alpha_prime"):
        t, mu = np.asarray(out.t_s, float), np.asarray(out.mu_alpha_prime, float)
    elif isinstance(out, tuple) and len(out) == 2:
        t, mu = np.asarray(out[0], float), np.asarray(out[1], float)
    else:
        mu = np.asarray(out, float)
        if mu.shape != t_ref.shape:
            raise ConfigError(f"simulator returned {mu.shape} values of mu_alpha_prime; "
                              f"expected {t_ref.shape} (or a (t_s, mu) pair)",
                              key="simulate", value=mu.shape)
        return mu
    return np.interp(t_ref, t, mu)


def iterate_schedule(simulate: Callable[[GainSchedule], Any], t_s, initial_mu,
                     tol: float = 1e-3, max_iter: int = 10, wn: float = 4.0,
                     zeta: float = 0.8, sigma_d: float = 0.2,
                     verify_points: int = 0, *, criterion: str = "relative",
                     relaxation: float = 1.0) -> ScheduleIteration:
    """Iterate gain design and closed-loop simulation until mu_alpha'(t) converges.

    Each iteration designs a schedule (Eq. 52) from the current mu history ``mu``, runs
    ``simulate(schedule)`` and measures :func:`schedule_change` between ``mu`` and the
    flight's ``mu_new`` on the schedule's time grid (``criterion='relative'``:
    ``max|mu_new - mu| / max|mu|``; ``'stiffness'``: ``max|mu_new - mu| / w_n^2``).  Stops
    when it is ``<= tol`` or after ``max_iter`` simulations; otherwise the next design
    history is ``mu + relaxation (mu_new - mu)`` (the first flight's history is taken
    whole: the initial mu is the perfect-attitude flight's).  Returns the schedule
    redesigned from the last flight's history.

    Parameters
    ----------
    simulate : callable
        ``simulate(schedule) -> history``: an object with ``t_s`` and ``mu_alpha_prime``
        (e.g. :class:`~rlvstab.analysis.effectiveness.EffectivenessHistory`), a ``(t_s,
        mu)`` pair (interpolated onto ``t_s``), or an array on ``t_s``.
    t_s : array_like
        Schedule time grid, s.
    initial_mu : array_like
        Initial mu_alpha' (e.g. from the perfect-attitude trajectory), 1/s^2.
    tol : float
        Convergence threshold on the relative change (> 0).
    max_iter : int
        Maximum number of simulations (>= 1).
    wn, zeta, sigma_d : float
        Design parameters (see :func:`gain_schedule`).
    verify_points : int
        python-control check points for each design (default 0: closed form only).
    criterion : {'relative', 'stiffness'}
        See :func:`schedule_change`.
    relaxation : float
        In (0, 1]; 1 is plain substitution.

    Returns
    -------
    ScheduleIteration
    """
    if not (tol > 0):
        raise ConfigError(f"tolerance must be > 0, got {tol!r}", source="--tol", value=tol)
    if int(max_iter) < 1:
        raise ConfigError(f"max_iter must be >= 1, got {max_iter!r}", source="--max-iter",
                          value=max_iter)
    t = np.asarray(t_s, float).ravel()
    mu = np.asarray(initial_mu, float).ravel()
    changes: list[float] = []
    out = None
    if not (0.0 < relaxation <= 1.0):
        raise ConfigError(f"relaxation must be in (0, 1], got {relaxation!r}",
                          key="relaxation", value=relaxation)
    for k in range(int(max_iter)):
        sched = gain_schedule(t, mu, wn, zeta, sigma_d, verify_points=verify_points)
        out = simulate(sched)
        mu_new = _mu_from_output(out, t)
        change = schedule_change(mu, mu_new, wn, criterion)
        changes.append(change)
        if change <= tol or k == 0 or relaxation == 1.0:
            mu = mu_new
        else:
            mu = mu + relaxation * (mu_new - mu)
        if change <= tol:
            break
    sched = gain_schedule(t, mu, wn, zeta, sigma_d, verify_points=verify_points)
    return ScheduleIteration(schedule=sched, changes=tuple(changes),
                             converged=changes[-1] <= tol, n_iter=len(changes),
                             final_change=changes[-1], last_output=out)
