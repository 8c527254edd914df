"""Validation blocks of the missions: launch facts, Table 4, recovery laws, winds, the RTLS
pad scan, the terminal phase, the closed loop in wind and the Monte-Carlo campaign.

Each block is produced from simulations (never typed in); the paper's values come from
:mod:`rlvstab.validation.paper`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rlvstab.studies.flights import fly, with_guidance
from rlvstab.validation import paper
from rlvstab.validation.model import Block
from rlvstab.validation.model import fmt_value as _f
from rlvstab.validation.model import pct_difference as _diff

__all__ = ["launch_block", "table4_block", "baseline_block", "wind_block", "rtls_scan_block",
           "closed_loop_wind_block", "terminal_block", "montecarlo_block", "wind_cases",
           "wind_flight", "rtls_scan_cases", "rtls_scan_flight", "terminal_cases",
           "terminal_flight"]


def _fly(ctx, vehicle, mission, **kwargs):
    """A flight through the context's memo and disk cache (a context without them, such
    as a test double: :func:`fly` alone)."""
    if hasattr(ctx, "fly"):
        return ctx.fly(vehicle, mission, **kwargs)
    return fly(vehicle, mission, **kwargs)


def launch_block(ctx) -> Block:
    """Launch facts of Sec. V.A and Table 4 (launch column) against the DRL ascent."""
    res = ctx.mission("drl")
    tr = res.trajectory
    t = tr.time_s
    ind = res.indicators
    ev = ind["events"]
    launch = t <= paper.LAUNCH["separation_time_s"] + 1e-9
    vh = tr["v_horizontal_mps"]
    i_vh = int(np.argmax(np.where(t <= 200.0, vh, -np.inf)))
    a_eff = np.degrees(tr["alpha_eff_rad"])
    sel = launch & (t > 1.0)
    i_a = int(np.argmax(np.where(sel, a_eff, -np.inf)))
    lp = paper.LAUNCH
    rows = [
        ("propellant burnt at MECO, %", f"{lp['propellant_burnt_at_meco_pct']:g}",
         _f(ind["launch"]["propellant_burnt_pct"]),
         _diff(ind["launch"]["propellant_burnt_pct"], lp["propellant_burnt_at_meco_pct"])),
        ("separation altitude, km", f"~{lp['separation_altitude_m'] / 1e3:g}",
         _f(ev["separation_altitude_m"] / 1e3, "{:.1f}"),
         _diff(ev["separation_altitude_m"], lp["separation_altitude_m"])),
        (f"time of max horizontal velocity, s (paper: at separation, "
         f"{lp['separation_time_s']:g})", f"{lp['separation_time_s']:g}",
         _f(float(t[i_vh]), "{:.1f}"), "-"),
        ("apogee altitude, km", f"~{lp['apogee_altitude_m'] / 1e3:g}",
         _f(ev["apogee_altitude_m"] / 1e3, "{:.1f}"),
         _diff(ev["apogee_altitude_m"], lp["apogee_altitude_m"])),
        ("Mach at apogee", f"~{lp['apogee_mach']:g}", _f(ev["apogee_mach"]),
         _diff(ev["apogee_mach"], lp["apogee_mach"])),
        ("launch max Q, kPa", f"{lp['max_q_kpa']:.1f}", _f(ind["launch"]["max_q_kpa"], "{:.1f}"),
         _diff(ind["launch"]["max_q_kpa"], lp["max_q_kpa"])),
        ("launch max heat flux, kW/m^2", f"{lp['max_heat_flux_kw_m2']:.1f}",
         _f(ind["launch"]["max_heat_flux_kw_m2"], "{:.1f}"),
         _diff(ind["launch"]["max_heat_flux_kw_m2"], lp["max_heat_flux_kw_m2"])),
        ("max total angle of attack in launch, deg (time, s)",
         f"< {lp['max_alpha_deg']:g} (near {lp['max_alpha_time_s']:g} s)",
         f"{a_eff[i_a]:.2f} ({t[i_a]:.1f})", "-"),
        ("re-ignition time (DRL), s", f"{lp['reignition_s']:g}", _f(ev["reignition_s"], "{:.1f}"),
         _diff(ev["reignition_s"], lp["reignition_s"])),
    ]
    return Block("launch", "Launch facts (DRL ascent, no wind)",
                 ["quantity", "paper", "rlvstab", "difference"], rows)


def table4_block(ctx) -> Block:
    """Table 4 of the paper beside rlvstab's DRL and RTLS (perfect attitude, no wind)."""
    keys = (("propellant burnt, % of initial", "propellant_burnt_pct", "{:.2f}"),
            ("max Q, kPa", "max_q_kpa", "{:.1f}"),
            ("max heat flux, kW/m^2", "max_heat_flux_kw_m2", "{:.1f}"),
            ("touchdown |v_z|, m/s", "touchdown_vz_mps", "{:.2f}"),
            ("touchdown |v_xy|, m/s", "touchdown_vxy_mps", "{:.2f}"),
            ("touchdown |r_xy|, m", "touchdown_rxy_m", "{:.3f}"),
            ("propellant margin, %", "propellant_margin_pct", "{:.2f}"))
    rows = []
    for mission in ("drl", "rtls"):
        ind = ctx.mission(mission).indicators
        for label, k, fmt in keys:
            pv = paper.TABLE4[mission].get(k)
            ours = ind["recovery"].get(k)
            rows.append((mission.upper(), label, _f(pv, fmt), _f(ours, fmt),
                         _diff(ours, pv)))
    ind = ctx.mission("drl").indicators
    for label, k, fmt in keys[:3]:
        pv = paper.TABLE4["launch"][k]
        rows.insert(0, ("launch", label, _f(pv, fmt), _f(ind["launch"][k], fmt),
                        _diff(ind["launch"][k], pv)))
    rows[:3] = rows[:3][::-1]
    return Block("table4", "Table 4: nominal launch and recovery indicators",
                 ["mission", "indicator", "paper", "rlvstab", "difference"], rows,
                 ["Heat flux in kW/m^2: the paper's 'kW/cm^2' is a typo (Sutton-Graves with "
                  "k_H = 1.74e-4 in SI gives W/m^2).",
                  "RTLS recovery propellant includes the boostback burn (7.05 % alone)."])


def baseline_block(ctx) -> Block:
    """The paper's CTV law (Eqs. 47-49) against the drag-aware option, both missions."""
    rows = []
    for mission in ("drl", "rtls"):
        for law in ("ctv", "ctv-drag"):
            res = ctx.mission(mission, law=law)
            rec = res.indicators["recovery"]
            rows.append((mission.upper(), law, "yes" if res.landed else "no",
                         res.meta["outcome"], _f(rec["touchdown_vz_mps"]),
                         _f(rec["touchdown_vxy_mps"]), _f(rec["touchdown_rxy_m"], "{:.3f}"),
                         _f(rec["propellant_burnt_pct"]), _f(rec["propellant_margin_pct"]),
                         _f(rec["max_q_kpa"], "{:.1f}")))
    return Block("baseline", "Recovery guidance: the paper's CTV law and the drag-aware option",
                 ["mission", "law", "landed", "outcome", "|v_z| m/s", "|v_xy| m/s",
                  "|r_xy| m", "burnt %", "margin %", "max Q kPa"], rows)


def wind_cases(ctx, seeds=(1, 2, 3)) -> list:
    """The flights of :func:`wind_block`: ``[(mission, wind level, seed)]``."""
    return [(mission, level, seed) for mission in ("drl", "rtls")
            for level in ("none", "light", "moderate", "severe")
            for seed in (seeds if level != "none" else (None,))]


def wind_flight(ctx, case):
    """One flight of :func:`wind_cases`."""
    mission, level, seed = case
    return ctx.mission(mission, wind=level, seed=seed)


def wind_block(ctx, seeds=(1, 2, 3)) -> Block:
    """Landing under Dryden gusts (light, moderate, severe), a few seeds each."""
    rows = []
    for case in wind_cases(ctx, seeds):
        mission, level, seed = case
        res = wind_flight(ctx, case)
        rec = res.indicators["recovery"]
        rows.append((mission.upper(), level, "-" if seed is None else str(seed),
                     "yes" if res.landed else "no", _f(rec["touchdown_vz_mps"]),
                     _f(rec["touchdown_vxy_mps"]),
                     _f(rec["touchdown_rxy_m"], "{:.3f}"),
                     _f(rec["propellant_margin_pct"])))
    return Block("winds", "Landing with each wind level (perfect attitude)",
                 ["mission", "wind", "seed", "landed", "|v_z| m/s", "|v_xy| m/s", "|r_xy| m",
                  "margin %"], rows)


def rtls_scan_cases(ctx, offsets_m=(-9000.0, -6000.0, -3000.0, 0.0),
                    floors_n=(20e3, 10e3)) -> list:
    """The flights of :func:`rtls_scan_block`: ``[(throttle floor N, pad offset m)]``."""
    return [(floor, off) for floor in floors_n for off in offsets_m]


#: Recovery law of the RTLS pad/throttle scan: the scan measures where the CTV family,
#: whose pad is the un-propelled impact site with a fixed ``t_f``, closes; the convex law
#: places its own pad (``[pad] mode = "reachable"``) and is compared in the guidance block.
RTLS_SCAN_LAW = "ctv-drag"


def rtls_scan_flight(ctx, case):
    """One flight of :func:`rtls_scan_cases`: the RTLS with that throttle floor, its
    pad that far from the ballistic impact site, recovery law :data:`RTLS_SCAN_LAW`
    whatever the context's (a convex flight per case would search its first plan again:
    the throttle floor is part of the plan's inputs)."""
    from rlvstab.missions.config import Pad
    floor, off = case
    v0 = ctx.vehicle
    v = dataclasses.replace(v0, engine=dataclasses.replace(v0.engine, thrust_min_n=floor),
                            input_hash=f"{v0.input_hash}-floor{floor:g}")
    m = with_guidance(ctx.load("rtls"), RTLS_SCAN_LAW).replace(
        pad=Pad("ballistic", offset_downrange_m=off))
    return _fly(ctx, v, m)


def rtls_scan_block(ctx, offsets_m=(-9000.0, -6000.0, -3000.0, 0.0),
                    floors_n=(20e3, 10e3)) -> Block:
    """RTLS closure against the pad position and the throttle floor (:data:`RTLS_SCAN_LAW`,
    the drag-aware CTV)."""
    rows = []
    for case in rtls_scan_cases(ctx, offsets_m, floors_n):
        floor, off = case
        res = rtls_scan_flight(ctx, case)
        rec = res.indicators["recovery"]
        rows.append((f"{floor / 1e3:g}", f"{off / 1e3:+g}",
                     f"{res.pad['distance_from_launch_m'] / 1e3:.2f}",
                     "yes" if res.landed else "no", res.meta["outcome"],
                     _f(rec["propellant_burnt_pct"]), _f(rec["propellant_margin_pct"])))
    return Block("rtls_scan", "RTLS: pad offset from the natural landing point and throttle "
                 f"floor ({RTLS_SCAN_LAW} guidance)",
                 ["floor kN", "pad offset km", "pad to launch site km", "landed", "outcome",
                  "burnt %", "margin %"], rows)


def closed_loop_wind_block(ctx, seeds=(1, 2, 3)) -> Block:
    """Closed-loop 6-DOF DRL landing under Dryden gusts (Sec. V.B with Eq. 6 winds)."""
    rows = []
    for level in ("none", "light", "moderate", "severe"):
        for seed in (seeds if level != "none" else (None,)):
            res = _fly(ctx, ctx.vehicle, ctx.load("drl"), attitude="closed-loop", wind=level,
                       seed=seed)
            rec = res.indicators["recovery"]
            ctl = res.indicators.get("control", {})
            tvc = ctl.get("tvc_peak_ascent_deg")
            rows.append((level, "-" if seed is None else str(seed),
                         "yes" if res.landed else "no", _f(rec["touchdown_vz_mps"]),
                         _f(rec["touchdown_vxy_mps"]), _f(rec["touchdown_rxy_m"], "{:.3f}"),
                         _f(rec["propellant_margin_pct"]),
                         _f(tvc) if isinstance(tvc, (int, float)) else "-"))
    return Block("closed_loop_winds", "Closed-loop 6-DOF DRL with each wind level",
                 ["wind", "seed", "landed", "|v_z| m/s", "|v_xy| m/s", "|r_xy| m",
                  "margin %", "TVC peak in ascent, deg"], rows)


#: Recovery law of :func:`terminal_block`: the cut-off before ``t_f`` is the CTV laws'
#: terminal rule (Eq. 47 is singular at ``t_f``); the convex law has a free touchdown time
#: and no cut-off, so under it every row of the block would be the same flight.
TERMINAL_LAW = "ctv-drag"


def terminal_cases(ctx, cutoffs_s=(0.1, 0.2, 0.3, 0.5)) -> list:
    """The flights of :func:`terminal_block`: ``[(mission, cut-off s, finer-step window
    s, finer step s or None)]``."""
    return [(mission, cutoff, window, step) for mission in ("drl", "rtls")
            for cutoff in cutoffs_s for window, step in ((0.0, None), (3.0, 0.02))]


def terminal_flight(ctx, case):
    """One flight of :func:`terminal_cases`, recovery law :data:`TERMINAL_LAW`.

    The cut-off and the finer step act in the last seconds of the recovery burn, after
    the pad is placed: every variant flies to the pad and flip-over planned for the
    mission file (:func:`rlvstab.missions.runner.recovery_pad`, planned once per mission
    instead of once per variant; the same plan, tested)."""
    from rlvstab.missions.runner import recovery_pad
    from rlvstab.studies.store import content_key
    mission, cutoff, window, step = case
    base = with_guidance(ctx.load(mission), TERMINAL_LAW)
    rec = dataclasses.replace(base.recovery, cutoff_before_tf_s=cutoff,
                              terminal_window_s=window, terminal_step_s=step or base.dt_s)
    m = base.replace(recovery=rec)
    options = None
    if content_key(m) != content_key(base):  # the file's own: its usual flight
        options = {"plan": recovery_pad(ctx.vehicle, base, getattr(ctx, "store", None))}
    return _fly(ctx, ctx.vehicle, m, options=options)


def terminal_block(ctx, cutoffs_s=(0.1, 0.2, 0.3, 0.5)) -> Block:
    """Touchdown against the cut-off rule and the integration step near touchdown
    (:func:`terminal_flight`)."""
    rows = []
    for case in terminal_cases(ctx, cutoffs_s):
        mission, cutoff, window, step = case
        res = terminal_flight(ctx, case)
        r = res.indicators["recovery"]
        rows.append((mission.upper(), f"{cutoff:g}",
                     "off" if not window else f"last {window:g} s at {step:g} s",
                     "yes" if res.landed else "no", _f(r["touchdown_vz_mps"]),
                     _f(r["touchdown_vxy_mps"]), _f(r["touchdown_rxy_m"], "{:.3f}")))
    return Block("terminal", "Terminal phase: commands held from t_f - cut-off (guidance at "
                 f"10 Hz), optional finer integration step before t_f ({TERMINAL_LAW} "
                 "guidance)",
                 ["mission", "cut-off s", "finer step", "landed", "|v_z| m/s", "|v_xy| m/s",
                  "|r_xy| m"], rows)


def montecarlo_block(ctx, runs=1000, out_dir=None) -> Block:
    """The paper's campaign: 1000 DRL runs with severe Dryden wind (Sec. V.A, Fig. 12).

    The campaign streams into ``reports/validation-montecarlo`` (or ``out_dir``) and is
    resumed on the next ``validate``, so only missing runs are flown.
    """
    import os
    from pathlib import Path

    from rlvstab.campaign import Campaign, run_campaign
    from rlvstab.studies.store import Store
    out = Path(out_dir or os.environ.get("RLVSTAB_VALIDATION_MC", "reports/validation-montecarlo"))
    camp = Campaign(mission="drl", attitude="perfect", wind="severe", runs=runs, seed=1,
                    guidance=getattr(ctx, "guidance", None))
    res = run_campaign(camp, None, out, resume=(out / "campaign.json").exists(),
                       progress=True, lock_timeout_s=None, memo=Store())
    s = res.summary
    pos = s.get("touchdown_position", {})
    spd = (s.get("touchdown_velocity") or {}).get("speed_mps") or {}
    ci = s.get("landed_fraction_ci", {})
    mp = paper.MONTECARLO
    rows = [
        ("runs (landed)", f"{mp['runs']}", f"{s['runs']} ({s['landed']})"),
        ("landing success, % (95 % CI)", mp["landed"],
         f"{100 * s['landed_fraction']:.1f} ({100 * ci.get('low', float('nan')):.1f}-"
         f"{100 * ci.get('high', float('nan')):.1f})"),
        ("touchdown position 3-sigma, m", f"~{mp['touchdown_rxy_3sigma_m']:g}",
         _f(s["touchdown_rxy_3sigma_m"], "{:.3f}")),
        ("touchdown position mean (x, y), m", "-",
         ", ".join(f"{v:.3f}" for v in pos.get("mean_m", [])) or "-"),
        (f"runs above {mp['speed_threshold_mps']:g} m/s touchdown speed, %",
         f"< {mp['above_threshold_pct_max']:g}",
         _f(100 * (s["touchdown_speed_above_3p5_fraction"] or 0.0), "{:.2f}")),
        ("touchdown speed mean / max, m/s", "-",
         f"{_f(spd.get('mean'))} / {_f(spd.get('max'))}" if spd else "-"),
        ("runs flown by this validate / resumed from disk", "-",
         f"{res.executed} / {res.resumed}"),
    ]
    return Block("montecarlo", "Monte-Carlo: DRL, severe wind on ascent and descent, seed 1",
                 ["quantity", "paper", "rlvstab"], rows,
                 [f"Campaign files in {out}; `rlvstab montecarlo --runs 1000 --wind severe "
                  "--seed 1` reproduces them run for run."])

