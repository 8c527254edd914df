"""Mission results: derived time histories and the Table 4 indicators.

The step loop records only the state and the held inputs; everything else (pad-frame
states, aerodynamic angles, dynamic pressure, heat flux, mass properties, centre of
pressure) is derived here, vectorised, from the same models.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rlvstab import frames
from rlvstab.environment import atmosphere
from rlvstab.missions.setup import PHASES, wind_history_ecef
from rlvstab.sim.trajectory import Trajectory
from rlvstab.vehicle.angles import aero_angles_array
from rlvstab.vehicle.mass import mass_properties

__all__ = ["MissionResult", "build_result", "derive_columns", "indicators"]


@dataclass(frozen=True)
class MissionResult:
    """A flown mission: trajectory, indicators (the JSON of ``rlvstab simulate``), pads."""

    trajectory: Trajectory
    indicators: dict
    pad: dict
    meta: dict = field(default_factory=dict)

    @property
    def landed(self) -> bool:
        """True for a touchdown meeting the landing criteria with propellant left."""
        return bool(self.indicators["landed"])


def _body_rows(theta, psi):
    """Rows of ``C_b_l = R1(pi) R2(-theta) R3(psi)`` (roll held at pi), vectorised."""
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    x_b = np.stack([ct * cp, ct * sp, st], -1)
    y_b = np.stack([sp, -cp, np.zeros_like(sp)], -1)
    z_b = np.stack([st * cp, st * sp, -ct], -1)
    return x_b, y_b, z_b


def derive_columns(vehicle, setup, record) -> dict:
    """All trajectory columns from the raw record (SI units, radians)."""
    t = record.t
    st = record.state
    r_e, v_e, mprop = st[:, 0:3], st[:, 3:6], st[:, 6]
    lat, lon, h = frames.ecef_to_geodetic(r_e)
    r_l, v_l = frames.pad_state_from_ecef(r_e, v_e, setup.C_l_e, setup.r_launch_e)
    r_r, v_r = frames.pad_state_from_ecef(r_e, v_e, setup.C_r_e, setup.r_pad_e)
    w_e = wind_history_ecef(setup, record.wind_ne)
    v_air_l = (v_e - w_e) @ np.asarray(setup.C_l_e).T
    x_b, y_b, z_b = _body_rows(record.theta_rad, record.psi_rad)
    vb = np.stack([np.sum(x_b * v_air_l, 1), np.sum(y_b * v_air_l, 1),
                   np.sum(z_b * v_air_l, 1)], -1)
    speed = np.linalg.norm(vb, axis=1)
    alpha, beta, alpha_eff = aero_angles_array(vb)          # Eqs. (12), (14), atan2 form
    atm = atmosphere.default_table().properties(h)
    q = 0.5 * atm.density * speed ** 2
    mach = speed / atm.speed_of_sound
    aero = vehicle.aero
    stage = record.stage_only.astype(bool)
    cd = np.empty_like(t)
    cl = np.empty_like(t)
    xcp = np.empty_like(t)
    for mask, table in ((~stage, aero.full_vehicle), (stage, aero.first_stage)):
        if np.any(mask):
            c = table.coefficients_array(alpha_eff[mask], mach[mask])
            cd[mask], cl[mask], xcp[mask] = c[0], c[1], c[2]
    ca, sa = np.cos(alpha_eff), np.sin(alpha_eff)
    c_n = cl * ca + cd * sa                                      # Eq. (19)
    mp_on = mass_properties(vehicle, mprop, payload_attached=True)
    mp_off = mass_properties(vehicle, mprop, payload_attached=False)

    def pick(with_payload, stage_only):
        return np.where(stage, stage_only, with_payload)

    mass = pick(mp_on.mass_kg, mp_off.mass_kg)
    x_cg = pick(mp_on.x_cg_m, mp_off.x_cg_m)
    heat = aero.k_h * np.sqrt(atm.density / aero.r_ref_m) * speed ** 3   # Eq. (20)
    m_aero = np.abs(xcp - x_cg) * q * aero.s_ref_m2 * np.abs(c_n)        # |Eq. (16)|
    alpha_eff_q1 = np.minimum(alpha_eff, np.pi - alpha_eff)
    cols = {
        "altitude_m": h, "latitude_rad": lat, "longitude_rad": lon,
        "r_e_x_m": r_e[:, 0], "r_e_y_m": r_e[:, 1], "r_e_z_m": r_e[:, 2],
        "v_e_x_mps": v_e[:, 0], "v_e_y_mps": v_e[:, 1], "v_e_z_mps": v_e[:, 2],
    }
    for name, arr in (("r_l", r_l), ("r_r", r_r)):
        for k, ax in enumerate("xyz"):
            cols[f"{name}_{ax}_m"] = arr[:, k]
    for name, arr in (("v_l", v_l), ("v_r", v_r)):
        for k, ax in enumerate("xyz"):
            cols[f"{name}_{ax}_mps"] = arr[:, k]
    cols.update({
        "v_horizontal_mps": np.hypot(v_l[:, 0], v_l[:, 1]), "v_vertical_mps": v_l[:, 2],
        "speed_air_mps": speed, "mach": mach, "q_pa": q, "heat_flux_w_m2": heat,
        "density_kg_m3": atm.density, "alpha_rad": alpha, "beta_rad": beta,
        "alpha_eff_rad": alpha_eff, "q_alpha_pa_rad": q * alpha_eff_q1,
        "theta_rad": record.theta_rad, "psi_rad": record.psi_rad,
        "phi_rad": np.full_like(t, np.pi), "thrust_n": record.thrust_n,
        "propellant_kg": mprop, "mass_kg": mass, "x_cg_m": x_cg, "x_cp_m": xcp,
        "j_axial_kgm2": pick(mp_on.j_axial_kgm2, mp_off.j_axial_kgm2),
        "j_lateral_kgm2": pick(mp_on.j_lateral_kgm2, mp_off.j_lateral_kgm2),
        "cd": cd, "cl": cl, "c_n": c_n, "aero_moment_nm": m_aero,
        "configuration": record.stage_only.astype(float), "phase": record.phase.astype(float),
        "wind_north_mps": record.wind_ne[:, 0], "wind_east_mps": record.wind_ne[:, 1],
    })
    return cols


def _opt(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(v)


def indicators(vehicle, mission, record, cols, *, attitude="perfect", wind="none", seed=None):
    """Table 4 indicators and events, in the JSON shape of ``rlvstab simulate``.

    Propellant percentages are of the initial propellant mass (Eq. 41); heat flux in
    kW/m^2 (Eq. 20); touchdown quantities in the recovery-pad frame.
    """
    t = record.t
    m0 = vehicle.tanks.fuel_mass_kg + vehicle.tanks.oxidizer_mass_kg
    mprop = cols["propellant_kg"]
    sep = mission.separation_s
    i_meco = int(np.searchsorted(t, mission.meco_s - 1e-9))
    i_sep = int(np.searchsorted(t, sep - 1e-9))
    launch = t <= sep + 1e-9
    recov = ~launch
    h = cols["altitude_m"]
    i_apo = int(np.argmax(np.where(t >= mission.meco_s, h, -np.inf)))
    ev = record.events
    td = ev.get("touchdown")
    out = {
        "mission": mission.name, "attitude": attitude, "wind": wind,
        "seed": None if seed is None else int(seed), "landed": False,
        "launch": {
            "propellant_burnt_pct": 100.0 * (m0 - mprop[i_meco]) / m0,
            "max_q_kpa": float(np.max(cols["q_pa"][launch])) / 1e3,
            "max_heat_flux_kw_m2": float(np.max(cols["heat_flux_w_m2"][launch])) / 1e3,
        },
        "recovery": {
            "propellant_burnt_pct": 100.0 * (mprop[i_sep] - mprop[-1]) / m0,
            "max_q_kpa": float(np.max(cols["q_pa"][recov], initial=0.0)) / 1e3,
            "max_heat_flux_kw_m2": float(np.max(cols["heat_flux_w_m2"][recov],
                                                initial=0.0)) / 1e3,
            "touchdown_vz_mps": None, "touchdown_vxy_mps": None, "touchdown_rxy_m": None,
            "propellant_margin_pct": 100.0 * mprop[-1] / m0,
        },
        "events": {
            "meco_s": float(mission.meco_s), "separation_s": float(sep),
            "separation_altitude_m": float(h[i_sep]),
            "apogee_s": float(t[i_apo]), "apogee_altitude_m": float(h[i_apo]),
            "apogee_mach": float(cols["mach"][i_apo]),
            "reignition_s": _opt(ev.get("recovery_start")),
            "touchdown_s": _opt(td),
        },
    }
    if td is not None:
        vz = abs(float(cols["v_r_z_mps"][-1]))
        vxy = float(math.hypot(cols["v_r_x_mps"][-1], cols["v_r_y_mps"][-1]))
        rxy = float(math.hypot(cols["r_r_x_m"][-1], cols["r_r_y_m"][-1]))
        rec = out["recovery"]
        rec.update(touchdown_vz_mps=vz, touchdown_vxy_mps=vxy, touchdown_rxy_m=rxy)
        out["landed"] = bool(vz <= mission.landing_vz_max_mps
                             and vxy <= mission.landing_vxy_max_mps
                             and rxy <= mission.landing_rxy_max_m
                             and mprop[-1] > 0.0 and not record.depleted)
    return out


def outcome(record) -> str:
    """How a flight ended: 'touchdown', 'impact', 'timeout', 'propellant depleted' or the
    recovery law's reason to end it ('guidance infeasible')."""
    return record.outcome if not record.depleted else "propellant depleted"


def _pad_origin(mission, ballistic) -> dict:
    """How the pad was placed: the impact site, the offset from it and, for a
    ``reachable`` pad, the scan that chose it (JSON-ready)."""
    p = mission.pad
    if ballistic is None or p.mode == "fixed":
        return {}
    reach = ballistic.get("reach")
    out = {"ballistic_latitude_deg": math.degrees(ballistic["latitude_rad"]),
           "ballistic_longitude_deg": math.degrees(ballistic["longitude_rad"]),
           "offset_downrange_m": float(reach["offset_downrange_m"] if reach
                                       else p.offset_downrange_m),
           "offset_crossrange_m": float(reach["offset_crossrange_m"] if reach
                                        else p.offset_crossrange_m)}
    if reach:
        out["reachable"] = {k: reach[k] for k in ("short_m", "source", "drag_factors", "scan")
                            if k in reach}
    return out


def build_result(vehicle, mission, setup, record, *, attitude, wind, seed, pad, ballistic,
                 flip_end_theta_rad):
    """Assemble the :class:`MissionResult` of a flight."""
    cols = derive_columns(vehicle, setup, record)
    ind = indicators(vehicle, mission, record, cols, attitude=attitude, wind=wind, seed=seed)
    t = record.t
    phases = []
    ph = record.phase
    start = 0
    for i in range(1, len(t) + 1):
        if i == len(t) or ph[i] != ph[start]:
            phases.append((PHASES[int(ph[start])], float(t[start]), float(t[min(i, len(t) - 1)])))
            start = i
    events = {k: float(v) for k, v in record.events.items()}
    events.update(meco=float(mission.meco_s), apogee=ind["events"]["apogee_s"])
    r_launch_to_pad = np.asarray(setup.C_l_e) @ (np.asarray(setup.r_pad_e)
                                               - np.asarray(setup.r_launch_e))
    pad_info = {"latitude_deg": math.degrees(pad.latitude_rad),
                "longitude_deg": math.degrees(pad.longitude_rad), "altitude_m": pad.altitude_m,
                "mode": mission.pad.mode,
                "downrange_from_launch_m": float(r_launch_to_pad[0]),
                "crossrange_from_launch_m": float(r_launch_to_pad[1]),
                "distance_from_launch_m": float(np.hypot(*r_launch_to_pad[:2]))}
    pad_info.update(_pad_origin(mission, ballistic))
    meta = {"mission": mission.name, "vehicle": vehicle.name, "attitude": attitude,
            "outcome": outcome(record),
            "wind": wind, "seed": seed, "dt_s": mission.dt_s,
            "flip_end_theta_deg": math.degrees(flip_end_theta_rad),
            "input_hash": getattr(vehicle, "input_hash", "")}
    traj = Trajectory(time_s=t, columns=cols, events=events, phases=phases, meta=meta)
    return MissionResult(trajectory=traj, indicators=ind, pad=pad_info, meta=meta)
