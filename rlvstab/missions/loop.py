"""The one mission flight loop: phases, guidance updates, held inputs, events, touchdown.

:func:`fly_mission` flies a mission with two strategies it is given:

- a **guidance** (:class:`rlvstab.missions.guidance.MissionGuidance` or anything with its
  ``command(t, state_e, mass_kg, g_res, wind_e, coefficients)`` and the ``phase`` /
  ``frozen`` attributes): called at the guidance rate (10 Hz by default, as the paper)
  with the state estimate, it returns the thrust magnitude, the thrust direction and the
  phase;
- an **attitude mode**: how the attitude follows that command and which plant is
  integrated.  :class:`rlvstab.missions.attitude.PerfectAttitude` (Sec. V.A: attitude =
  command, moments cancelled; the translational equations, tested equal to the 6-DOF
  with moments cancelled) or :class:`rlvstab.missions.closed_loop_attitude.
  ClosedLoopAttitude` (Sec. V.B: the 6-DOF of :class:`rlvstab.dynamics.rigid_body.
  RigidBody6DOF` with PD control, allocation and actuators).

The loop owns everything the modes share: the zero-order hold of every input over a step
(thrust, attitude command, wind, gravity residual), the guidance rate, the wind update
(Eq. 6), the propellant depletion, steps that end exactly at MECO, separation and the
guidance updates (and, if the mode asks for it, finer steps in a window before ``t_f``),
the non-finite check, and the ground contact located inside a step by cubic Hermite
interpolation of the pad-frame height (after the recovery started: contact at the
mission's gear stroke) or of the altitude (impact).

An attitude mode provides ``state_names``, ``step_s``, ``refine_terminal_step``,
``ecef(t, x) -> (x, y, z, vx, vy, vz, m_prop)``, ``mass_kg(x, stage_only)``,
``control(t, x, x_e, command, wind_e, g_res, stage_only, coefficients) -> (u, thrust_n,
theta_rad, psi_rad, row)``, ``step(t, x, dt, u) -> x``, ``interpolate(x0, x1, frac,
x_e) -> x`` and ``finish(record, states, rows) -> columns or None``.
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.dynamics.translational import altitude_fast
from rlvstab.errors import SimulationError
from rlvstab.missions.setup import LAUNCH, PHASES, RECOVERY, FlightRecord, update_wind

__all__ = ["fly_mission", "hermite_root", "hermite_state"]


def hermite_root(z0, dz0, z1, dz1, h):
    """Fraction in [0, 1] where a cubic Hermite through (z0, dz0), (z1, dz1) crosses 0."""
    lo, hi = 0.0, 1.0

    def f(s):
        s2, s3 = s * s, s * s * s
        return ((2 * s3 - 3 * s2 + 1) * z0 + (s3 - 2 * s2 + s) * h * dz0
                + (-2 * s3 + 3 * s2) * z1 + (s3 - s2) * h * dz1)

    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if (f(mid) > 0.0) == (z0 > 0.0):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def hermite_state(s0, d0, s1, d1, h, frac):
    """Cubic Hermite interpolation of positions, linear of the rest, at a step fraction."""
    s2, s3 = frac * frac, frac * frac * frac
    h00, h10 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + frac
    h01, h11 = -2 * s3 + 3 * s2, s3 - s2
    pos = [h00 * s0[i] + h10 * h * d0[i] + h01 * s1[i] + h11 * h * d1[i] for i in range(3)]
    # velocity: derivative of the position cubic (acceleration info folded in)
    dh00, dh10 = (6 * s2 - 6 * frac) / h, 3 * s2 - 4 * frac + 1
    dh01, dh11 = (-6 * s2 + 6 * frac) / h, 3 * s2 - 2 * frac
    vel = [dh00 * s0[i] + dh10 * d0[i] + dh01 * s1[i] + dh11 * d1[i] for i in range(3)]
    mp = s0[6] + frac * (s1[6] - s0[6])
    return tuple(pos + vel + [mp])


def _contact(seq, se, se1, setup, contact_m):
    """``(z0, z1, dz0, dz1, name)``: the height above contact and its rate at both ends."""
    env = setup.env
    up, rp = setup.C_r_e[2], setup.r_pad_e
    if seq.phase == RECOVERY or seq.frozen is not None:
        # contact when the pad-frame height reaches the gear stroke (a stage that comes
        # to rest a few centimetres above the deck has landed)
        z0 = (up[0] * (se[0] - rp[0]) + up[1] * (se[1] - rp[1])
              + up[2] * (se[2] - rp[2])) - contact_m
        z1 = (up[0] * (se1[0] - rp[0]) + up[1] * (se1[1] - rp[1])
              + up[2] * (se1[2] - rp[2])) - contact_m
        if not z0 > 0.0 >= z1:
            return z0, z1, 0.0, 0.0, "touchdown"
        dz0 = sum(u * v for u, v in zip(up, se[3:6]))
        dz1 = sum(u * v for u, v in zip(up, se1[3:6]))
        return z0, z1, dz0, dz1, "touchdown"
    z0 = altitude_fast(se[0], se[1], se[2], env.a_m, env.b_m)
    z1 = altitude_fast(se1[0], se1[1], se1[2], env.a_m, env.b_m)
    if not z0 > 0.0 >= z1:
        return z0, z1, 0.0, 0.0, "impact"
    # altitude rate ~ radial velocity (local vertical at the point)
    dz0 = sum(a * b for a, b in zip(se[:3], se[3:6])) / math.sqrt(sum(a * a for a in se[:3]))
    dz1 = sum(a * b for a, b in zip(se1[:3], se1[3:6])) / math.sqrt(
        sum(a * a for a in se1[:3]))
    return z0, z1, dz0, dz1, "impact"


def fly_mission(setup, guidance, attitude, x0, t0: float, *, stop_at_impact: bool = True,
                t_stop: float | None = None, terminal_hold_s: float = 0.0):
    """Fly from ``(t0, x0)`` until touchdown, ground impact or time-out.

    Parameters
    ----------
    setup : FlightSetup
        Models, frames and mission.
    guidance : MissionGuidance
        Guidance strategy (module docstring).
    attitude : object
        Attitude mode (module docstring).
    x0 : sequence of float
        Initial state of the attitude mode's plant.
    t0 : float
        Start time, s (0 at lift-off).
    stop_at_impact : bool
        Stop when the ground is reached.
    t_stop : float, optional
        Stop at this time (a step ends exactly on it); default ``t_f`` + overrun.
    terminal_hold_s : float
        Hold the guidance command (no update) over the last ``terminal_hold_s`` before
        ``t_f`` once the recovery started (0: the mission's own cut-off only).

    Returns
    -------
    (FlightRecord, dict or None)
        The record (ECEF states) and the attitude mode's extra columns.
    """
    m = setup.mission
    rec = m.recovery
    dt_nom = attitude.step_s
    refine = attitude.refine_terminal_step
    t_guid_period = 1.0 / rec.guidance_rate_hz
    t_end = rec.t_final_s + m.overrun_s if t_stop is None else t_stop
    contact_m = m.landing_contact_m
    meco, sep = m.meco_s, m.separation_s

    x = x0
    t = float(t0)
    se = attitude.ecef(t, x)
    rows_t, rows_e, rows_x, rows_u, rows_c = [t], [se], [x], [], []
    events = {}
    g_res = (0.0, 0.0, 0.0)
    t_next_grav = t
    t_next_guid = t
    thrust, theta, psi, phase = 0.0, math.pi / 2, 0.0, LAUNCH
    wind_e = (0.0, 0.0, 0.0)
    wne = (0.0, 0.0)
    outcome = "timeout"
    depleted = False
    prev_phase = None
    # a law that owns its touchdown time (convex) may move the time-out by up to one
    # more overrun: t_end follows its t_f + overrun, at most t_final_s + 2 overrun
    t_end_max = t_end + (m.overrun_s if t_stop is None else 0.0)
    n_max = int((t_end_max - t0) / min(dt_nom, rec.terminal_step_s)) + 100
    for _ in range(n_max):
        if t >= t_end - 1e-9:
            break
        stage_only = t >= sep - 1e-9
        if stage_only and "separation" not in events:
            events["separation"] = sep
        coeffs = setup.stage_coefficients if stage_only else setup.full_coefficients
        if setup.gravity_residual is not None and t >= t_next_grav - 1e-9:
            g_res = setup.gravity_residual(se[0], se[1], se[2])
            t_next_grav = t + setup.gravity_update_s
        if t >= t_next_guid - 1e-9:
            hold = (terminal_hold_s > 0.0 and guidance.phase == RECOVERY
                    and rec.t_final_s - t <= terminal_hold_s + 1e-9)
            if not hold:
                thrust, theta, psi, phase = guidance.command(
                    t, se, attitude.mass_kg(x, stage_only), g_res, wind_e, coeffs)
                if phase != prev_phase:
                    events.setdefault(PHASES[phase] + "_start", t)
                    prev_phase = phase
                if getattr(guidance, "stop_reason", None) is not None:
                    outcome = guidance.stop_reason    # e.g. "guidance infeasible"
                    break
                t_law = getattr(guidance, "law_t_final_s", None)
                if t_law is not None and t_stop is None:
                    t_end = min(max(t_end, t_law + m.overrun_s), t_end_max)
                wne, wind_e = update_wind(setup, t, se, wind_e)
            t_next_guid += t_guid_period
        if se[6] <= 0.0 and thrust > 0.0:
            thrust = 0.0
            if not depleted:
                depleted = True
                events["propellant_depleted"] = t
        u, thrust_app, th_rec, ps_rec, row_c = attitude.control(
            t, x, se, (thrust, theta, psi, phase), wind_e, g_res, stage_only, coeffs)
        # step: finer near t_f, never across a guidance update or MECO/separation
        dt = dt_nom
        if refine and guidance.phase == RECOVERY and \
                rec.t_final_s - t <= rec.terminal_window_s + 1e-9:
            dt = rec.terminal_step_s
        dt = min(dt, max(t_next_guid - t, 1e-6), t_end - t)
        for tb in (meco, sep):
            if t < tb - 1e-9 < t + dt:
                dt = tb - t
        x1 = attitude.step(t, x, dt, u)
        t1 = t + dt
        if not math.isfinite(sum(x1)):      # a NaN or an infinity somewhere
            bad = attitude.state_names[[math.isfinite(v) for v in x1].index(False)]
            raise SimulationError("non-finite state", time_s=t1, phase=PHASES[phase],
                                  quantity=bad)
        se1 = attitude.ecef(t1, x1)
        rows_u.append((thrust_app, th_rec, ps_rec, phase, 1 if stage_only else 0, wne[0],
                       wne[1]))
        if row_c is not None:
            rows_c.append(row_c)
        z0, z1, dz0, dz1, name = _contact(guidance, se, se1, setup, contact_m)
        if stop_at_impact and t > meco and z0 > 0.0 >= z1:
            frac = hermite_root(z0, dz0, z1, dz1, dt)
            se_c = hermite_state(se, se[3:6], se1, se1[3:6], dt, frac)
            t = t + frac * dt
            rows_t.append(t)
            rows_e.append(se_c)
            rows_x.append(attitude.interpolate(x, x1, frac, se_c))
            events[name] = t
            outcome = name
            break
        t, x, se = t1, x1, se1
        rows_t.append(t)
        rows_e.append(se)
        rows_x.append(x)
    rows_u.append(rows_u[-1] if rows_u else (0.0, theta, psi, phase, 0, 0.0, 0.0))
    if rows_c:
        rows_c.append(rows_c[-1])
    u = np.array(rows_u, dtype=float)
    record = FlightRecord(t=np.array(rows_t), state=np.array(rows_e), thrust_n=u[:, 0],
                          theta_rad=u[:, 1], psi_rad=u[:, 2], phase=u[:, 3].astype(int),
                          stage_only=u[:, 4].astype(int), wind_ne=u[:, 5:7], events=events,
                          outcome=outcome, depleted=depleted)
    return record, attitude.finish(record, rows_x, rows_c)
