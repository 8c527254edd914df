"""One Monte-Carlo run of a mission: the physics behind ``rlvstab montecarlo``.

Implements the ``run_one(inputs) -> dict`` contract of :mod:`rlvstab.analysis.montecarlo`:
applies the sampled dispersions to the vehicle, flies the mission with the run's gust seed
and returns the indicators, the touchdown state and a down-sampled landing trajectory in
the recovery-pad frame.  The recovery pad and the flip-over attitude are those of the
nominal vehicle (planned before launch), so a dispersion moves the touchdown, not the pad.

Dispersions ``mu_alpha_scale`` and ``mu_f_scale`` scale the aerodynamic and fin moments;
under perfect attitude control all moments are cancelled (Sec. V.A), so they act only in
the closed-loop mode (they are recorded either way).
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["montecarlo_run", "apply_dispersions"]

_VEHICLES: dict = {}


def _vehicle(path):
    if path not in _VEHICLES:
        from rlvstab.config.loader import load_vehicle
        _VEHICLES[path] = load_vehicle(path)
    return _VEHICLES[path]


def apply_dispersions(vehicle, dispersions: dict):
    """Vehicle with the sampled parameter values (``input_hash`` kept: nominal pad)."""
    d = dict(dispersions or {})
    tanks, dry, engine = vehicle.tanks, vehicle.dry, vehicle.engine
    if "propellant_mass_scale" in d:
        k = float(d["propellant_mass_scale"])
        tanks = dataclasses.replace(tanks, fuel_mass_kg=tanks.fuel_mass_kg * k,
                                    oxidizer_mass_kg=tanks.oxidizer_mass_kg * k)
    if "dry_mass_kg" in d:
        dry = dataclasses.replace(dry, mass_kg=float(d["dry_mass_kg"]))
    if "dry_cg_m" in d:
        dry = dataclasses.replace(dry, cg_height_m=float(d["dry_cg_m"]))
    if "isp_s" in d:
        engine = dataclasses.replace(engine, isp_s=float(d["isp_s"]))
    return dataclasses.replace(vehicle, tanks=tanks, dry=dry, engine=engine)


def montecarlo_run(inputs: dict) -> dict:
    """Fly one campaign run (see :mod:`rlvstab.analysis.montecarlo` for the contract)."""
    vehicle = apply_dispersions(_vehicle(inputs.get("vehicle_path")),
                                inputs.get("dispersions"))
    mission, wind, seed = inputs["mission"], inputs["wind"], int(inputs["wind_seed"])
    if inputs.get("attitude", "perfect") == "closed-loop":
        from rlvstab.studies.schedules import simulate_closed_loop
        d = inputs.get("dispersions") or {}
        res = simulate_closed_loop(vehicle=vehicle, mission=mission, wind=wind, seed=seed,
                                   **{k: d[k] for k in ("mu_alpha_scale", "mu_f_scale")
                                      if k in d})
    else:
        from rlvstab.missions import simulate_mission
        res = simulate_mission(vehicle, mission, wind=wind, seed=seed)
    tr = res.trajectory
    t = tr.time_s
    t_rec = res.indicators["events"].get("reignition_s") or t[0]
    sel = np.nonzero(t >= t_rec - 10.0)[0]
    if sel.size > 200:
        sel = sel[np.unique(np.linspace(0, sel.size - 1, 200).round().astype(int))]
    x, y, z = tr["r_r_x_m"], tr["r_r_y_m"], tr["r_r_z_m"]
    from rlvstab.missions import load_mission
    from rlvstab.missions.runner import mission_key
    model = {"vehicle_input_hash": getattr(vehicle, "input_hash", ""),
             "mission_hash": mission_key(vehicle, load_mission(mission))[:16]}
    return {
        "model": model,
        "landed": bool(res.indicators["landed"]),
        "outcome": res.meta.get("outcome"),
        "indicators": res.indicators,
        "touchdown": {"r_xy_m": [float(x[-1]), float(y[-1])],
                      "v_z_mps": float(abs(tr["v_r_z_mps"][-1])),
                      "v_xy_mps": float(np.hypot(tr["v_r_x_mps"][-1], tr["v_r_y_mps"][-1]))},
        "trajectory": {"t_s": t[sel].tolist(), "x_m": x[sel].tolist(), "y_m": y[sel].tolist(),
                       "z_m": z[sel].tolist()},
    }
