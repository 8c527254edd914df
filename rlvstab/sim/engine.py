"""Fixed-step simulation engine: RK4, zero-order-hold inputs, phases and located events.

A *system* is either an object with ``derivatives(t, x, u) -> sequence of float`` (and
optionally ``state_names``, ``quaternion_index``, ``norm_bounds``, as
:class:`rlvstab.dynamics.rigid_body.RigidBody6DOF` has) or a plain callable
``f(t, x, u)``.  States are lists of Python floats on the hot path.

Stepping
--------
* Steps end on the grid ``t0 + k dt`` (default ``dt = 0.1 s``, the paper's 10 Hz).
* The controller ``u = controller(t, x)`` is evaluated at the start of every step and
  ``u`` is held constant over the step (zero-order hold), including all RK4 stages.
* After each step the quaternion (if any) is renormalised and the state is checked:
  a NaN/Inf, or a norm beyond a bound (e.g. ``|r_i|``, ``|w_b|``), raises
  :class:`~rlvstab.errors.SimulationError` naming the time, the phase and the quantity.

Events and phases
-----------------
An :class:`Event` is a function ``g(t, x)`` whose sign change (optionally in one
direction) inside a step is located by re-integrating partial steps from the step start
with the same held input (Illinois regula falsi with bisection safeguard) to
``event_tol_s`` (default 1e-7 s).  Each RK4 partial step of length ``tau`` is itself a
4th-order solution at ``t + tau``, so the located state is as accurate as a grid state.

* non-terminal events are only recorded (time in ``Trajectory.events``; every occurrence in
  ``meta["event_log"]``); the step is not split;
* terminal events end the simulation at the event (last row = event state);
* a :class:`Phase` ends when its ``switch`` event fires: the step is cut at the event, the
  optional ``on_exit(t, x) -> x`` resets the state (e.g. drops a stage; a second row with
  the same time is stored), and the next phase starts there; the following step goes back
  to the grid.  The switch of the last phase ends the simulation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from rlvstab.errors import ConfigError, SimulationError
from rlvstab.sim.trajectory import Trajectory

__all__ = ["Event", "Phase", "simulate", "rk4_step", "unrolled_rk4_step", "time_event"]


@dataclass(frozen=True)
class Event:
    """A zero crossing of ``g(t, x)`` located in time.

    Parameters
    ----------
    name : str
        Key in ``Trajectory.events``.
    g : callable
        ``g(t_s, x) -> float``.
    terminal : bool
        Stop the simulation at the event.
    direction : int
        ``+1`` only rising crossings (``g`` from negative to non-negative), ``-1`` only
        falling, ``0`` both.
    """

    name: str
    g: Callable[[float, Sequence[float]], float]
    terminal: bool = False
    direction: int = 0

    def __post_init__(self):
        if self.direction not in (-1, 0, 1):
            raise ConfigError("event direction must be -1, 0 or +1", key=f"event {self.name}",
                              value=self.direction)


def time_event(name: str, t_event_s: float, terminal: bool = False) -> Event:
    """Event at a given time (e.g. stage separation at ``t_event_s``)."""
    te = float(t_event_s)
    return Event(name, lambda t, x: t - te, terminal=terminal, direction=1)


@dataclass(frozen=True)
class Phase:
    """A named flight phase.

    Parameters
    ----------
    name : str
        Phase name (in ``Trajectory.phases`` and error messages).
    switch : Event, optional
        Condition ending the phase (its ``terminal`` flag is ignored); ``None`` = the
        phase lasts until the end of the simulation.
    controller : callable, optional
        ``controller(t, x) -> u`` for this phase; default: the simulation's controller.
    system : object, optional
        Dynamics for this phase; default: the simulation's system (same state layout).
    events : tuple of Event
        Events active only during this phase.
    on_exit : callable, optional
        ``on_exit(t, x) -> x_new`` applied when the switch fires (state reset).
    """

    name: str
    switch: Event | None = None
    controller: Callable | None = None
    system: object | None = None
    events: tuple = field(default_factory=tuple)
    on_exit: Callable | None = None


def rk4_step(f, t: float, x: Sequence[float], u, h: float) -> list:
    """One classical Runge-Kutta step of length ``h`` with the input ``u`` held.

    Parameters
    ----------
    f : callable
        ``f(t, x, u) -> sequence of float``.
    t, h : float
        Start time and step, s.
    x : sequence of float
        State at ``t``.
    u : object
        Input held over the step.

    Returns
    -------
    list of float
        State at ``t + h``.
    """
    hh = 0.5 * h
    k1 = f(t, x, u)
    k2 = f(t + hh, [a + hh * b for a, b in zip(x, k1)], u)
    k3 = f(t + hh, [a + hh * b for a, b in zip(x, k2)], u)
    k4 = f(t + h, [a + h * b for a, b in zip(x, k3)], u)
    h6 = h / 6.0
    return [a + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
            for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]


def unrolled_rk4_step(n_states: int) -> Callable:
    """:func:`rk4_step` unrolled for a state of ``n_states`` floats (the hot-path form).

    The function is generated from the same stage and update formulas as
    :func:`rk4_step`, written out element by element (no ``zip``/list building), so it
    gives bit-identical results (tested) at about a fifth of the overhead: ~0.7 us
    instead of ~3.5 us per step for 7 states.

    Parameters
    ----------
    n_states : int
        Length of the state.

    Returns
    -------
    callable
        ``step(f, t, x, u, h) -> list of float``, same contract as :func:`rk4_step`.
    """
    n = int(n_states)
    if n < 1:
        raise ConfigError("an RK4 state needs at least one component", key="n_states",
                          value=n_states)
    idx = range(n)
    xs = ", ".join(f"x{i}" for i in idx) + ","

    def stage(k: str, h: str) -> str:
        return "[" + ", ".join(f"x{i} + {h} * {k}[{i}]" for i in idx) + "]"

    final = ", ".join(f"x{i} + h6 * (k1[{i}] + 2.0 * k2[{i}] + 2.0 * k3[{i}] + k4[{i}])"
                      for i in idx)
    src = (f"def step(f, t, x, u, h):\n"
           f"    hh = 0.5 * h\n"
           f"    {xs} = x\n"
           f"    k1 = f(t, x, u)\n"
           f"    k2 = f(t + hh, {stage('k1', 'hh')}, u)\n"
           f"    k3 = f(t + hh, {stage('k2', 'hh')}, u)\n"
           f"    k4 = f(t + h, {stage('k3', 'h')}, u)\n"
           f"    h6 = h / 6.0\n"
           f"    return [{final}]\n")
    namespace: dict = {}
    exec(compile(src, f"<rk4_step unrolled for {n} states>", "exec"), namespace)
    step = namespace["step"]
    step.__doc__ = f"rk4_step unrolled for {n} states (see unrolled_rk4_step)."
    return step


def _crossed(g0: float, g1: float, direction: int) -> bool:
    if direction >= 0 and g0 < 0.0 <= g1:
        return True
    if direction <= 0 and g0 > 0.0 >= g1:
        return True
    return False


class _PhaseRuntime:
    """Per-phase bound callables (built once per phase, not per step)."""

    __slots__ = ("phase", "f", "ctrl", "qi", "bounds", "names", "events", "kinds", "g")

    def __init__(self, phase: Phase, default_system, default_ctrl, global_events,
                 bounds_override):
        self.phase = phase
        system = phase.system if phase.system is not None else default_system
        self.f = system.derivatives if hasattr(system, "derivatives") else system
        if not callable(self.f):
            raise ConfigError("system must be callable f(t, x, u) or have derivatives()",
                              key=f"phase {phase.name}", value=type(system).__name__)
        self.ctrl = phase.controller if phase.controller is not None else default_ctrl
        self.qi = getattr(system, "quaternion_index", None)
        self.bounds = tuple(bounds_override if bounds_override is not None
                            else getattr(system, "norm_bounds", ()))
        self.names = tuple(getattr(system, "state_names", ()))
        evs, kinds = [], []
        if phase.switch is not None:
            evs.append(phase.switch)
            kinds.append(1)  # switch
        for ev in (*phase.events, *global_events):
            evs.append(ev)
            kinds.append(2 if ev.terminal else 0)  # 2 terminal, 0 record only
        self.events = tuple(evs)
        self.kinds = tuple(kinds)
        self.g = tuple(ev.g for ev in evs)


def _locate(f, t, x, u, h, g, direction, g0, g1, tol, qi):
    """Time ``tau`` in (0, h] just after the crossing of ``g``, and the state there."""
    a, fa = 0.0, g0
    b, fb = h, g1
    xb = None
    side = 0
    width_old = h
    for it in range(200):
        if b - a <= tol:
            break
        if it % 3 == 2 and (b - a) > 0.5 * width_old:
            c = 0.5 * (a + b)          # safeguard: regula falsi stalled
        else:
            c = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
            if not (a < c < b):
                c = 0.5 * (a + b)
            # keep tol/2 away from the ends, so that a root found (almost) exactly
            # closes the bracket on the next evaluation
            half = 0.5 * tol
            if c - a < half:
                c = a + half
            elif b - c < half:
                c = b - half
        if it % 3 == 2:
            width_old = b - a
        xc = rk4_step(f, t, x, u, c)
        if qi is not None:
            _renormalise(xc, qi)
        gc = g(t + c, xc)
        if _crossed(g0, gc, direction):
            b, fb, xb = c, gc, xc
            if side == 1:
                fa *= 0.5
            side = 1
            if gc == 0.0:
                break
        else:
            a, fa = c, gc
            if side == -1:
                fb *= 0.5
            side = -1
    if xb is None:
        xb = rk4_step(f, t, x, u, b)
        if qi is not None:
            _renormalise(xb, qi)
    return b, xb


def _initial_capacity(t0: float, tf: float, dt: float, n_phases: int) -> int:
    """Rows preallocated: the grid, plus two rows per phase switch (grown if exceeded)."""
    return int(math.ceil((tf - t0) / dt)) + 2 + 4 * n_phases


def _renormalise(x, qi):
    q1, q2, q3, q4 = x[qi], x[qi + 1], x[qi + 2], x[qi + 3]
    n = math.sqrt(q1 * q1 + q2 * q2 + q3 * q3 + q4 * q4)
    if n > 0.0:
        k = 1.0 / n
        x[qi] = q1 * k
        x[qi + 1] = q2 * k
        x[qi + 2] = q3 * k
        x[qi + 3] = q4 * k


def _check(x, t, rt: _PhaseRuntime, names):
    s = sum(x)
    if s - s != 0.0:  # NaN or Inf somewhere (or overflow of the sum)
        for j, v in enumerate(x):
            if not math.isfinite(v):
                name = names[j] if j < len(names) else f"x[{j}]"
                raise SimulationError(f"state became non-finite ({v})", time_s=t,
                                      phase=rt.phase.name, quantity=name)
        raise SimulationError("state overflowed (sum of the state is not finite)",
                              time_s=t, phase=rt.phase.name, quantity="state")
    for label, idx, lim in rt.bounds:
        n2 = 0.0
        for j in idx:
            n2 += x[j] * x[j]
        if n2 > lim * lim:
            raise SimulationError(f"divergence: {label} = {math.sqrt(n2):.6g} exceeds the "
                                  f"bound {lim:.6g}", time_s=t, phase=rt.phase.name,
                                  quantity=label)


def simulate(system, x0: Sequence[float], t_final_s: float, *, t0_s: float = 0.0,
             dt_s: float = 0.1, controller: Callable | None = None,
             phases: Sequence[Phase] | None = None, events: Sequence[Event] = (),
             outputs: Callable | None = None, input_names: Sequence[str] | None = None,
             bounds=None, event_tol_s: float = 1e-7, meta: dict | None = None
             ) -> Trajectory:
    """Integrate a system with fixed-step RK4 from ``t0_s`` to ``t_final_s``.

    Parameters
    ----------
    system : object or callable
        Dynamics (module docstring); e.g. a ``RigidBody6DOF``.
    x0 : sequence of float
        Initial state.
    t_final_s : float
        Final time, s (unless a terminal event or the last phase's switch comes first).
    t0_s : float
        Initial time, s.
    dt_s : float
        Step, s (default 0.1 s = 10 Hz).
    controller : callable, optional
        ``controller(t, x) -> u`` evaluated at each step start; ``u`` is held over the
        step.  ``None`` gives ``u = None``.
    phases : sequence of Phase, optional
        Phases flown in order; default one phase named ``"flight"``.
    events : sequence of Event
        Events active in every phase.
    outputs : callable, optional
        ``outputs(time_s, X, U) -> dict[str, ndarray]`` evaluated once at the end on the
        whole history (``X`` rows are states, ``U`` the held inputs or ``None``); its
        columns are added to the trajectory.
    input_names : sequence of str, optional
        Names of the input columns when ``u`` is a sequence of floats (default
        ``u_0, u_1, ...``); inputs that are not float sequences are not stored.
    bounds : sequence of (label, indices, max_norm), optional
        Divergence bounds replacing the system's ``norm_bounds``.
    event_tol_s : float
        Time tolerance of event location, s.
    meta : dict, optional
        Extra metadata copied into ``Trajectory.meta``.

    Returns
    -------
    Trajectory
        Columns: the states (``system.state_names`` or ``x_0 ...``), the inputs, the
        ``outputs`` columns and ``phase_code`` (index into ``phases``).  Row ``i`` of an
        input column is the input held from ``time_s[i]`` on.

    Raises
    ------
    SimulationError
        Non-finite state, divergence beyond a bound, or a failure inside the dynamics.
    ConfigError
        Invalid arguments.
    """
    t0 = float(t0_s)
    tf = float(t_final_s)
    dt = float(dt_s)
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ConfigError("time step must be a positive finite number of seconds",
                          key="dt_s", value=dt_s)
    if not (tf > t0):
        raise ConfigError(f"final time must be after the initial time {t0} s",
                          key="t_final_s", value=t_final_s)
    phases = list(phases) if phases else [Phase("flight")]
    x = [float(v) for v in x0]
    nx = len(x)
    names = tuple(getattr(system, "state_names", ())) or tuple(f"x_{j}" for j in range(nx))
    if len(names) != nx:
        raise ConfigError(f"initial state has {nx} components, the system {len(names)}",
                          key="x0", value=nx)
    tol = float(event_tol_s)

    # preallocated output
    cap = _initial_capacity(t0, tf, dt, len(phases))
    T = np.empty(cap)
    X = np.empty((cap, nx))
    P = np.empty(cap, dtype=np.int16)
    U = None
    nu = 0
    n = 0

    def grow():
        nonlocal T, X, P, U, cap
        cap *= 2
        T = np.resize(T, cap)
        X = np.resize(X, (cap, nx))
        P = np.resize(P, cap)
        if U is not None:
            U = np.resize(U, (cap, nu))

    def store(t_row, x_row, phase_index, repeat_input=False):
        """Append one output row (growing the buffers); optionally repeat the last input."""
        nonlocal n
        if n >= cap:
            grow()
        T[n] = t_row
        X[n] = x_row
        P[n] = phase_index
        n += 1
        if repeat_input and U is not None:
            U[n - 1] = U[n - 2]

    event_times: dict[str, float] = {}
    event_log: list[tuple[str, float]] = []
    phase_spans: list[tuple[str, float, float]] = []
    termination = "t_final"

    ip = 0
    rt = _PhaseRuntime(phases[0], system, controller, tuple(events), bounds)
    t = t0
    _check(x, t, rt, names)
    gvals = [g(t, x) for g in rt.g]
    phase_start = t
    T[0] = t
    X[0] = x
    P[0] = 0
    n = 1
    k = 0          # index of the last grid point passed
    f, ctrl, qi = rt.f, rt.ctrl, rt.qi
    u = None
    t_end_eps = 1e-9 * max(1.0, abs(tf))

    while True:
        t_next = t0 + (k + 1) * dt
        if t_next > tf - t_end_eps:
            t_next = tf
        h = t_next - t
        if h <= 1e-9 * dt:
            # an event landed (numerically) on the grid point
            k += 1
            if t_next >= tf:
                break
            continue
        try:
            u = ctrl(t, x) if ctrl is not None else None
            if nu > 0:
                try:
                    U[n - 1] = u
                except (TypeError, ValueError):   # None or a different shape here
                    U[n - 1] = np.nan
            elif nu == 0 and u is not None:   # first input: can it be stored?
                try:
                    uv = [float(v) for v in u]
                except (TypeError, ValueError):
                    uv = []
                nu = len(uv) if uv else -1
                if nu > 0:
                    U = np.full((cap, nu), np.nan)
                    U[n - 1] = uv
            x_new = rk4_step(f, t, x, u, h)
        except (ConfigError, SimulationError):
            raise
        except (ArithmeticError, ValueError) as exc:   # math domain, overflow, 1/0
            raise SimulationError(f"dynamics or controller failed: {exc}", time_s=t,
                                  phase=rt.phase.name, quantity="derivatives") from exc
        if qi is not None:
            _renormalise(x_new, qi)
        _check(x_new, t_next, rt, names)

        # ---- events
        fired = None
        g_new = []
        for j, g in enumerate(rt.g):
            gj = g(t_next, x_new)
            g_new.append(gj)
            if _crossed(gvals[j], gj, rt.events[j].direction):
                if fired is None:
                    fired = []
                fired.append(j)

        stopping = []
        if fired is not None:
            located = []
            for j in fired:
                ev = rt.events[j]
                tau, xe = _locate(f, t, x, u, h, ev.g, ev.direction, gvals[j], g_new[j], tol,
                                  qi)
                located.append((tau, j, xe))
            stopping = [item for item in located if rt.kinds[item[1]] != 0]
            if not stopping:  # only recording events: log them and take the whole step
                for tau, j, _ in sorted(located):
                    name = rt.events[j].name
                    event_log.append((name, t + tau))
                    event_times.setdefault(name, t + tau)
        if not stopping:
            t, x, gvals = t_next, x_new, g_new
            store(t, x, ip)
            k += 1
            if t >= tf:
                break
            continue

        tau_s, j_s, x_s = min(stopping, key=lambda item: (item[0], -rt.kinds[item[1]]))
        t_ev = t + tau_s
        for tau, j, _ in sorted(located):
            if tau <= tau_s + tol:
                name = rt.events[j].name
                event_log.append((name, t + tau))
                event_times.setdefault(name, t + tau)
        t, x = t_ev, x_s
        store(t, x, ip, repeat_input=True)
        kind = rt.kinds[j_s]
        if kind == 2 or ip == len(phases) - 1:
            termination = rt.events[j_s].name
            break
        # phase switch
        phase_spans.append((rt.phase.name, phase_start, t))
        if rt.phase.on_exit is not None:
            x_reset = rt.phase.on_exit(t, list(x))
            if x_reset is not None:
                x = [float(v) for v in x_reset]
                if len(x) != nx:
                    raise SimulationError(f"on_exit returned {len(x)} states, expected {nx}",
                                          time_s=t, phase=rt.phase.name, quantity="state")
                store(t, x, ip + 1, repeat_input=True)
        ip += 1
        rt = _PhaseRuntime(phases[ip], system, controller, tuple(events), bounds)
        f, ctrl, qi = rt.f, rt.ctrl, rt.qi
        _check(x, t, rt, names)
        gvals = [g(t, x) for g in rt.g]
        phase_start = t
        if t >= tf - t_end_eps:
            break

    phase_spans.append((rt.phase.name, phase_start, t))
    T = T[:n].copy()
    X = X[:n].copy()
    P = P[:n].copy()
    columns = {name: X[:, j] for j, name in enumerate(names)}
    if U is not None:
        U = U[:n].copy()
        if n > 1:
            U[n - 1] = U[n - 2]
        unames = list(input_names) if input_names is not None else [f"u_{j}"
                                                                      for j in range(nu)]
        if len(unames) != nu:
            raise ConfigError(f"input_names has {len(unames)} names, the input {nu} values",
                              key="input_names", value=len(unames))
        for j, name in enumerate(unames):
            columns[name] = U[:, j]
    columns["phase_code"] = P
    if outputs is not None:
        extra = outputs(T, X, U)
        for name, col in extra.items():
            col = np.asarray(col)
            if col.shape[:1] != (n,):
                raise ConfigError(f"output column must have {n} rows", key=name,
                                  value=col.shape)
            columns[name] = col
    info = {"integrator": "RK4", "dt_s": dt, "t0_s": t0, "t_final_s": tf,
            "termination": termination, "event_log": event_log,
            "state_names": list(names), "phase_names": [p.name for p in phases]}
    if meta:
        info.update(meta)
    return Trajectory(time_s=T, columns=columns, events=event_times, phases=phase_spans,
                      meta=info)
