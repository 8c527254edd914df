"""Recovery guidance laws side by side (issue 12, Build 5): the paper's CTV (Eqs. 47-49),
the drag-aware CTV and the convex powered-descent law on DRL and RTLS (perfect attitude,
no wind), then what a dynamic-pressure ceiling on the convex plan costs in propellant.

Every flight goes through :func:`rlvstab.studies.flights.fly` with the disk cache of
``$RLVSTAB_CACHE`` (keyed on the vehicle, the mission with its law and ceiling, and the
code), so a warm ``rlvstab validate`` or ``rlvstab report`` reads the flights instead of
flying them again.  The facts of a flight (:func:`flight_facts`) and the histories drawn
by :mod:`rlvstab.reporting.figures.guidance` (:func:`recovery_histories`) are computed
here; nothing here plots.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from rlvstab.missions.laws import with_guidance
from rlvstab.studies.flights import fly
from rlvstab.validation.model import Block
from rlvstab.validation.model import fmt_value as _f

__all__ = ["LAWS", "MISSIONS", "Q_CAPS_KPA", "BASE_FIRST_Q_PA", "law_flight",
           "comparison_cases", "comparison_flight", "comparison_flights", "flight_facts",
           "recovery_histories", "guidance_block", "q_cap_block", "with_q_cap", "q_cap_of"]

#: The laws compared, the paper's first.
LAWS = ("ctv", "ctv-drag", "convex")
#: The missions flown.
MISSIONS = ("drl", "rtls")
#: Dynamic-pressure ceilings of the convex plan compared, kPa (None: none), with the
#: mission file's own added when it is not one of them; the paper's DRL maximum is
#: 44.8 kPa (Table 4).
Q_CAPS_KPA = (None, 55.0, 45.0, 40.0)
#: Dynamic pressure above which the body must fly base first (issue 12 acceptance), Pa.
BASE_FIRST_Q_PA = 2e3


def q_cap_of(mission) -> float | None:
    """The convex law's dynamic-pressure ceiling of a loaded mission
    (``[recovery.convex] q_max_kpa``), kPa (None: none)."""
    q = mission.recovery.convex.q_max_pa
    return float(q) / 1e3 if math.isfinite(q) else None


def with_q_cap(mission, q_max_kpa: float | None):
    """``mission`` with the convex law's dynamic-pressure ceiling set to ``q_max_kpa``
    (None: no ceiling)."""
    rec = mission.recovery
    q = math.inf if q_max_kpa is None else 1e3 * float(q_max_kpa)
    conv = dataclasses.replace(rec.convex, q_max_pa=q)
    return mission.replace(recovery=dataclasses.replace(rec, convex=conv))


def law_flight(ctx, mission: str, law: str, q_max_kpa="file", disk="env"):
    """The perfect-attitude, no-wind flight of ``mission`` with recovery law ``law``.

    Parameters
    ----------
    ctx : ValidationContext
        Vehicle and memo.
    mission : str or MissionConfig
        ``'drl'`` or ``'rtls'`` (the mission file, its pad included), or a loaded mission.
    law : str
        One of :data:`rlvstab.missions.laws.GUIDANCES`.
    q_max_kpa : float or None or ``"file"``
        Dynamic-pressure ceiling of the convex plan, kPa (None: none; ``"file"``: the
        mission file's).
    disk : DiskCache or None or ``"env"``
        Disk cache of the flights (default: the context's, else the one of
        ``$RLVSTAB_CACHE``).
    """
    from rlvstab.cache import DiskCache
    from rlvstab.missions import load_mission
    m = with_guidance(load_mission(mission) if isinstance(mission, str) else mission, law)
    if q_max_kpa != "file":
        m = with_q_cap(m, q_max_kpa)
    if disk == "env":
        disk = getattr(ctx, "disk", None) or DiskCache.from_env()
    return fly(ctx.vehicle, m, store=ctx.store, disk=disk)


def comparison_cases(ctx, missions=MISSIONS, laws=LAWS) -> list:
    """The flights of :func:`guidance_block`: ``[(mission, law)]``, the convex law's
    (the long ones) first."""
    return sorted(((m, law) for m in missions for law in laws),
                  key=lambda c: c[1] != "convex")


def comparison_flight(ctx, case):
    """One flight of :func:`comparison_cases` (:func:`law_flight`)."""
    mission, law = case
    return law_flight(ctx, mission, law)


def comparison_flights(ctx, missions=MISSIONS, laws=LAWS, disk="env") -> dict:
    """``{(mission, law): MissionResult}`` of the comparison (mission files as they are)."""
    return {(m, law): law_flight(ctx, m, law, disk=disk) for m in missions for law in laws}


def _interp(t, y, at):
    return float(np.interp(at, t, y)) if at is not None and math.isfinite(at) else None


def flight_facts(res, q_floor_pa: float = BASE_FIRST_Q_PA) -> dict:
    """The comparison's numbers of one flight (SI, angles in degrees).

    The propellant, Q and heat-flux numbers are Table 4's recovery indicators (after
    separation).  ``worst_off_base_first_deg`` is ``180 deg - min alpha_eff`` through the
    recovery burn (from re-ignition: where the laws differ; before it every law holds the
    same flip-over) while the dynamic pressure exceeds ``q_floor_pa`` (0: base first,
    180: nose first), with its time and Q; the maximum recovery Q-alpha is
    :func:`rlvstab.analysis.trim_study.trajectory_times`' (the trim design point), with Q,
    Mach and alpha_eff there.
    """
    from rlvstab.analysis.gain_study import trajectory_columns
    from rlvstab.analysis.trim_study import trajectory_times
    ind = res.indicators
    rec = ind["recovery"]
    cols = trajectory_columns(res.trajectory)
    t, q = cols["t_s"], cols["q_pa"]
    alpha = np.degrees(cols["alpha_eff_rad"])
    t_re = ind["events"]["reignition_s"]
    mask = (t >= (math.inf if t_re is None else t_re)) & (q > q_floor_pa)
    off = np.where(mask, 180.0 - alpha, -np.inf)
    i = int(np.argmax(off))
    t_qa = trajectory_times(cols, dict(res.trajectory.events))["max_recovery_q_alpha_s"]
    return {
        "landed": bool(res.landed), "outcome": str(res.meta.get("outcome", "?")),
        "touchdown_vz_mps": rec["touchdown_vz_mps"], "touchdown_vxy_mps": rec["touchdown_vxy_mps"],
        "touchdown_rxy_m": rec["touchdown_rxy_m"],
        "propellant_burnt_pct": float(rec["propellant_burnt_pct"]),
        "propellant_margin_pct": float(rec["propellant_margin_pct"]),
        "max_q_kpa": float(rec["max_q_kpa"]),
        "max_heat_flux_kw_m2": float(rec["max_heat_flux_kw_m2"]),
        "worst_off_base_first_deg": float(off[i]) if mask.any() else None,
        "worst_off_base_first_t_s": float(t[i]) if mask.any() else None,
        "worst_off_base_first_q_kpa": float(q[i]) / 1e3 if mask.any() else None,
        "max_q_alpha_t_s": t_qa,
        "max_q_alpha_q_kpa": None if t_qa is None else _interp(t, q, t_qa) / 1e3,
        "max_q_alpha_mach": _interp(t, cols["mach"], t_qa),
        "max_q_alpha_alpha_eff_deg": _interp(t, alpha, t_qa),
        "pad_downrange_km": float(res.pad["downrange_from_launch_m"]) / 1e3,
        "reignition_s": t_re,
        "reignition_q_kpa": None if t_re is None else _interp(t, q, t_re) / 1e3,
    }


def recovery_histories(res) -> dict:
    """Time histories of the descent drawn for each law: time, altitude, airspeed,
    thrust and alpha_eff (SI; alpha_eff in degrees), from separation to the end, and the
    re-ignition time (None: no recovery burn)."""
    tr = res.trajectory
    t = np.asarray(tr.time_s, float)
    keep = t >= float(res.indicators["events"]["separation_s"])
    col = (lambda k: np.asarray(tr[k], float)[keep])  # noqa: E731
    return {"t_s": t[keep], "altitude_m": col("altitude_m"), "speed_mps": col("speed_air_mps"),
            "thrust_n": col("thrust_n"), "alpha_eff_deg": np.degrees(col("alpha_eff_rad")),
            "q_pa": col("q_pa"), "reignition_s": res.indicators["events"]["reignition_s"]}


def _landing(fc) -> str:
    return "yes" if fc["landed"] else f"no ({fc['outcome']})"


def _at(value, t, fmt="{:.0f}", t_fmt="{:.0f}"):
    return "-" if value is None else f"{fmt.format(value)} ({t_fmt.format(t)} s)"


#: Columns of the comparison block.
GUIDANCE_COLUMNS = ["mission", "law", "pad downrange km", "landed", "|v_z| m/s",
                    "|v_xy| m/s", "|r_xy| m",
                    "recovery propellant %", "margin %", "max Q kPa", "max heat flux kW/m^2",
                    "worst off base-first deg (t), Q > 2 kPa", "max Q-alpha t s",
                    "Q kPa", "Mach", "alpha_eff deg"]


def guidance_row(mission: str, law: str, fc: dict) -> list:
    """The comparison row of one flight's :func:`flight_facts`."""
    return [mission.upper(), law, _f(fc["pad_downrange_km"]), _landing(fc),
            _f(fc["touchdown_vz_mps"]),
            _f(fc["touchdown_vxy_mps"]), _f(fc["touchdown_rxy_m"], "{:.3f}"),
            _f(fc["propellant_burnt_pct"]), _f(fc["propellant_margin_pct"]),
            _f(fc["max_q_kpa"], "{:.1f}"), _f(fc["max_heat_flux_kw_m2"], "{:.1f}"),
            _at(fc["worst_off_base_first_deg"], fc["worst_off_base_first_t_s"]),
            _f(fc["max_q_alpha_t_s"], "{:.1f}"), _f(fc["max_q_alpha_q_kpa"], "{:.1f}"),
            _f(fc["max_q_alpha_mach"]), _f(fc["max_q_alpha_alpha_eff_deg"], "{:.1f}")]


def guidance_block(ctx, missions=MISSIONS, laws=LAWS) -> Block:
    """The three recovery laws side by side on DRL and RTLS (perfect attitude, no wind);
    ``data["histories"]`` holds ``{mission: {law: recovery_histories}}`` for the figures."""
    flights = comparison_flights(ctx, missions, laws)
    rows = [guidance_row(m, law, flight_facts(res)) for (m, law), res in flights.items()]
    histories = {m: {law: recovery_histories(flights[m, law]) for law in laws}
                 for m in missions}
    from rlvstab.missions import load_mission
    pads = "; ".join(f"{m.upper()}: {_pad_text(load_mission(m))}" for m in missions)
    notes = [f"Perfect attitude, no wind, each mission file's pad ({pads}; pad downrange: "
             "the pad each flight flew to, distance from the launch site along the launch "
             "azimuth).  "
             "Recovery propellant: burnt after separation, % of the initial propellant "
             "(Table 4's; RTLS includes the boostback burn); margin: left at the end.  "
             "Worst off base-first: 180 deg - alpha_eff at its minimum from re-ignition "
             "while Q > 2 kPa (0: base first, 180: nose first).  Max Q-alpha: the trim "
             "design point of the recovery burn (rlvstab trim), with its Q, Mach and "
             "alpha_eff.  Figures: altitude against airspeed, thrust and alpha_eff "
             "against time for each law (docs/figures/guidance-<mission>.png)."]
    return Block("guidance", "Recovery guidance: the paper's CTV, the drag-aware CTV and the "
                 "convex law (perfect attitude, no wind)", list(GUIDANCE_COLUMNS), rows, notes,
                 data={"histories": histories})


#: Columns of the dynamic-pressure ceiling block.
Q_CAP_COLUMNS = ["Q ceiling kPa", "landed", "Q at re-ignition kPa", "max recovery Q kPa",
                 "recovery propellant %",
                 "extra propellant vs no ceiling, % points", "margin %", "|v_z| m/s",
                 "worst off base-first deg (t)", "max Q-alpha t s"]


def _pad_text(mission) -> str:
    pad = mission.pad
    if pad.mode != "ballistic":
        return f"{pad.mode} pad"
    off = pad.offset_downrange_m
    return ("the ballistic impact site" if off == 0 else
            f"{abs(off) / 1e3:g} km {'uprange' if off < 0 else 'downrange'} of the ballistic "
            "impact site")


def _cap_text(cap, file_cap) -> str:
    text = "none" if cap is None else f"{cap:g}"
    return text + (" (mission file)" if cap == file_cap else "")


def q_cap_block(ctx, caps=Q_CAPS_KPA, mission="drl") -> Block:
    """What a dynamic-pressure ceiling on the convex plan costs in propellant (DRL): one
    row per ceiling of ``caps`` (the mission's own added if it is not there), loosest
    first.  ``mission``: a name (the mission file) or a loaded MissionConfig."""
    from rlvstab.missions import load_mission
    if isinstance(mission, str):
        mission = load_mission(mission)
    file_cap = q_cap_of(mission)
    caps = sorted(set(caps) | {file_cap}, key=lambda c: -math.inf if c is None else -c)
    facts = [(cap, flight_facts(law_flight(ctx, mission, "convex", q_max_kpa=cap)))
             for cap in caps]
    base = next((fc for cap, fc in facts if cap is None), None)
    rows = []
    for cap, fc in facts:
        extra = None if base is None else fc["propellant_burnt_pct"] - base["propellant_burnt_pct"]
        rows.append([_cap_text(cap, file_cap), _landing(fc), _f(fc["reignition_q_kpa"], "{:.1f}"),
                     _f(fc["max_q_kpa"], "{:.1f}"),
                     _f(fc["propellant_burnt_pct"]), _f(extra, "{:+.2f}"),
                     _f(fc["propellant_margin_pct"]), _f(fc["touchdown_vz_mps"]),
                     _at(fc["worst_off_base_first_deg"], fc["worst_off_base_first_t_s"]),
                     _f(fc["max_q_alpha_t_s"], "{:.1f}")])
    name = mission.name.upper()
    notes = [f"{name}, convex law, perfect attitude, no wind, the mission's pad "
             f"({_pad_text(mission)}).  The ceiling is the plan's linearised path "
             "constraint Q <= Q_max at its nodes (each re-plan starts from the flown "
             "state); the max recovery Q is the "
             "flight's after separation, as Table 4's (paper DRL: 44.8 kPa).  A ceiling "
             "below the Q at re-ignition cannot be met from the first node: no plan "
             "(guidance infeasible).  Extra propellant: against the row without a ceiling."]
    return Block("guidance_q_cap", f"Convex law: recovery dynamic-pressure ceiling against "
                 f"propellant ({name})", list(Q_CAP_COLUMNS), rows, notes)
