"""Run a launch-and-recovery mission under perfect attitude control (Sec. V.A).

``simulate_mission(vehicle, mission)`` resolves the models (gravity, atmosphere, wind,
aerodynamic tables, pads), computes the recovery pad where needed (DRL: the stage's
un-propelled impact site, by a ballistic run from separation; RTLS: the impact site after
the boostback), flies the mission and returns a
:class:`~rlvstab.missions.results.MissionResult` (trajectory + Table 4 indicators).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from rlvstab import frames
from rlvstab.dynamics.translational import Environment
from rlvstab.environment import atmosphere, gravity, wind as wind_models
from rlvstab.errors import ConfigError
from rlvstab.guidance.ctv import thrust_direction_angles
from rlvstab.missions.config import MissionConfig, Pad, load_mission
from rlvstab.missions.flight import fly
from rlvstab.missions.setup import FlightSetup

__all__ = ["build_setup", "initial_state", "ballistic_impact", "apply_pad_offset",
           "simulate_mission", "RecoveryPlan", "plan_recovery", "recovery_pad",
           "make_wind", "WIND_LEVELS", "reignition_state_ecef"]

#: Wind options of ``rlvstab simulate --wind``.
WIND_LEVELS = ("none", "light", "moderate", "severe")


def make_wind(level: str = "none", seed=None, dt_s: float = 0.1):
    """Wind model for a level name: no wind or Dryden gusts (MIL-F-8785C), seeded.

    Parameters
    ----------
    level : {'none', 'light', 'moderate', 'severe'}
        Wind level.
    seed : int or None
        Seed of the Dryden generator (required for a gust level; ``None`` -> 0).
    dt_s : float
        Update period of the gust filters, s (the guidance period).
    """
    if level not in WIND_LEVELS:
        raise ConfigError(f"unknown wind level '{level}'; allowed: {', '.join(WIND_LEVELS)}",
                          key="--wind", value=level)
    if level == "none":
        return wind_models.NoWind()
    return wind_models.DrydenWind(level, 0 if seed is None else int(seed), dt_s)


def build_setup(vehicle, mission: MissionConfig, wind=None, pad: Pad | None = None,
                omega_radps: float = frames.OMEGA_EARTH_RADPS, aero_on: bool = True,
                gravity_model: str = "egm2008") -> FlightSetup:
    """Resolve models and frames for a flight.

    Parameters
    ----------
    vehicle : Vehicle
        Validated vehicle (``rlvstab.load_vehicle``).
    mission : MissionConfig
        Mission definition.
    wind : object, optional
        Wind model (default: none).
    pad : Pad, optional
        Recovery pad with a known position (default: the launch site, for runs that do
        not need it).
    omega_radps : float
        Earth rotation rate (0 for the analytic drag-free checks).
    aero_on : bool
        Aerodynamic forces on/off.
    gravity_model : {'egm2008', 'j2', 'point-mass'}
        Gravity field: EGM2008 to the mission's degree/order (J2 analytic within a step
        plus the held residual), J2 only, or a point mass.
    """
    site = vehicle.site
    C_l_e = frames.C_l_e(site.latitude_rad, site.longitude_rad, site.azimuth_rad)
    r_launch = frames.geodetic_to_ecef(site.latitude_rad, site.longitude_rad, site.altitude_m)
    if pad is None or pad.mode != "fixed":
        lat, lon, alt = site.latitude_rad, site.longitude_rad, site.altitude_m
    else:
        lat, lon, alt = pad.latitude_rad, pad.longitude_rad, pad.altitude_m
    C_r_e = frames.C_l_e(lat, lon, site.azimuth_rad)
    r_pad = frames.geodetic_to_ecef(lat, lon, alt)
    table = atmosphere.default_table()
    residual = None
    j2 = gravity.J2_EGM2008
    if gravity_model == "egm2008":
        if mission.gravity_degree >= 3 or mission.gravity_order >= 1:
            residual = gravity.EGM2008(mission.gravity_degree, mission.gravity_order).residual_xyz
        elif mission.gravity_degree < 2:
            j2 = 0.0
    elif gravity_model == "point-mass":
        j2 = 0.0
    env = Environment(gm=gravity.GM_EGM2008_M3PS2, radius_m=gravity.R_EGM2008_M, j2=j2,
                      omega_radps=omega_radps, density_sound=table.density_sound,
                      a_m=frames.WGS84_A_M, b_m=frames.WGS84_B_M,
                      s_ref_m2=vehicle.aero.s_ref_m2, isp_s=vehicle.engine.isp_s,
                      aero_on=aero_on)
    # Eq. (6): w_e = w_N n_e + w_E e_e (frames.wind_basis_ecef / wind_ecef_scalar)
    w_n_e, w_e_e = frames.wind_basis_ecef(C_l_e.T, site.azimuth_rad)
    return FlightSetup(
        env=env, full_coefficients=vehicle.aero.full_vehicle.coefficients,
        stage_coefficients=vehicle.aero.first_stage.coefficients,
        gravity_residual=residual, gravity_update_s=mission.gravity_update_s,
        wind=wind if wind is not None else wind_models.NoWind(),
        wind_n_e=w_n_e, wind_e_e=w_e_e, C_l_e=_floats(C_l_e), r_launch_e=_floats(r_launch),
        C_r_e=_floats(C_r_e), r_pad_e=_floats(r_pad), m_dry_kg=vehicle.dry.mass_kg,
        m_payload_kg=vehicle.payload.mass_kg,
        thrust_min_n=vehicle.engine.thrust_min_n, thrust_max_n=vehicle.engine.thrust_max_n,
        mission=mission, engine=vehicle.engine)


def _floats(a) -> tuple:
    """A vector or matrix as (nested) tuples of plain floats, for the scalar step loop."""
    a = np.asarray(a, dtype=float)
    return tuple(float(v) for v in a) if a.ndim == 1 else tuple(_floats(r) for r in a)


def initial_state(vehicle, setup: FlightSetup):
    """Lift-off state: on the pad, at rest relative to the Earth, tanks full (Sec. II.A)."""
    r = setup.r_launch_e
    return (float(r[0]), float(r[1]), float(r[2]), 0.0, 0.0, 0.0,
            float(vehicle.tanks.fuel_mass_kg + vehicle.tanks.oxidizer_mass_kg))


def _state_at(record, t_s):
    i = int(np.searchsorted(record.t, t_s - 1e-9))
    return float(record.t[i]), tuple(float(v) for v in record.state[i])


def _base_first_pitch(setup, record, altitude_m):
    """Pitch that points the base into the air-relative velocity at ``altitude_m``."""
    from rlvstab.dynamics.translational import altitude_fast
    env = setup.env
    h = np.array([altitude_fast(*s[:3], env.a_m, env.b_m) for s in record.state])
    after = np.nonzero((record.t > setup.mission.separation_s) & (h <= altitude_m))[0]
    i = int(after[0]) if after.size else len(h) - 1
    v_l = np.asarray(setup.C_l_e) @ record.state[i, 3:6]
    theta, _ = thrust_direction_angles(*(-v_l))
    return theta


def apply_pad_offset(latitude_rad, longitude_rad, azimuth_rad, pad: Pad):
    """Move a computed impact site by the pad's offsets along/across the launch azimuth.

    Returns
    -------
    tuple of float
        ``(latitude_rad, longitude_rad)`` of the pad (on the ellipsoid).
    """
    if not (pad.offset_downrange_m or pad.offset_crossrange_m):
        return latitude_rad, longitude_rad
    C = frames.C_l_e(latitude_rad, longitude_rad, azimuth_rad)
    r = (frames.geodetic_to_ecef(latitude_rad, longitude_rad, 0.0)
         + C[0] * pad.offset_downrange_m + C[1] * pad.offset_crossrange_m)
    lat, lon, _ = frames.ecef_to_geodetic_scalar(*r)
    return lat, lon


def ballistic_impact(vehicle, mission: MissionConfig, wind=None,
                     boostback: bool = False, **setup_kwargs):
    """Un-propelled impact site of the stage after separation (DRL pad, Sec. III.A).

    The stage flies the mission's post-separation attitude programme without the
    recovery burn (and, for ``boostback=True``, with the RTLS boostback burn).  The end
    pitch of the flip-over, when automatic, is the base-first attitude at the ignition
    altitude of a first ballistic pass.

    Returns
    -------
    dict
        ``latitude_rad``, ``longitude_rad``, ``flip_end_theta_rad``, ``impact_s``,
        ``record`` (the ballistic flight).
    """
    setup = build_setup(vehicle, mission, wind=wind, **setup_kwargs)
    theta_end = mission.flip_end_theta_rad
    # the ascent is flown once; both ballistic passes branch off at separation
    asc = fly(setup, initial_state(vehicle, setup), 0.0, burn_recovery=False,
              burn_boostback=False, flip_end_theta=0.0, t_stop=mission.separation_s)
    t0, s0 = float(asc.t[-1]), tuple(float(v) for v in asc.state[-1])
    if math.isnan(theta_end):
        first = fly(setup, s0, t0, burn_recovery=False, burn_boostback=boostback,
                    flip_end_theta=math.radians(150.0 if not boostback else 45.0))
        theta_end = _base_first_pitch(setup, first, mission.recovery.ignition_altitude_m)
    rec = fly(setup, s0, t0, burn_recovery=False, burn_boostback=boostback,
              flip_end_theta=theta_end)
    _check_ignition_altitude(vehicle, mission, rec)
    if rec.outcome != "impact":
        raise ConfigError("the ballistic stage does not come down before t_f + overrun; "
                          "cannot place the recovery pad (increase timing.overrun_s or give "
                          "a fixed pad)", source=mission.source, key="pad.mode")
    lat, lon, _ = frames.ecef_to_geodetic_scalar(*rec.state[-1, :3])
    lat, lon = apply_pad_offset(lat, lon, vehicle.site.azimuth_rad, mission.pad)
    return {"latitude_rad": lat, "longitude_rad": lon, "flip_end_theta_rad": theta_end,
            "impact_s": rec.events["impact"], "record": rec,
            "reignition": reignition_state_ecef(setup, rec)}


def reignition_state_ecef(setup, record):
    """``(t, x, y, z, vx, vy, vz, m_prop)`` of the first sample after separation at or
    below the ignition altitude, descending: the nominal re-ignition state."""
    from rlvstab.dynamics.translational import altitude_fast
    env, m = setup.env, setup.mission
    for t, s in zip(record.t, record.state):
        if t > m.separation_s and s[0] * s[3] + s[1] * s[4] + s[2] * s[5] < 0.0 and \
                altitude_fast(s[0], s[1], s[2], env.a_m, env.b_m) <= \
                m.recovery.ignition_altitude_m:
            return (float(t),) + tuple(float(v) for v in s)
    return None


#: Largest distance between a given (fixed) pad and the stage's natural impact point that
#: the recovery guidance is asked to fly, m (CTV has no range constraint of its own).
MAX_PAD_OFFSET_M = 50e3


def _check_ignition_altitude(vehicle, mission, record):
    from rlvstab.dynamics.translational import altitude_fast
    from rlvstab.frames import WGS84_A_M, WGS84_B_M
    h_max = max(altitude_fast(*s[:3], WGS84_A_M, WGS84_B_M) for s in record.state)
    h_s = mission.recovery.ignition_altitude_m
    if h_s >= h_max:
        raise ConfigError(f"ignition altitude {h_s:g} m is above the stage's apogee "
                          f"({h_max:.0f} m); allowed: below the apogee",
                          source=mission.source, key="recovery.ignition_altitude_m",
                          value=h_s)


def _check_pad_reach(vehicle, mission, pad, bal):
    r_pad = frames.geodetic_to_ecef(pad.latitude_rad, pad.longitude_rad, pad.altitude_m)
    r_nat = frames.geodetic_to_ecef(bal["latitude_rad"], bal["longitude_rad"], 0.0)
    d = float(np.linalg.norm(r_pad - r_nat))
    if d > MAX_PAD_OFFSET_M:
        raise ConfigError(f"the pad at lat {math.degrees(pad.latitude_rad):.4f} deg, lon "
                          f"{math.degrees(pad.longitude_rad):.4f} deg is {d / 1e3:.1f} km from "
                          f"where the stage comes down ({math.degrees(bal['latitude_rad']):.4f}"
                          f", {math.degrees(bal['longitude_rad']):.4f} deg); allowed: within "
                          f"{MAX_PAD_OFFSET_M / 1e3:g} km", source=mission.source, key="pad")


class RecoveryPlan(NamedTuple):
    """Where the stage is to land and how it turns over (planned before launch).

    Attributes
    ----------
    pad : Pad
        Recovery pad with a known position (``mode == 'fixed'``).
    flip_end_theta_rad : float
        Pitch at the end of the (last) flip-over, rad.
    ballistic : dict or None
        The un-propelled impact-site computation (without its flight record).
    """

    pad: Pad
    flip_end_theta_rad: float
    ballistic: dict | None


def plan_recovery(vehicle, mission: MissionConfig) -> RecoveryPlan:
    """Recovery pad and end pitch of the flip-over for a mission (computed, no memo)."""
    pad = mission.pad
    full = ballistic_impact(vehicle, mission, boostback=mission.kind == "rtls")
    bal = {k: v for k, v in full.items() if k != "record"}
    if pad.mode == "reachable":
        bal["reach"] = _reachable(vehicle, mission, full)
        lat, lon = apply_pad_offset(bal["latitude_rad"], bal["longitude_rad"],
                                    vehicle.site.azimuth_rad,
                                    Pad("ballistic", offset_downrange_m=bal["reach"][
                                        "offset_downrange_m"], offset_crossrange_m=bal[
                                        "reach"]["offset_crossrange_m"]))
        pad = Pad("fixed", lat, lon, 0.0)
    elif pad.mode == "ballistic":
        pad = Pad("fixed", bal["latitude_rad"], bal["longitude_rad"], 0.0)
    else:
        _check_pad_reach(vehicle, mission, pad, bal)
    theta_end = mission.flip_end_theta_rad
    if math.isnan(theta_end):
        theta_end = bal["flip_end_theta_rad"]
    return RecoveryPlan(pad, theta_end, bal)


def _reachable(vehicle, mission: MissionConfig, ballistic: dict) -> dict:
    """The pad offset of a ``reachable`` pad (:mod:`rlvstab.missions.pads`): the impact
    site for the CTV laws, for the convex law the distance of the file or of a scan."""
    from rlvstab.missions import pads
    from rlvstab.missions.guidance import RECOVERY_LAWS
    pad = mission.pad
    if mission.recovery.guidance != "convex":
        return {"offset_downrange_m": 0.0, "offset_crossrange_m": 0.0, "short_m": 0.0,
                "source": f"impact site ({mission.recovery.guidance} flies to it)"}
    site = Pad("fixed", ballistic["latitude_rad"], ballistic["longitude_rad"], 0.0)
    setup = build_setup(vehicle, mission, pad=site)
    if math.isfinite(pad.short_of_impact_m):
        return dict(pads.along_track_offset(setup, ballistic["record"],
                                            pad.short_of_impact_m),
                    source="pad.short_of_impact_m")
    law = RECOVERY_LAWS["convex"](setup, mission.recovery)
    return dict(pads.reachable_pad_offset(setup, ballistic["record"], law, pad),
                source="scan")


def recovery_pad(vehicle, mission: MissionConfig, store=None) -> RecoveryPlan:
    """:func:`plan_recovery`, memoised in ``store`` when one is given.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (its content is the key: a dispersed vehicle gets its own plan).
    mission : MissionConfig
        Mission definition (content key too).
    store : rlvstab.studies.Store, optional
        Memo owned by the caller; ``None`` computes every time.
    """
    if store is None:
        return plan_recovery(vehicle, mission)
    return store.get("recovery-plan", (vehicle, mission),
                     lambda: plan_recovery(vehicle, mission))


def simulate_mission(vehicle=None, mission="drl", attitude="perfect", wind="none",
                     seed=None, pad=None, *, plan: RecoveryPlan | None = None, store=None):
    """Fly a mission under perfect attitude control and compute its indicators.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default: the embedded reference booster.
    mission : str or MissionConfig
        ``'drl'``, ``'rtls'``, a TOML path or a loaded mission.
    attitude : {'perfect'}
        Attitude mode (closed loop is provided by :mod:`rlvstab.control`).
    wind : str or object
        Wind level name or a wind model.
    seed : int, optional
        Seed of the gust generator.
    pad : Pad, optional
        Overrides the mission's recovery pad.
    plan : RecoveryPlan, optional
        Pad and flip-over planned beforehand (e.g. on the nominal vehicle of a
        Monte-Carlo campaign); default: :func:`recovery_pad` of this vehicle.
    store : rlvstab.studies.Store, optional
        Memo of the recovery plan (the ballistic runs) and of the convex law's first plan,
        owned by the caller.

    Returns
    -------
    MissionResult
    """
    from rlvstab.missions.results import build_result
    if vehicle is None:
        from rlvstab.config.loader import load_vehicle
        vehicle = load_vehicle()
    if not isinstance(mission, MissionConfig):
        mission = load_mission(mission)
    if attitude != "perfect":
        raise ConfigError(f"attitude mode '{attitude}' is not handled here; allowed: perfect",
                          key="--attitude", value=attitude)
    wind_name = wind if isinstance(wind, str) else type(wind).__name__
    # the pad is placed from the nominal (no-wind) flight, as it would be before launch
    pad_c, theta_end, bal = plan if plan is not None else recovery_pad(vehicle, mission, store)
    if pad is None:
        pad = pad_c
    wind_model = make_wind(wind, seed, mission.dt_s) if isinstance(wind, str) else wind
    setup = build_setup(vehicle, mission, wind=wind_model, pad=pad)
    # planning inputs of a law that plans at re-ignition (the convex law's first plan)
    setup.memo = store
    setup.nominal_reignition = (bal or {}).get("reignition")
    record = fly(setup, initial_state(vehicle, setup), 0.0, flip_end_theta=theta_end)
    return build_result(vehicle, mission, setup, record, attitude=attitude, wind=wind_name,
                        seed=seed, pad=pad, ballistic=bal, flip_end_theta_rad=theta_end)
