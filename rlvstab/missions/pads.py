"""Recovery pads the convex law reaches base first: a scan along the ground track (issue 12).

Base-first thrust can only shorten the range, so the pads a base-first descent reaches lie
short of the stage's un-propelled impact site.  :func:`reachable_pad_offset` takes the
re-ignition state of the ballistic flight (the recovery flight is the same up to the
re-ignition), moves the pad from the impact site back along the ground track (towards
where the stage comes from) by each distance of the mission's scan, and plans the convex
law's minimum-propellant descent to each with the planner's base-first drag scaled by
``1 - d``, ``1`` and ``1 + d`` (``d``: ``[pad] drag_dispersion``).  The pad is the
distance with the least nominal propellant that every factor reaches and whose
neighbours in the scan are reached too (:func:`~rlvstab.guidance.convex.footprint.
choose_pad_offset` with one step of margin): not at the edge of the reachable set.
A mission file may give the distance found by such a scan (``[pad] short_of_impact_m``,
:func:`along_track_offset`) instead of scanning at every plan.  The paper's CTV laws do not
hold the thrust base first and fly to the impact site itself (as the paper: "close to its
un-propelled impact site"): for them a ``reachable`` pad is the impact site.
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.dynamics.translational import altitude_fast
from rlvstab.environment.gravity import j2_acceleration_ecef
from rlvstab.errors import ConfigError

__all__ = ["reignition_state", "along_track_offset", "reachable_pad_offset"]


def reignition_state(setup, record):
    """The state at the first guidance update below the ignition altitude, descending.

    Parameters
    ----------
    setup : FlightSetup
        Frames of the pad the state is expressed in.
    record : FlightRecord
        A ballistic flight (no recovery burn).

    Returns
    -------
    dict or None
        ``t_s``, ``r_m``, ``v_mps`` (pad frame), ``g_mps2`` (the guidance's estimate,
        pad frame), ``mass_kg``; ``None`` when the flight never gets there.
    """
    m = setup.mission
    env = setup.env
    C = np.asarray(setup.C_r_e)
    up = C[2]
    period = 1.0 / m.recovery.guidance_rate_hz
    for t, s in zip(record.t, record.state):
        on_update = abs(t / period - round(t / period)) < 1e-6
        if t <= m.separation_s or not on_update or float(up @ s[3:6]) >= 0.0:
            continue
        if altitude_fast(s[0], s[1], s[2], env.a_m, env.b_m) > m.recovery.ignition_altitude_m:
            continue
        g = np.asarray(j2_acceleration_ecef(s[0], s[1], s[2]))
        if setup.gravity_residual is not None:
            g = g + np.asarray(setup.gravity_residual(s[0], s[1], s[2]))
        return {"t_s": float(t), "r_m": C @ (s[:3] - np.asarray(setup.r_pad_e)),
                "v_mps": C @ s[3:6], "g_mps2": C @ g, "mass_kg": float(setup.m_dry_kg + s[6])}
    return None


def _start_and_direction(setup, record):
    """The re-ignition state and the unit ground direction back along the track."""
    start = reignition_state(setup, record)
    if start is None:
        raise ConfigError("the ballistic stage never descends through the ignition altitude; "
                          "cannot place a reachable pad; allowed: mode = \"ballistic\" or "
                          "\"fixed\"", source=getattr(setup.mission, "source", None),
                          key="pad.mode", value="reachable")
    v_h = np.array([start["v_mps"][0], start["v_mps"][1], 0.0])
    return start, -v_h / (np.linalg.norm(v_h) or 1.0)


def along_track_offset(setup, record, short_m: float) -> dict:
    """The pad ``short_m`` back along the ground track from the impact site.

    Returns
    -------
    dict
        ``offset_downrange_m``, ``offset_crossrange_m`` (from the impact site, along and
        across the launch azimuth), ``short_m`` and ``reignition_s``.
    """
    start, back = _start_and_direction(setup, record)
    off = float(short_m) * back
    return {"offset_downrange_m": float(off[0]), "offset_crossrange_m": float(off[1]),
            "short_m": float(short_m), "reignition_s": start["t_s"]}


def reachable_pad_offset(setup, record, law, pad) -> dict:
    """Scan pad offsets back along the ground track and choose one with margin.

    Parameters
    ----------
    setup : FlightSetup
        Frames of the ballistic impact site (the pad before the offset).
    record : FlightRecord
        The ballistic flight.
    law : rlvstab.missions.convex_law.ConvexLaw
        The law the recovery flies (its subproblem, models and time-of-flight search).
    pad : Pad
        The mission's ``reachable`` pad (scan distances and drag dispersion).

    Returns
    -------
    dict
        ``offset_downrange_m`` and ``offset_crossrange_m`` of the chosen pad from the
        impact site, ``short_m`` (distance back along the track), and ``scan``: one row
        per distance, ``{short_m, propellant_kg: {factor: kg or None}, t_flight_s}``.

    Raises
    ------
    ConfigError
        No re-ignition, or no scanned pad qualifies (naming the ``[pad]`` keys).
    """
    from rlvstab.guidance.convex.footprint import choose_pad_offset, scan_pad_offsets
    src = getattr(setup.mission, "source", None)
    start, back = _start_and_direction(setup, record)
    shorts = np.arange(pad.scan_from_m, pad.scan_to_m + 0.5 * pad.scan_step_m,
                       pad.scan_step_m)
    d = pad.drag_dispersion
    factors = (1.0 - d, 1.0, 1.0 + d) if d > 0.0 else (1.0,)
    res = scan_pad_offsets(law.socp, start["r_m"], start["v_mps"], start["mass_kg"],
                           start["g_mps2"], law.atmosphere, law.cd_of_mach,
                           [float(x) for x in shorts], direction=back, drag_factors=factors,
                           t_bounds_s=law.t_bounds_s, n_scan=5, n_refine=4,
                           coefficients=law.coefficients)
    scan = [{"short_m": r.offset_m,
             "propellant_kg": {f"{k:g}": (v if math.isfinite(v) else None)
                               for k, v in r.propellant_kg.items()},
             "t_flight_s": {f"{k:g}": (v if math.isfinite(v) else None)
                            for k, v in r.t_flight_s.items()}} for r in res]
    best = choose_pad_offset(res, nominal_factor=1.0, margin_steps=1)
    if best is None:
        reached = [row["short_m"] for row, r in zip(scan, res) if r.reachable]
        raise ConfigError(f"no pad {pad.scan_from_m:g}-{pad.scan_to_m:g} m short of the "
                          f"impact site is reached with margin for drag x{factors[0]:g}-"
                          f"x{factors[-1]:g} (reached by all: {reached or 'none'}); allowed: "
                          "a wider scan (scan_from_m, scan_to_m) or mode = \"ballistic\"",
                          source=src, key="pad.scan_to_m", value=pad.scan_to_m)
    return dict(along_track_offset(setup, record, best.offset_m),
                drag_factors=list(factors), scan=scan)
