"""Convex descent guidance in the loop: plan, re-plan, and follow the plan continuously.

Planning (seldom, expensive) and following (every guidance step, cheap, continuous) are
separate: :class:`ConvexDescentGuidance` re-plans from the current state and true mass
towards the touchdown time of the last plan (warm-started from that plan shifted in time,
so a re-plan needs 1-3 iterations), at a cadence that tightens towards touchdown (every
``replan_fraction`` of the time to go, between ``replan_min_period_s`` and
``replan_period_s``), and between re-plans commands the plan's thrust (its direction
turned along the great circle between nodes, its magnitude interpolated) plus a PD
correction towards the plan's state, inverted through the aerodynamic response of the
body axis (:meth:`ConvexDescentGuidance._target`) and kept within the cone about the air
velocity ``-v_air`` (base first).

The commands are flyable (what an attitude loop can follow): the direction turns at most
``DescentSpec.turn_rate_max_radps`` and the thrust changes at most
``DescentSpec.thrust_rate_max_nps`` from one guidance update to the next (the same bounds
the plans obey between their nodes), the first command starts along the body axis at
ignition, and a re-plan's first node starts at the command in force (so a re-plan causes
no step; the command still moves from the old plan's reference to the new one's over
``blend_s``).  A failed or inaccurate re-plan keeps the last plan and is counted.

Interface of a recovery guidance law (the mission loop's strategy): ``command(t_s, r_m,
v_mps, m_kg, g_mps2, wind_mps)`` in the recovery-pad frame returns the commanded thrust
acceleration vector (m/s^2) and the thrust magnitude (N).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass, field

import numpy as np

from rlvstab.config.follower import follower_defaults
from rlvstab.guidance.convex.aero import _tangent_pair, response_pair
from rlvstab.guidance.convex.scvx import DescentPlan, plan_descent, resample_plan

__all__ = ["FollowerSettings", "ConvexDescentGuidance", "shift_plan", "replan", "rotate_towards",
           "damped_solve", "air_relative_command", "cap_tilt"]


#: The follower's default settings: ``rlvstab/data/guidance/follower.toml`` (the numbers live
#: there; :func:`rlvstab.config.follower.follower_defaults` validates them)
_D = follower_defaults()


@dataclass(frozen=True)
class FollowerSettings:
    """Re-planning and tracking settings.

    Defaults: ``rlvstab/data/guidance/follower.toml`` (every flight under perfect attitude,
    and the closed loop's, whose terminal settings the missions set in ``[recovery.convex]``).

    Attributes
    ----------
    replan_period_s : float
        Longest time between re-plans, s; closer to touchdown the period is
        ``replan_fraction`` of the time to go, down to ``replan_min_period_s``.
    replan_fraction, replan_min_period_s : float
        See above.
    replan_min_t_go_s : float
        No re-plan closer to ``t_f`` than this, s (the last plan is followed).
    blend_s : float
        Time over which the command moves from the old plan's to the new one's, s.
    k_pos_per_s2, k_vel_per_s : float
        PD gains of the correction towards the plan's state, 1/s^2 and 1/s (a critically
        damped pair at 0.25 rad/s).  Measured in the closed loop: at 1/s and 0.25/s^2 the
        command cycled at the 10 deg/s turn bound against the attitude loop's lag (median
        rate 10 deg/s, elevation swings 10-25 deg, 4-6 s periods) and, with the schedule
        iterated on that flight, the DRL touched down at 11.5 m/s; at 0.5/s and 0.0625/s^2
        both missions land (DRL v_z 1.1, r_xy 0.11 m, tilt 1.7 deg; RTLS 1.27 / 0.19 m,
        tilt 1.0 deg).  Near touchdown they rise to the zero-effort gains
        (``terminal_gain_floor_s``).
    cone_margin_rad : float
        The follower keeps the command this far inside the plan's cone about ``-v_air``:
        the direction is held over a guidance period while gusts turn the air velocity
        (the wind it sees is the one held at the last update).
    inversion_damping : float
        Damping of the inversion of the aerodynamic response (:func:`damped_solve`), in
        units of the gain ``I + J`` (dimensionless): singular values below it are
        inverted with a gain of at most ``1 / (2 inversion_damping)``.
    inversion_prior_plan : bool
        The damping pulls each Gauss-Newton step towards the turn onto the plan's direction
        (:func:`_prior_lstsq`) instead of towards no step.  Repeated at each guidance
        update, the undamped-towards-zero steps integrate: where the lift's lateral response
        cancels the thrust's (``1 + K ~ 0``, base first at Q 7-11 kPa while the thrust
        rises through ``Q S C_L_alpha``, 105-126 kN on the closed-loop DRL at 374-384 s)
        the residual cannot be reduced and the command walked at its turn-rate bound (pitch
        command 57 -> 80 -> 57 deg within 8 s); pulled towards the plan it relaxes to the
        plan's direction there, and elsewhere the converged command is the one without it
        but for a pull of ``damping^2 / s^2`` towards the plan.  Measured in the closed
        loop (severe seeds 1-20 and no wind, one gain schedule per mission): DRL 21 and
        RTLS 21 of 21 land by issue 13's criteria (20 and 20 without), recovery propellant
        DRL 3.13 % against 3.68 %, RTLS 7.80 % against 8.54 %, the RTLS actuators at their
        limits at most 0.71 % of a recovery (2.41 %) (``docs/convex-guidance.md``,
        "Inversion towards the plan").
    start_hold_s : float
        A re-plan's first node starts at the command in force within the rate bounds
        over this time (direction within ``turn_rate_max_radps * start_hold_s``, thrust
        within ``thrust_rate_max_nps * start_hold_s``), s: one guidance period.
    max_iter : int
        Most SCvx iterations of a re-plan (warm-started from the shifted last plan, a
        re-plan converges in 1-3).
    accept_defect_mps : float
        A re-plan that has not met the SCvx convergence test is still taken when it
        obeys the nonlinear drag to this velocity defect per node, m/s.
    fallback_defect_mps : float
        When no time to go gives a plan within ``accept_defect_mps``, the one of least
        defect is taken if below this, m/s (:func:`replan`).
    t_go_factors : tuple of float
        Times to go tried, as factors of the current one, until a re-plan is found (the
        touchdown time is free: with more drag than planned the stage arrives later,
        and base-first thrust cannot make it earlier).
    retry_max_iter, retry_factors : int
        When no time to go gives a plan in ``max_iter`` iterations, the first
        ``retry_factors`` of them are tried again with up to ``retry_max_iter``
        iterations (a state far from the last plan, e.g. after the attitude loop's lag at
        high dynamic pressure, needs more than a warm re-plan; ``retry_max_iter <=
        max_iter``: no retry).  Measured on the closed-loop DRL: without it the re-plan
        at 18 km failed (virtual control 9 m/s after 4 iterations) and every later one
        failed from the ever staler warm start (0 of 13 re-plans, touchdown at 64 m/s,
        1.8 km off).
    air_relative : bool
        The plan's thrust acceleration is followed relative to the air velocity: turned
        by the rotation that takes the plan's velocity direction onto the actual air
        velocity's (:func:`air_relative_command`, above ``pointing_speed_mps``), so the
        angle of attack, hence the lift and drag, is the plan's where the flight path
        deviates from it.  Following the plan's inertial direction turns a flight-path
        error into an angle-of-attack error, whose lift (many times the engine floor's
        thrust base first at high Q) drives the path further off.
    air_relative_q_low_pa, air_relative_q_high_pa : float
        The air-relative turn is faded in linearly with the dynamic pressure of the actual
        air velocity, from none of it at ``air_relative_q_low_pa`` to all of it at
        ``air_relative_q_high_pa``, Pa (``air_relative_q_high_pa`` 0: the whole turn at
        every dynamic pressure).  The turn is for the lift: its lateral response to the
        body angle, ``Q S C_L_alpha`` (C_L_alpha ~1.5 /rad base first, S 7.07 m^2), is
        about 21 kN/rad at 2 kPa against the 100-170 kN of thrust that the turn tilts.
        Below that, in the last kilometre, a gust of 6-7 m/s across a 30 m/s descent
        turned the flow by about 13 deg and the command with it: about 2 m/s^2 of thrust
        pushed the stage downwind, off its plan (closed-loop DRL, severe seeds 15 and 18:
        5 m off the plan at 60 m height, touchdown 5.8-7.4 m off the pad).  Measured in
        the closed loop (severe seeds 1-20 and no wind, one gain schedule): with the fade
        0.5-2 kPa DRL 21 and RTLS 20 of 21 land by issue 13's criteria, against 17 and 16
        without (``docs/convex-guidance.md``, "Air-relative fade").
    terminal_gain_floor_s : float
        Near touchdown the PD gains rise to the zero-effort-miss / zero-effort-velocity
        gains ``6 / t_go^2`` and ``4 / t_go`` of the plan's time to go (the optimal
        feedback to a point target, as in Eq. 47), with ``t_go`` held at this floor, s,
        so they stay finite (the paper's ``1 / t_go^2`` terms blew up in the closed
        loop); 0: fixed gains.
    terminal_tilt_rad, terminal_tilt_height_m : float
        Below ``terminal_tilt_height_m`` above the pad the target direction is kept within
        ``terminal_tilt_rad`` of the pad vertical, the thrust raised so that its vertical
        component is unchanged (the plan's own limit is the spec's ``tilt_max_rad`` over
        its last nodes; the follower's horizontal corrections at a few m/s^2 of thrust
        acceleration tilted the closed-loop RTLS stage 30-50 deg in the last hundred
        metres).  25 deg: with 15 deg the perfect-attitude DRL missed in severe seeds 16
        and 18 (r_xy 2.4-6.0 m; both land with 25 deg, v_xy 0.17-0.37 m/s), and the
        closed-loop flights without wind never reach either cap.
    flare_tilt_rad, flare_height_m : float
        Below ``flare_height_m`` the cap closes linearly to ``flare_tilt_rad`` on the deck:
        the stage stands up for touchdown and the attitude loop, whose authority there is
        the TVC alone (Q < 0.3 kPa below 50 m), gets a near-vertical, slowly changing
        command.  Off here (0 m); the missions set it in ``[recovery.convex]`` for the
        closed loop (50 m, 3 deg; :class:`~rlvstab.missions.convex_law.ConvexLaw`).
        Measured on the closed-loop convex flights in severe gusts (seeds 1-10): DRL
        3 / 7 / 5 / 6 of 10 land by issue 13's criteria with no flare / 50 m / 20 m /
        100 m, RTLS 0 / 5 / 1 of 10 with none / 50 m / 20 m; under perfect attitude
        (``bench_convex_robustness.py``, DRL) a 50 m flare misses 3 of the first 7 flights
        and 20 m severe seed 4 of them (r_xy 1.6 m); 23 of 23 land without: there the plan's
        horizontal traverse ends in the last seconds (33 m off at 50 m height in seed 4)
        and the flare takes the tilt it needs.
    flare_turn_rate_radps : float
        Below ``flare_height_m`` the command's turn-rate bound closes linearly from the
        spec's ``turn_rate_max_radps`` to this on the deck, rad/s (``inf``: not): at
        touchdown the body rate is what the command turns at plus the attitude loop's
        transient, and the loop's TVC authority there is a few degrees.
    flare_turn_rate_height_m : float or None
        The height below which that turn-rate bound closes, m (``None``: ``flare_height_m``).
        Closed-loop DRL severe seed 14 with 50 m: a gust reversing from +8 to -6 m/s
        between 19 and 3 m height, the command turning at the bound (5.1 deg/s at 15 m,
        4.4 at 10 m) 1-2 s behind its target, the stage crossing the pad at 1.9 m/s and
        touching down 2.2 m beyond it; with 20 m it lands (0.24 m, 0.18 m/s), the bound on
        the deck unchanged (``docs/convex-guidance.md``, "The flare's turn rate").
    wind_feedforward_height_m : float
        Below this height the aerodynamic acceleration in the wanted acceleration is that of
        the plan's direction at the actual position and velocity *in still air* (what the
        plans assume) instead of in the actual air flow, so the command compensates the
        wind's aerodynamic force instead of letting it push the stage off the plan (full
        below half the height, ramped linearly in above it); m, 0: off.  Near the deck
        Q is a few hundred Pa at most and the gusts' cross-flow is most of the air
        velocity: in severe gusts the wind's force reached 0.3-0.7 m/s^2 in the last 20 m
        (closed-loop RTLS, 11-18 m/s of wind), about what the flare's tilt cap leaves
        (g tan 3 deg ~ 0.5 m/s^2), and the follower's feedback alone let it drift the
        stage 2-4 m from the pad.  Off here; the missions set it for the closed loop
        (``docs/convex-guidance.md``, "Gusts at the deck").
    """

    replan_period_s: float = _D["replan_period_s"]
    replan_fraction: float = _D["replan_fraction"]
    replan_min_period_s: float = _D["replan_min_period_s"]
    replan_min_t_go_s: float = _D["replan_min_t_go_s"]
    blend_s: float = _D["blend_s"]
    k_pos_per_s2: float = _D["k_pos_per_s2"]
    k_vel_per_s: float = _D["k_vel_per_s"]
    cone_margin_rad: float = _D["cone_margin_rad"]
    inversion_damping: float = _D["inversion_damping"]
    start_hold_s: float = _D["start_hold_s"]
    max_iter: int = _D["max_iter"]
    accept_defect_mps: float = _D["accept_defect_mps"]
    fallback_defect_mps: float = _D["fallback_defect_mps"]
    t_go_factors: tuple = _D["t_go_factors"]
    retry_max_iter: int = _D["retry_max_iter"]
    retry_factors: int = _D["retry_factors"]
    air_relative: bool = _D["air_relative"]
    terminal_gain_floor_s: float = _D["terminal_gain_floor_s"]
    terminal_tilt_rad: float = _D["terminal_tilt_rad"]
    terminal_tilt_height_m: float = _D["terminal_tilt_height_m"]
    flare_tilt_rad: float = _D["flare_tilt_rad"]
    flare_height_m: float = _D["flare_height_m"]
    flare_turn_rate_radps: float = _D["flare_turn_rate_radps"]
    flare_turn_rate_height_m: float | None = _D["flare_turn_rate_height_m"]
    wind_feedforward_height_m: float = _D["wind_feedforward_height_m"]
    air_relative_q_low_pa: float = _D["air_relative_q_low_pa"]
    air_relative_q_high_pa: float = _D["air_relative_q_high_pa"]
    inversion_prior_plan: bool = _D["inversion_prior_plan"]


def shift_plan(plan: DescentPlan, t_elapsed_s: float, fractions) -> dict:
    """The remainder of a plan after ``t_elapsed_s``, resampled on the node fractions of
    the next solve (an int: that many uniform nodes), a warm start."""
    if np.ndim(fractions) == 0:
        fractions = np.linspace(0.0, 1.0, int(fractions))
    t_end = plan.t_s[-1]
    return resample_plan(plan, t_elapsed_s + (t_end - t_elapsed_s) * np.asarray(fractions))


@dataclass
class _Active:
    plan: DescentPlan
    t0_s: float          # absolute time of the plan's first node
    nodes: tuple = field(default=None, repr=False, compare=False)
    arrays: tuple = field(default=None, repr=False, compare=False)

    def node_lists(self) -> tuple:
        """The plan's node times, ``u``, ``r``, ``v`` as lists of floats and the norms of
        ``u`` (built once a plan: the follower's per-step reference works on floats)."""
        if self.nodes is None:
            p = self.plan
            u = [tuple(row) for row in p.u_mps2.tolist()]
            self.nodes = (p.t_s.tolist(), u, [tuple(row) for row in p.r_m.tolist()],
                          [tuple(row) for row in p.v_mps.tolist()],
                          [_norm3(x) for x in u])
        return self.nodes

    def node_arrays(self) -> tuple:
        """:meth:`node_lists` as float arrays (the compiled command's argument)."""
        if self.arrays is None:
            ts, u, r, v, n = self.node_lists()
            self.arrays = tuple(np.array(x, dtype=float) for x in (ts, u, r, v, n))
        return self.arrays


# ---- 3-vectors as float tuples (the follower's per-step path) ------------------------
# Each helper evaluates in numpy's order for the same expression on shape-(3,) arrays
# (``a @ b`` and ``np.linalg.norm`` sum ``x0 y0 + x1 y1`` then ``+ x2 y2``), so the float
# path gives the numpy functions' results to the bit (tests/unit/test_convex_follower.py).
def _dot3(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _norm3(a) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def _cross3(a, b) -> tuple:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _rotate_towards3(a, b, max_angle_rad: float) -> tuple:
    """:func:`rotate_towards` on float tuples: ``(e, angle)``."""
    c = min(max(_dot3(a, b), -1.0), 1.0)
    ang = math.acos(c)
    if ang <= max_angle_rad:
        return b, ang
    perp = (b[0] - c * a[0], b[1] - c * a[1], b[2] - c * a[2])
    n = _norm3(perp)
    if n < 1e-12:  # reversed: any normal
        perp = _cross3(a, (1.0, 0.0, 0.0) if abs(a[0]) < 0.9 else (0.0, 1.0, 0.0))
        n = _norm3(perp)
    perp = (perp[0] / n, perp[1] / n, perp[2] / n)
    cm, sm = math.cos(max_angle_rad), math.sin(max_angle_rad)
    return (cm * a[0] + sm * perp[0], cm * a[1] + sm * perp[1],
            cm * a[2] + sm * perp[2]), max_angle_rad


def _air_relative3(u, a, b, speed_min_mps: float, weight: float) -> tuple:
    """:func:`air_relative_command` on float tuples (Rodrigues:
    ``R u = u cos + (k x u) sin + k (k . u) (1 - cos)``), the rotation's angle scaled by
    ``weight`` in [0, 1] (1: the whole rotation)."""
    na, nb = _norm3(a), _norm3(b)
    if na <= speed_min_mps or nb <= speed_min_mps or weight <= 0.0:
        return u
    a = (a[0] / na, a[1] / na, a[2] / na)
    b = (b[0] / nb, b[1] / nb, b[2] / nb)
    axis = _cross3(a, b)
    s = _norm3(axis)
    if s < 1e-12:
        return u
    k = (axis[0] / s, axis[1] / s, axis[2] / s)
    c = _dot3(a, b)
    if weight < 1.0:
        angle = weight * math.atan2(s, c)
        s, c = math.sin(angle), math.cos(angle)
    ku, omc = _dot3(k, u), 1.0 - c
    kxu = _cross3(k, u)
    return (u[0] * c + kxu[0] * s + k[0] * ku * omc, u[1] * c + kxu[1] * s + k[1] * ku * omc,
            u[2] * c + kxu[2] * s + k[2] * ku * omc)


def rotate_towards(e_from, e_to, max_angle_rad: float):
    """Unit vector turned from ``e_from`` towards ``e_to`` by at most ``max_angle_rad``.

    The rotation is about ``e_from x e_to`` (the great circle through both); an exactly
    reversed target turns about any axis normal to ``e_from``.  Returns ``(e, angle)``:
    the new direction and the angle turned (rad).
    """
    e, angle = _rotate_towards3(tuple(np.asarray(e_from, dtype=float).tolist()),
                                tuple(np.asarray(e_to, dtype=float).tolist()), max_angle_rad)
    return np.array(e), angle


def _into_cone3(e, axis, half_angle_rad: float) -> tuple:
    """Unit direction ``e`` turned into the cone of ``half_angle_rad`` about the unit
    ``axis`` (along the great circle through both; unchanged when inside), float tuples."""
    if _dot3(e, axis) >= math.cos(half_angle_rad):
        return e
    return _rotate_towards3(axis, e, half_angle_rad)[0]


def _flare_bound(bound, deck_bound, height_m: float, flare_height_m: float):
    """A bound of the follower's command that closes linearly from ``bound`` at
    ``flare_height_m`` to ``deck_bound`` on the deck (``bound`` above the flare, and with
    the flare off: ``flare_height_m`` 0)."""
    if flare_height_m <= 0.0 or height_m >= flare_height_m:
        return bound
    return deck_bound + (bound - deck_bound) * max(height_m, 0.0) / flare_height_m


def air_relative_command(u_plan, v_plan_mps, v_air_mps, speed_min_mps: float):
    """The plan's thrust acceleration turned with the flow: ``R u_plan``, ``R`` the
    smallest rotation taking the plan's velocity direction onto the air velocity's.

    Keeps the thrust's (and, base first, the body's) angle to the flow that the plan
    assumed; unchanged below ``speed_min_mps`` in either velocity.

    Parameters
    ----------
    u_plan : array_like, shape (3,)
        Planned thrust acceleration, m/s^2.
    v_plan_mps, v_air_mps : array_like, shape (3,)
        The plan's velocity (the plans assume no wind) and the actual air velocity, m/s.
    speed_min_mps : float
        Speed below which the direction of a velocity is not used, m/s.

    Returns
    -------
    numpy.ndarray, shape (3,)
    """
    vec = [tuple(np.asarray(x, dtype=float).tolist()) for x in (u_plan, v_plan_mps, v_air_mps)]
    return np.array(_air_relative3(*vec, speed_min_mps, 1.0))


def cap_tilt(e, thrust_n: float, tilt_max_rad: float):
    """Direction ``e`` turned towards the vertical ``+z`` to at most ``tilt_max_rad``
    from it and the thrust that keeps its vertical component (unchanged when within the
    cap or pointing down).

    Returns
    -------
    (numpy.ndarray, float)
        Unit direction and thrust, N.
    """
    e_new, thrust = _cap_tilt3(tuple(np.asarray(e, dtype=float).tolist()), thrust_n,
                               tilt_max_rad)
    return np.array(e_new), thrust


def _cap_tilt3(e, thrust_n: float, tilt_max_rad: float) -> tuple:
    """:func:`cap_tilt` on a float tuple: ``(e, thrust_n)``."""
    c = e[2]
    if c <= 0.0 or c >= math.cos(tilt_max_rad):
        return e, thrust_n
    e_new = _rotate_towards3((0.0, 0.0, 1.0), e, tilt_max_rad)[0]
    return e_new, thrust_n * c / e_new[2]


def damped_solve(gain, rhs, damping: float):
    """``x`` minimising ``|gain x - rhs|^2 + damping^2 |x|^2`` (damped least squares).

    ``(G^T G + damping^2 I)^-1 G^T rhs``: continuous in ``gain``; where ``gain`` is nearly
    singular (the aerodynamic response cancelling the thrust's, ``1 + K ~ 0``) the
    solution shrinks to zero instead of growing without bound (a singular value ``s`` is
    inverted as ``s / (s^2 + damping^2)``, at most ``1 / (2 damping)``).
    """
    return _damped_lstsq(np.asarray(gain, dtype=float), np.asarray(rhs, dtype=float),
                         damping)


def _damped_lstsq(gain, rhs, damping: float):
    """:func:`damped_solve` of float arrays: numpy's products and LAPACK solve, which the
    compiled command (:mod:`~rlvstab.guidance.convex.follower_kernel`) makes through numba
    (the same BLAS and LAPACK routines: the same floats, checked there on a probe)."""
    normal = gain.T @ gain + damping * damping * np.eye(gain.shape[1])
    return np.linalg.solve(normal, gain.T @ rhs)


# ---- the command on floats: one source for the Python and the compiled path ----------
def _prior_lstsq(gain, rhs, prior, damping: float):
    """``x`` minimising ``|gain x - rhs|^2 + damping^2 |x - prior|^2``: the damped least
    squares of :func:`damped_solve` pulled towards ``prior`` instead of towards zero,
    ``prior + damped_solve(gain, rhs - gain prior)``.  Along a singular direction of
    ``gain`` the step is ``prior``'s; where ``gain`` is well conditioned it is ``gain^-1
    rhs`` but for a pull of ``damping^2 / s^2`` (singular value ``s``) towards ``prior``."""
    return prior + _damped_lstsq(gain, rhs - gain @ prior, damping)


def _lerp3(a0, a1, f: float) -> tuple:
    return (a0[0] + f * (a1[0] - a0[0]), a0[1] + f * (a1[1] - a0[1]),
            a0[2] + f * (a1[2] - a0[2]))


def _blend3(a, b, w: float, wb: float) -> tuple:
    return (w * a[0] + wb * b[0], w * a[1] + wb * b[1], w * a[2] + wb * b[2])


def plan_reference(nodes, t0_s: float, t_s: float, g, has_g: bool, locate) -> tuple:
    """A plan's ``(u, r, v)`` at ``t_s`` (float 3-tuples).

    ``r, v`` interpolated linearly in time, the thrust acceleration's direction turned at
    a constant rate along the great circle between the nodes' (at most the plan's
    turn-rate bound) and its magnitude interpolated linearly (at most the thrust-rate
    bound).  Past the plan's end the reference descends on at the touchdown velocity with
    the thrust holding the weight (``-g``, the gravity of the last command; when
    ``has_g``).  ``nodes``: :meth:`_Active.node_lists` (or its arrays), its first node at
    the absolute time ``t0_s``; ``locate(ts, t)``: ``bisect_right`` (or numpy's
    ``searchsorted(side="right")``).
    """
    ts, us, rs, vs, ns = nodes
    t_end = ts[-1]
    late = t_s - t0_s - t_end
    if late > 0.0 and has_g:
        r1, v1 = rs[-1], vs[-1]
        return ((-g[0], -g[1], -g[2]),
                (r1[0] + late * v1[0], r1[1] + late * v1[1], r1[2] + late * v1[2]),
                (v1[0], v1[1], v1[2]))
    tau = min(max(t_s - t0_s, 0.0), t_end)
    j = min(max(locate(ts, tau) - 1, 0), len(ts) - 2)
    f = (tau - ts[j]) / (ts[j + 1] - ts[j])
    n0, n1 = ns[j], ns[j + 1]
    if n0 > 0.0 and n1 > 0.0:
        u0, u1 = us[j], us[j + 1]
        e0 = (u0[0] / n0, u0[1] / n0, u0[2] / n0)
        e1 = (u1[0] / n1, u1[1] / n1, u1[2] / n1)
        ang = math.acos(min(max(_dot3(e0, e1), -1.0), 1.0))
        mag = n0 + f * (n1 - n0)
        e = _rotate_towards3(e0, e1, f * ang)[0]
        u = (mag * e[0], mag * e[1], mag * e[2])
    else:
        u = _lerp3(us[j], us[j + 1], f)
    return u, _lerp3(rs[j], rs[j + 1], f), _lerp3(vs[j], vs[j + 1], f)


def blended_reference(t_s: float, g, has_g: bool, plans, blend_s: float, locate) -> tuple:
    """The active plan's reference (:func:`plan_reference`), blended from the previous
    one's over ``blend_s`` after the switch; ``plans = (active nodes, its t0, previous
    nodes, its t0, has_previous, t_switch_s, t_final_s)``."""
    act, t0, prev, t0_prev, has_prev, t_switch, _ = plans
    u, rp, vp = plan_reference(act, t0, t_s, g, has_g, locate)
    if has_prev and t_s < t_switch + blend_s:
        w = (t_s - t_switch) / blend_s
        u0, r0, v0 = plan_reference(prev, t0_prev, t_s, g, has_g, locate)
        wb = 1 - w
        u, rp, vp = _blend3(u, u0, w, wb), _blend3(rp, r0, w, wb), _blend3(vp, v0, w, wb)
    return u, rp, vp


def follow_target(t_s: float, r, v, wind, m_kg: float, g, has_g: bool, plans, cmd, prm,
                  density_sound, density_args, coefficients, coefficient_args,
                  has_coefficients: bool, locate) -> tuple:
    """Target ``(direction, thrust_n)`` of :meth:`ConvexDescentGuidance._target` on plain
    floats and model functions (float 3-tuples ``r, v, wind, g``; ``plans`` as for
    :func:`blended_reference`; ``cmd = (e_cmd, has_e, thrust_cmd, has_thrust, t_cmd)``,
    the command in force; ``prm``: :meth:`ConvexDescentGuidance.parameters`).  Each model
    is called as ``fn(inputs..., *args)``: the Python path passes the bound models with
    empty ``*_args``, the compiled command their compiled forms with the table arrays."""
    (blend_s, k_pos, k_vel, _, damping, air_relative, gain_floor_s, _, _, _, _, _, ff_height,
     speed_min, thrust_min, thrust_max, s_ref, _, _, _, q_low, q_high, prior_plan, _) = prm
    e_cmd, has_e, thrust_cmd, has_thrust, _ = cmd
    u, rp, vp = blended_reference(t_s, g, has_g, plans, blend_s, locate)
    r0, r1, r2 = r
    v0, v1, v2 = v
    w0, w1, w2 = wind
    va = (v0 - w0, v1 - w1, v2 - w2)
    if air_relative:
        weight = 1.0
        if q_high > 0.0:
            # the turn keeps the plan's angle to the flow where the lift matters; at low
            # dynamic pressure it only turns the thrust with the gusts (faded out)
            rho = density_sound(r2, *density_args)[0]
            q_pa = 0.5 * rho * _dot3(va, va)
            weight = min(max((q_pa - q_low) / (q_high - q_low), 0.0), 1.0)
        u = _air_relative3(u, vp, va, speed_min, weight)
    if gain_floor_s > 0.0:
        # zero-effort-miss / zero-effort-velocity gains of the time to go, held from
        # terminal_gain_floor_s on: the plan ends at a point
        tau = max(plans[6] - t_s, gain_floor_s)
        k_pos, k_vel = max(k_pos, 6.0 / (tau * tau)), max(k_vel, 4.0 / tau)
    nk = -k_pos
    corr = (nk * (r0 - rp[0]) - k_vel * (v0 - vp[0]), nk * (r1 - rp[1]) - k_vel * (v1 - vp[1]),
            nk * (r2 - rp[2]) - k_vel * (v2 - vp[2]))
    u_n = _norm3(u)
    e_p = (u[0] / u_n, u[1] / u_n, u[2] / u_n) if u_n > 0.0 else (0.0, 0.0, 1.0)
    e_c = e_cmd if has_e else e_p
    t_c = thrust_cmd if has_thrust else m_kg * u_n
    t_c = min(max(t_c, thrust_min), thrust_max)
    a_c = t_c / m_kg
    if has_coefficients:
        a_ec, a_ep, jac = response_pair(r2, va, m_kg, e_c, e_p, s_ref, density_sound,
                                        density_args, coefficients, coefficient_args, 1.0e-4)
    else:
        a_ec = a_ep = (0.0, 0.0, 0.0)
        jac = np.zeros((3, 3))
    if ff_height > 0.0 and r2 < ff_height and has_coefficients:
        # the plan assumed still air: the wind's aerodynamic force is a disturbance
        w_ff = min(1.0, 2.0 * (1.0 - r2 / ff_height))
        a_still = response_pair(r2, (v0, v1, v2), m_kg, e_p, e_p, s_ref, density_sound,
                                density_args, coefficients, coefficient_args, 1.0e-4)[1]
        a_ep = (a_ep[0] + w_ff * (a_still[0] - a_ep[0]), a_ep[1] + w_ff * (a_still[1] - a_ep[1]),
                a_ep[2] + w_ff * (a_still[2] - a_ep[2]))
    res = np.array((u[0] + a_ep[0] + corr[0] - (a_c * e_c[0] + a_ec[0]),
                    u[1] + a_ep[1] + corr[1] - (a_c * e_c[1] + a_ec[1]),
                    u[2] + a_ep[2] + corr[2] - (a_c * e_c[2] + a_ec[2])))
    gain = np.eye(3) + jac / a_c
    prior = np.zeros(3)
    if prior_plan:
        # the damping pulls the step towards the turn onto the plan's direction instead of
        # towards no step: where the response is singular the command relaxes to the plan
        prior = np.array((a_c * (e_p[0] - e_c[0]), a_c * (e_p[1] - e_c[1]),
                          a_c * (e_p[2] - e_c[2])))
        du = _prior_lstsq(gain, res, prior, damping)
    else:
        du = _damped_lstsq(gain, res, damping)
    d0, d1, d2 = float(du[0]), float(du[1]), float(du[2])
    along = _dot3((d0, d1, d2), e_c)
    t_new = t_c + m_kg * along
    if t_new < thrust_min or t_new > thrust_max:
        # the thrust saturates: turn only (the axial column dropped)
        t1, t2 = _tangent_pair(e_c)
        basis = np.array((t1[0], t2[0], t1[1], t2[1], t1[2], t2[2])).reshape(3, 2)
        if prior_plan:
            du = basis @ _prior_lstsq(gain @ basis, res, basis.T @ prior, damping)
        else:
            du = basis @ _damped_lstsq(gain @ basis, res, damping)
        d0, d1, d2 = float(du[0]), float(du[1]), float(du[2])
        along = 0.0
        t_new = t_c
    e_t = (e_c[0] + (d0 - along * e_c[0]) / a_c, e_c[1] + (d1 - along * e_c[1]) / a_c,
           e_c[2] + (d2 - along * e_c[2]) / a_c)
    n_t = _norm3(e_t)
    return (e_t[0] / n_t, e_t[1] / n_t, e_t[2] / n_t), t_new


def follow_command(t_s: float, r, v, wind, m_kg: float, g, plans, cmd, prm, density_sound,
                   density_args, coefficients, coefficient_args, has_coefficients: bool,
                   locate) -> tuple:
    """:meth:`ConvexDescentGuidance.command` after the re-plan check, on plain floats and
    model functions (arguments as for :func:`follow_target`).

    Returns
    -------
    tuple
        ``(e, thrust_n, turn_limited, thrust_limited, cone_exceeded)``: the commanded unit
        direction (float 3-tuple), the thrust and the counters' increments (0 or 1).
    """
    (_, _, _, cone_margin, _, _, _, tilt_rad, tilt_height, flare_tilt, flare_height,
     flare_rate, _, speed_min, thrust_min, thrust_max, _, half_angle, thrust_rate,
     turn_rate, _, _, _, rate_height) = prm
    e_cmd, has_e, thrust_cmd, has_thrust, t_cmd = cmd
    e_t, thrust_t = follow_target(t_s, r, v, wind, m_kg, g, True, plans, cmd, prm,
                                  density_sound, density_args, coefficients, coefficient_args,
                                  has_coefficients, locate)
    va = (v[0] - wind[0], v[1] - wind[1], v[2] - wind[2])
    sp = _norm3(va)
    axis = (-va[0] / sp, -va[1] / sp, -va[2] / sp) if sp > 0.0 else (0.0, 0.0, 1.0)
    cone = sp > speed_min
    if cone:  # the plan obeys the cone; its PD correction must too (base first)
        e_t = _into_cone3(e_t, axis, half_angle - cone_margin)
    height = r[2]
    if height < tilt_height:
        cap = _flare_bound(tilt_rad, flare_tilt, height, flare_height)
        e_t, thrust_t = _cap_tilt3(e_t, thrust_t, cap)
    dt = t_s - t_cmd if math.isfinite(t_cmd) else 0.0
    if not has_e:
        e_cmd = axis
    thrust_limited = 0
    if not has_thrust:                       # ignition
        thrust = thrust_t
    else:
        step = thrust_rate * max(dt, 0.0)
        thrust = min(max(thrust_t, thrust_cmd - step), thrust_cmd + step)
        thrust_limited = int(thrust != thrust_t)
    thrust = min(max(thrust, thrust_min), thrust_max)
    rate = turn_rate
    if flare_rate < rate:
        rate = _flare_bound(rate, flare_rate, height, rate_height)
    e, turned = _rotate_towards3(e_cmd, e_t, rate * max(dt, 0.0))
    turn_limited = int(turned < math.acos(min(max(_dot3(e_cmd, e_t), -1.0), 1.0)) - 1e-12)
    cone_exceeded = int(cone and _dot3(e, axis) < math.cos(half_angle))
    return e, thrust, turn_limited, thrust_limited, cone_exceeded


@dataclass
class ConvexDescentGuidance:
    """Recovery guidance following convex plans (see the module docstring).

    The command is continuous and rate-bounded: its direction turns at most
    ``spec.turn_rate_max_radps`` and its magnitude changes at most
    ``spec.thrust_rate_max_nps`` between guidance updates (the bounds the plans obey
    between their nodes, :class:`~rlvstab.guidance.convex.problem.DescentSpec`), except at
    the first command (ignition), whose thrust is the plan's and whose direction starts
    from ``initial_axis``.  The counters ``turn_limited`` and ``thrust_limited`` say how
    many commands the limits clipped, ``cone_exceeded`` how many were more than ``kappa``
    off the air velocity, ``commands`` how many were given.

    Parameters
    ----------
    socp : DescentSOCP
        The parametrised subproblem (built once).
    first_plan : DescentPlan
        Plan from the re-ignition state (e.g. the cached minimum-propellant plan).
    t_start_s : float
        Absolute time of the first plan's first node.
    atmosphere, cd_of_mach : callable
        Models of the planner (see :func:`~rlvstab.guidance.convex.scvx.linearise`).
    settings : FollowerSettings
    coefficients : callable, optional
        The stage's ``(alpha_eff, mach) -> (C_D, C_L, ...)``: the re-plans model the lift
        (:func:`~rlvstab.guidance.convex.scvx.plan_descent`); ``None``: drag only.
    initial_axis : array_like, optional
        Body axis (unit, pad frame) when the first command is given; default ``-v_air``
        then (base first: the flip-over ends base first at the re-ignition altitude).
    compile_command : callable, optional
        ``compile_command(guidance) -> kernel or None``, asked once, at the first command:
        the compiled form of :func:`follow_command` to use for this guidance, ``None``: the
        Python path (e.g.
        :func:`~rlvstab.guidance.convex.follower_kernel.compiled_command`, which the
        mission's convex law passes; default: the Python path).
    """

    socp: object
    first_plan: DescentPlan
    t_start_s: float
    atmosphere: object
    cd_of_mach: object
    settings: FollowerSettings = field(default_factory=FollowerSettings)
    coefficients: object = None
    initial_axis: object = None
    compile_command: object = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        self.active = _Active(self.first_plan, float(self.t_start_s))
        self.t_final_s = float(self.t_start_s + self.first_plan.t_s[-1])
        self.previous: _Active | None = None
        self.t_switch_s = -math.inf
        self.t_next_plan_s = self.t_start_s + self.settings.replan_period_s
        self.replans = 0
        self.failed_replans = 0
        self.log: list = []
        self.commands = 0
        self.turn_limited = 0
        self.thrust_limited = 0
        self.cone_exceeded = 0
        self._e_cmd = None if self.initial_axis is None \
            else np.asarray(self.initial_axis, dtype=float) / np.linalg.norm(self.initial_axis)
        self._thrust_cmd: float | None = None
        self._t_cmd = -math.inf
        self._g = None
        self._prm = self.parameters()
        self._kernel = None          # the compiled command, False: Python (first command)

    @property
    def iterations(self) -> list:
        """SCvx iterations of each re-plan attempt (one per time to go tried)."""
        return [it for it, _, _ in self.log]

    @property
    def command_in_force(self):
        """``(direction, thrust_n)`` of the last command (``None`` before the first)."""
        if self._e_cmd is None or self._thrust_cmd is None:
            return None
        return self._e_cmd.copy(), float(self._thrust_cmd)

    # ---- following --------------------------------------------------------------------
    def parameters(self) -> tuple:
        """The settings and spec values the command uses, as one tuple of floats (the
        argument ``prm`` of :func:`follow_target` and :func:`follow_command`)."""
        s, spec = self.settings, self.socp.spec
        rate_height = (s.flare_height_m if s.flare_turn_rate_height_m is None
                       else s.flare_turn_rate_height_m)
        return (float(s.blend_s), float(s.k_pos_per_s2), float(s.k_vel_per_s),
                float(s.cone_margin_rad), float(s.inversion_damping), bool(s.air_relative),
                float(s.terminal_gain_floor_s), float(s.terminal_tilt_rad),
                float(s.terminal_tilt_height_m), float(s.flare_tilt_rad),
                float(s.flare_height_m), float(s.flare_turn_rate_radps),
                float(s.wind_feedforward_height_m), float(spec.pointing_speed_mps),
                float(spec.thrust_min_n), float(spec.thrust_max_n), float(spec.s_ref_m2),
                float(spec.pointing_half_angle_rad), float(spec.thrust_rate_max_nps),
                float(spec.turn_rate_max_radps), float(s.air_relative_q_low_pa),
                float(s.air_relative_q_high_pa), bool(s.inversion_prior_plan),
                float(rate_height))

    def _plans(self) -> tuple:
        """``plans`` of :func:`follow_target` on the node lists (the Python path)."""
        prev = self.previous
        return (self.active.node_lists(), self.active.t0_s,
                None if prev is None else prev.node_lists(),
                0.0 if prev is None else prev.t0_s, prev is not None, self.t_switch_s,
                self.t_final_s)

    def _cmd(self) -> tuple:
        """``cmd`` of :func:`follow_target`: the command in force."""
        e = self._e_cmd
        return (None if e is None else tuple(e.tolist()), e is not None,
                None if self._thrust_cmd is None else float(self._thrust_cmd),
                self._thrust_cmd is not None, self._t_cmd)

    def _target(self, t_s, r, v, m_kg, wind):
        """Target ``(direction, thrust_n)``: the plan's acceleration plus a PD correction.

        The wanted thrust-plus-aerodynamic acceleration is the plan's thrust ``u_p`` and
        the aerodynamic acceleration of the plan's direction ``e_p`` at the actual state,
        plus the correction ``c = -k_p (r - r_plan) - k_v (v - v_plan)``.  With the body
        axis along the thrust the aerodynamic acceleration depends on the direction (base
        first at the engine floor its lateral response to a turn is ``1 + K`` times the
        thrust's, ``K`` down to -50 at high Q: the lift dominates, and ``1 + K`` passes
        through zero as the thrust rises), so the command ``(e, T)`` is found by a
        Gauss-Newton step of that equation from the command in force ``(e_c, T_c)``:
        ``(I + D / |u_c|) du = a_wanted - a(e_c, T_c)``, ``D = d a_aero / d e`` at the actual
        state and ``e_c`` (:func:`~rlvstab.guidance.convex.aero.direction_response`),
        solved by damped least squares (:func:`damped_solve`: bounded and continuous
        where the response is singular); with the thrust at a bound and ``du`` pushing
        beyond it, the step uses the direction alone.  ``du`` is split along ``e_c`` (a
        thrust change) and across it (a turn by ``du_perp / |u_c|``): the direction never
        comes from a short vector, the thrust's range clips the magnitude only.  Repeated
        at each guidance update from the (rate-limited) command, the steps converge on the
        nonlinear solution while the plan moves slowly.  :func:`follow_target` on this
        follower's state and models.
        """
        g = self._g
        e, thrust = follow_target(
            t_s, tuple(np.asarray(r, dtype=float).tolist()),
            tuple(np.asarray(v, dtype=float).tolist()),
            tuple(np.asarray(wind, dtype=float).tolist()), m_kg,
            (0.0, 0.0, 0.0) if g is None else tuple(g.tolist()), g is not None,
            self._plans(), self._cmd(), self._prm, self.atmosphere, (), self.coefficients,
            (), self.coefficients is not None, bisect_right)
        return np.array(e), thrust

    def command(self, t_s: float, r_m, v_mps, m_kg: float, g_mps2, wind_mps=(0.0, 0.0, 0.0)):
        """Thrust acceleration (pad frame, m/s^2) and thrust (N) at ``t_s``.

        Re-plans when due (from this state and mass, towards ``t_f``), then follows
        (:meth:`_target`).  ``wind_mps`` is the wind now (pad frame): the direction is
        kept within ``kappa - cone_margin_rad`` of the air velocity ``-(v - wind)`` (base
        first into the flow); the plans assume no wind (gusts have zero mean and
        decorrelate within seconds).  The direction then turns from the command in force
        by at most ``turn_rate_max_radps`` times the time since it, the thrust changes by
        at most ``thrust_rate_max_nps`` times it and stays within the engine's range.  The
        rate bounds hold always (what the attitude loop can follow); a rate-limited
        direction more than ``kappa`` off the air velocity (a gust turning the flow faster
        than the limit) is counted in ``cone_exceeded``, not turned onto the cone (that
        would step the command: with a 5 deg/s bound, in gusts, by up to 80 deg).

        After the re-plan check this is :func:`follow_command`, run compiled (the same
        floats) when ``compile_command`` gives a kernel for this guidance (the mission's
        law: once the process has given
        :data:`~rlvstab.guidance.convex.follower_kernel.COMPILE_AFTER_COMMANDS` Python
        commands, for the vehicle's own table and atmosphere); else in Python.
        """
        r = np.asarray(r_m, dtype=float)
        v = np.asarray(v_mps, dtype=float)
        self._g = np.asarray(g_mps2, dtype=float)
        t_go = self.t_final_s - t_s
        if t_s >= self.t_next_plan_s and t_go > self.settings.replan_min_t_go_s:
            self._replan(t_s, r, v, m_kg, g_mps2, t_go)
        wind = tuple(np.asarray(wind_mps, dtype=float).tolist())
        rt, vt, gt = tuple(r.tolist()), tuple(v.tolist()), tuple(self._g.tolist())
        if self._kernel is None:
            kernel = self.compile_command(self) if self.compile_command else None
            self._kernel = False if kernel is None else kernel
        if self._kernel is False:
            _PYTHON_COMMANDS["n"] += 1
            out = follow_command(t_s, rt, vt, wind, m_kg, gt, self._plans(), self._cmd(),
                                 self._prm, self.atmosphere, (), self.coefficients, (),
                                 self.coefficients is not None, bisect_right)
        else:
            out = self._kernel(self, t_s, rt, vt, wind, m_kg, gt)
        e, thrust, turn, limited, exceeded = out
        self.turn_limited += turn
        self.thrust_limited += limited
        self.cone_exceeded += exceeded
        self._e_cmd = np.array(e)
        self._thrust_cmd, self._t_cmd = thrust, float(t_s)
        self.commands += 1
        return self._e_cmd * (thrust / m_kg), thrust

    # ---- planning ---------------------------------------------------------------------
    def _start_constraint(self):
        """The re-plan's first node at the command in force: its direction within
        ``turn_rate_max_radps * start_hold_s``, its thrust within ``thrust_rate_max_nps *
        start_hold_s`` (inside the plan's range); ``None`` before the first command."""
        cmd = self.command_in_force
        if cmd is None:
            return None
        e, thrust = cmd
        spec, hold = self.socp.spec, self.settings.start_hold_s
        t_hi = spec.thrust_plan_fraction * spec.thrust_max_n
        tc = min(max(thrust, spec.thrust_min_n), t_hi)
        dt = spec.thrust_rate_max_nps * hold
        return {"direction": e, "angle_rad": min(spec.turn_rate_max_radps * hold, 0.5),
                "thrust_n": (max(tc - dt, spec.thrust_min_n), min(tc + dt, t_hi))}

    def _replan(self, t_s, r, v, m_kg, g_mps2, t_go):
        st = self.settings
        self.t_next_plan_s = t_s + min(st.replan_period_s,
                                       max(st.replan_min_period_s, st.replan_fraction * t_go))
        act = self.active
        ref = shift_plan(act.plan, t_s - act.t0_s, self.socp.grid)
        ref["r"][0], ref["v"][0], ref["m"][0] = r, v, m_kg
        plan = replan(self.socp, ref, r, v, m_kg, t_go, g_mps2, self.atmosphere,
                      self.cd_of_mach, self.coefficients, st, self.log,
                      start=self._start_constraint())
        if plan is None:
            self.failed_replans += 1
            return
        self.replans += 1
        self.previous = act
        self.active = _Active(plan, float(t_s))
        self.t_switch_s = float(t_s)
        self.t_final_s = float(t_s + plan.t_s[-1])


#: Commands this process has given on the Python path (the compiled command waits for
#: :data:`~rlvstab.guidance.convex.follower_kernel.COMPILE_AFTER_COMMANDS` of them)
_PYTHON_COMMANDS = {"n": 0}



def replan(socp, ref, r, v, m_kg, t_go, g_mps2, atmosphere, cd_of_mach, coefficients,
           settings: FollowerSettings, log: list | None = None, start=None):
    """A plan from ``(r, v, m_kg)`` warm-started from ``ref``, trying the times to go
    ``t_go * settings.t_go_factors`` in turn; ``None`` when none is accepted.

    A plan is taken at once when converged, or when it obeys the nonlinear aerodynamics
    to ``settings.accept_defect_mps``; when no time to go gives one, the plan of least
    defect is taken if that is below ``settings.fallback_defect_mps`` (at high dynamic
    pressure the lift's linearisation holds within a few degrees of the reference only,
    and a few iterations leave a defect of 1-3 m/s that the follower's feedback absorbs
    and the next re-plans remove); failing that, the first ``settings.retry_factors`` times
    to go are tried again with ``settings.retry_max_iter`` iterations.  ``log`` (a list)
    receives one ``(iterations, solver seconds, accepted)`` entry per time to go tried.
    ``start``: where the plan's first node's thrust starts
    (:func:`~rlvstab.guidance.convex.scvx.plan_descent`).
    """
    def attempt(factor, max_iter, accept_mps):
        plan = plan_descent(socp, r, v, m_kg, t_go * factor, g_mps2, atmosphere, cd_of_mach,
                            ref=ref, max_iter=max_iter, coefficients=coefficients,
                            start=start)
        ok = plan.converged or (len(plan.t_s) > 0 and plan.max_virtual_mps < accept_mps)
        if log is not None:
            log.append((plan.iterations, float(sum(plan.solve_times_s)), bool(ok)))
        return plan, ok

    best = None
    for factor in settings.t_go_factors:
        plan, ok = attempt(factor, settings.max_iter, settings.accept_defect_mps)
        if ok:
            return plan
        if len(plan.t_s) and (best is None or plan.max_virtual_mps < best.max_virtual_mps):
            best = plan
    if best is not None and best.max_virtual_mps < settings.fallback_defect_mps:
        return best
    retry = settings.t_go_factors[:settings.retry_factors] \
        if settings.retry_max_iter > settings.max_iter else ()
    for factor in retry:
        plan, ok = attempt(factor, settings.retry_max_iter, settings.fallback_defect_mps)
        if ok:
            return plan
    return None
