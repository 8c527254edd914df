"""Missions: ballistic impact vs the drag-free Kepler range, flip-over rates, indicators,
and the landing of both embedded missions (paper Sec. III, V.A)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from rlvstab import frames, load_vehicle
from rlvstab.guidance.flip import flip_duration_s, flip_pitch
from rlvstab.missions import load_mission, simulate_mission
from rlvstab.missions.flight import fly
from rlvstab.missions.results import indicators
from rlvstab.missions.runner import build_setup, recovery_pad
from rlvstab.studies import Store

MU = 3.986004415e14

#: One memo for the recovery pads of this module.
STORE = Store()


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


@pytest.fixture(scope="module")
def drl(vehicle):
    return simulate_mission(vehicle, "drl", store=STORE)


def kepler_range_angle(r0, v0, radius):
    """Central angle from r0 to the descending crossing of |r| = radius (Kepler conic)."""
    h = np.cross(r0, v0)
    e_vec = np.cross(v0, h) / MU - r0 / np.linalg.norm(r0)
    e = np.linalg.norm(e_vec)
    p = np.dot(h, h) / MU

    def true_anomaly(r_vec, v_vec):
        nu = math.acos(np.clip(np.dot(e_vec, r_vec) / (e * np.linalg.norm(r_vec)), -1, 1))
        return nu if np.dot(r_vec, v_vec) >= 0 else 2 * math.pi - nu

    nu0 = true_anomaly(r0, v0)
    nu_i = 2 * math.pi - math.acos((p / radius - 1.0) / e)   # descending branch
    return (nu_i - nu0) % (2 * math.pi)


def test_ballistic_impact_matches_drag_free_kepler_range(vehicle):
    """No drag, point-mass gravity, non-rotating Earth: impact point = conic section."""
    mission = load_mission("drl")
    mission = mission.replace(recovery=mission.recovery.__class__(
        **{**mission.recovery.__dict__, "t_final_s": 700.0}))
    setup = build_setup(vehicle, mission, omega_radps=0.0, aero_on=False,
                        gravity_model="point-mass")
    # equatorial plane: the ellipsoid surface there is the circle |r| = a
    r0 = np.array([frames.WGS84_A_M + 60e3, 0.0, 0.0])
    v0 = np.array([700.0, 1500.0, 0.0])
    rec = fly(setup, (*r0, *v0, 1000.0), 200.0, burn_recovery=False,
              flip_end_theta=math.pi / 2)
    assert rec.outcome == "impact"
    r_end = rec.state[-1, :3]
    angle_sim = math.atan2(np.cross(r0, r_end)[2], np.dot(r0, r_end))
    angle_kepler = kepler_range_angle(r0, v0, frames.WGS84_A_M)
    # RK4 at 0.1 s and the Hermite-located impact: a millimetre of ground range
    assert abs(angle_sim - angle_kepler) * frames.WGS84_A_M < 1e-3
    assert np.linalg.norm(r_end) == pytest.approx(frames.WGS84_A_M, abs=1e-3)


def test_flip_pitch_is_constant_rate_and_holds_at_the_end():
    rate = math.radians(2.0)
    th = [flip_pitch(t, 10.0, 0.5, 2.5, rate) for t in np.arange(10.0, 20.0, 0.5)]
    np.testing.assert_allclose(np.diff(th), rate * 0.5, rtol=1e-12)
    assert flip_pitch(9.0, 10.0, 0.5, 2.5, rate) == 0.5
    assert flip_pitch(10.0 + flip_duration_s(0.5, 2.5, rate) + 1, 10.0, 0.5, 2.5, rate) == 2.5
    assert flip_pitch(11.0, 10.0, 2.5, 0.5, rate) == pytest.approx(2.5 - rate)  # downwards


def test_drl_flip_over_runs_at_the_configured_rate(drl):
    mission = load_mission("drl")
    tr = drl.trajectory
    t = tr.time_s
    t0 = mission.separation_s + mission.flip_delay_s
    sel = (t > t0 + 1) & (t < t0 + 20)
    rate = np.diff(tr["theta_rad"][sel]) / np.diff(t[sel])
    np.testing.assert_allclose(rate, mission.flip_rate_radps, rtol=1e-6)


def test_indicators_on_a_hand_checkable_trajectory(vehicle):
    """Synthetic four-point flight with round numbers."""
    m0 = vehicle.tanks.fuel_mass_kg + vehicle.tanks.oxidizer_mass_kg   # 92 250 kg
    mission = SimpleNamespace(name="drl", meco_s=110.0, separation_s=112.0,
                              landing_vz_max_mps=2.0, landing_vxy_max_mps=2.0,
                              landing_rxy_max_m=1.0)
    t = np.array([0.0, 110.0, 112.0, 200.0, 390.0])
    record = SimpleNamespace(t=t, events={"recovery_start": 300.0, "touchdown": 390.0},
                             outcome="touchdown", depleted=False)
    cols = {
        "propellant_kg": np.array([m0, 0.1 * m0, 0.1 * m0, 0.1 * m0, 0.05 * m0]),
        "q_pa": np.array([0.0, 50e3, 1e3, 0.0, 40e3]),
        "heat_flux_w_m2": np.array([0.0, 30e3, 5e3, 0.0, 80e3]),
        "altitude_m": np.array([0.0, 40e3, 45e3, 70e3, 0.0]),
        "mach": np.array([0.0, 4.0, 4.5, 5.0, 0.0]),
        "v_r_z_mps": np.array([0, 0, 0, 0, -1.5]), "v_r_x_mps": np.array([0, 0, 0, 0, 0.6]),
        "v_r_y_mps": np.array([0, 0, 0, 0, 0.8]), "r_r_x_m": np.array([0, 0, 0, 0, 0.3]),
        "r_r_y_m": np.array([0, 0, 0, 0, 0.4]),
    }
    ind = indicators(vehicle, mission, record, cols)
    assert ind["launch"]["propellant_burnt_pct"] == pytest.approx(90.0)
    assert ind["recovery"]["propellant_burnt_pct"] == pytest.approx(5.0)
    assert ind["recovery"]["propellant_margin_pct"] == pytest.approx(5.0)
    assert ind["launch"]["max_q_kpa"] == pytest.approx(50.0)
    assert ind["recovery"]["max_q_kpa"] == pytest.approx(40.0)
    assert ind["recovery"]["max_heat_flux_kw_m2"] == pytest.approx(80.0)
    assert ind["recovery"]["touchdown_vz_mps"] == pytest.approx(1.5)
    assert ind["recovery"]["touchdown_vxy_mps"] == pytest.approx(1.0)
    assert ind["recovery"]["touchdown_rxy_m"] == pytest.approx(0.5)
    assert ind["events"]["apogee_altitude_m"] == 70e3 and ind["events"]["apogee_mach"] == 5.0
    assert ind["landed"] is True
    cols["r_r_x_m"][-1] = 3.0                      # 3 m off the pad centre: not landed
    assert indicators(vehicle, mission, record, cols)["landed"] is False


def test_drl_lands_and_meets_the_launch_facts(drl):
    ind = drl.indicators
    assert ind["landed"]
    assert ind["launch"]["propellant_burnt_pct"] == pytest.approx(90.3, abs=0.1)
    assert ind["events"]["apogee_altitude_m"] == pytest.approx(74e3, rel=0.02)
    tr = drl.trajectory
    launch = tr.time_s <= 112.0
    assert np.degrees(tr["alpha_eff_rad"][launch & (tr.time_s > 1.0)].max()) < 5.0
    # the pad is the stage's un-propelled impact site: about 350 km downrange here
    assert 200e3 < drl.pad["downrange_from_launch_m"] < 500e3


@pytest.mark.slow
def test_recovery_plan_is_memoised_on_the_vehicle_content(vehicle, drl):
    """The pad memo is keyed on what the vehicle is, not on a hash it carries: a dispersed
    dry mass (same input_hash) gets its own plan, whatever was computed first."""
    import dataclasses
    mission = load_mission("drl")
    nominal = recovery_pad(vehicle, mission, STORE)
    heavy = dataclasses.replace(vehicle, dry=dataclasses.replace(
        vehicle.dry, mass_kg=vehicle.dry.mass_kg + 300.0))
    assert getattr(heavy, "input_hash", None) == getattr(vehicle, "input_hash", None)
    fresh = Store()
    first_heavy = recovery_pad(heavy, mission, fresh)
    assert recovery_pad(vehicle, mission, fresh) == nominal        # order does not matter
    assert first_heavy.pad != nominal.pad
    assert recovery_pad(heavy, mission, fresh) is first_heavy       # memoised
    assert recovery_pad(heavy, mission) == first_heavy              # no store: same value


@pytest.mark.slow
def test_rtls_lands_near_the_launch_site(vehicle):
    res = simulate_mission(vehicle, "rtls")
    assert res.indicators["landed"]
    # after the paper's boostback the stage comes down 4.5 km from the launch site; the
    # default (convex) law's pad is 4 km further back along the ground track, where it
    # reaches it base first (rtls.toml [pad] short_of_impact_m): 8.4 km
    assert res.pad["distance_from_launch_m"] < 10e3
    # the boostback (600 kN for 30 s) alone burns 7.05 % of the propellant (Eq. 26)
    assert res.indicators["recovery"]["propellant_burnt_pct"] > 7.05


@pytest.mark.slow
@pytest.mark.parametrize("level", ["light", "moderate", "severe"])
def test_drl_lands_in_gusts(vehicle, level):
    res = simulate_mission(vehicle, "drl", wind=level, seed=7, store=STORE)
    assert res.indicators["landed"]
    assert np.any(res.trajectory["wind_north_mps"] != 0.0)


def test_retro_cone_is_the_euclidean_projection_onto_the_cone():
    from rlvstab.missions.guidance import retro_cone
    v_air = (100.0, 0.0, -100.0)                  # axis -v_air = (-1, 0, 1)/sqrt(2)
    axis = np.array([-1.0, 0.0, 1.0]) / math.sqrt(2)
    half = math.radians(30.0)
    inside = tuple(5.0 * axis)
    assert retro_cone(inside, v_air, half) == inside
    a = np.array([0.0, 0.0, 4.0])                 # 45 deg from the axis: 15 deg outside
    out = np.array(retro_cone(tuple(a), v_air, half))
    ang = math.acos(out @ axis / np.linalg.norm(out))
    assert ang == pytest.approx(half)
    assert np.linalg.norm(out) == pytest.approx(4.0 * math.cos(math.radians(15.0)))
    # the projection is the closest point of the cone: a - out is normal to out
    assert (a - out) @ out == pytest.approx(0.0, abs=1e-9)
    assert np.linalg.norm(retro_cone(tuple(-a), v_air, half)) < 1e-6   # far outside: ~0
    assert retro_cone(tuple(a), (1.0, 0.0, -1.0), half) == tuple(a)     # slow: free
