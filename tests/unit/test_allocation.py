"""Control allocation, Eqs. (51), (54)-(55), Table 3 modes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlvstab.control import allocation as al
from rlvstab.control.allocation import AllocationConfig, Mode
from rlvstab.errors import ConfigError

CFG = AllocationConfig()
D = math.radians


def _moment(a, mu_c, mu_f, mu_t):
    return al.control_moment(mu_c, mu_f, mu_t, a.beta_tvc_rad, a.beta_fin_rad, a.beta_thr)


def test_tvc_mode_unsaturated_inverts_eq51():
    a = al.allocate(-0.5, Mode.TVC, mu_c=2.0, mu_f=0.3, mu_t=0.01)
    assert a.beta_tvc_rad == pytest.approx(0.25) and a.beta_fin_rad == 0 and a.beta_thr == 0
    assert _moment(a, 2.0, 0.3, 0.01) == pytest.approx(-0.5) and a.unallocated == 0


def test_saturation_hands_exact_remainder_to_secondary():
    # fins primary (35 deg), TVC secondary: m = 3 needs 3/mu_f rad of fin > 35 deg
    mu_c, mu_f, mu_t = 1.5, -2.0, 0.02
    m = 3.0
    a = al.allocate(m, Mode.FINS_TVC, mu_c, mu_f, mu_t)
    assert a.beta_fin_rad == pytest.approx(D(35.0))  # sgn(-m/mu_f) = +
    assert a.beta_tvc_rad == pytest.approx(-(m + mu_f * D(35.0)) / mu_c, rel=1e-15)
    assert _moment(a, mu_c, mu_f, mu_t) == pytest.approx(m, rel=1e-15)
    assert a.unallocated == pytest.approx(0.0, abs=1e-15)


@settings(max_examples=200, deadline=None)
@given(m=st.floats(-50, 50), mode=st.sampled_from([Mode.FINS_THRUSTERS, Mode.FINS_TVC,
                                                    Mode.TVC_FINS]),
       mu_c=st.floats(0.05, 20), mu_f=st.floats(-20, 20).filter(lambda x: abs(x) > 1e-3),
       mu_t=st.floats(0.001, 0.1))
def test_two_effector_modes_always_produce_the_command(m, mode, mu_c, mu_f, mu_t):
    a = al.allocate(m, mode, mu_c, mu_f, mu_t)
    assert _moment(a, mu_c, mu_f, mu_t) == pytest.approx(m, rel=1e-9, abs=1e-12)
    prim = al.MODE_EFFECTORS[mode][0]
    b1 = {"tvc": a.beta_tvc_rad, "fin": a.beta_fin_rad, "thr": a.beta_thr}[prim]
    assert abs(b1) <= CFG.primary_max(mode) * (1 + 1e-12)
    # vectorised version agrees
    v = al.allocate_array([m], [int(mode)], mu_c, mu_f, mu_t)
    assert v["beta_tvc_rad"][0] == pytest.approx(a.beta_tvc_rad, rel=1e-12, abs=1e-15)
    assert v["beta_fin_rad"][0] == pytest.approx(a.beta_fin_rad, rel=1e-12, abs=1e-15)
    assert v["beta_thr"][0] == pytest.approx(a.beta_thr, rel=1e-12, abs=1e-15)


def test_single_effector_modes_saturate_and_report_unallocated():
    a = al.allocate(-1.0, Mode.THRUSTERS, mu_c=0.0, mu_f=0.001, mu_t=0.05)
    assert a.beta_thr == 1.0 and a.beta_fin_rad == 0.0
    assert a.unallocated == pytest.approx(-1.0 + 0.05)
    o = al.allocate(2.0, Mode.OPEN_LOOP, 1.0, 1.0, 1.0)
    assert (o.beta_tvc_rad, o.beta_fin_rad, o.beta_thr, o.unallocated) == (0, 0, 0, 2.0)
    t = al.allocate(-10.0, Mode.TVC, mu_c=2.0, mu_f=0.0, mu_t=0.0)
    assert t.beta_tvc_rad == pytest.approx(D(15.0))
    h = al.allocate(1.0, Mode.TVC_FINS, mu_c=5.0, mu_f=-3.0, mu_t=0.0)
    assert h.beta_tvc_rad == pytest.approx(-D(3.0))
    assert h.beta_fin_rad == pytest.approx((1.0 - 5.0 * D(3.0)) / 3.0)


def test_no_primary_authority_goes_to_secondary_and_clip_option():
    a = al.allocate(0.4, Mode.FINS_TVC, mu_c=2.0, mu_f=0.0, mu_t=0.0)
    assert a.beta_fin_rad == 0.0 and a.beta_tvc_rad == pytest.approx(-0.2)
    cfg = AllocationConfig(clip_secondary=True)
    b = al.allocate(20.0, Mode.FINS_TVC, mu_c=2.0, mu_f=-1.0, mu_t=0.0, config=cfg)
    assert b.beta_tvc_rad == pytest.approx(-D(15.0))
    assert b.unallocated == pytest.approx(20.0 - D(35.0) - 2.0 * D(15.0))


def test_mode_sequence_follows_table3_with_hysteresis():
    t = np.arange(0.0, 390.0, 1.0)
    # synthetic |mu_f|: high after separation, drops in the exo-atmospheric arc (150-250 s),
    # chatters around the low threshold at ~150 s, recovers at re-entry
    mu_f = np.where(t < 150, 0.5, np.where(t < 250, 0.001, -3.0))
    mu_f[150:156] = [0.045, 0.055, 0.045, 0.055, 0.075, 0.045]
    thrust = np.where(t < 110, 2e6, 0.0)
    thrust[(t >= 288) & (t < 300)] = 600e3      # re-ignition: high thrust
    thrust[(t >= 300) & (t < 380)] = 190e3      # inside the hysteresis band: stays high
    thrust[(t >= 320) & (t < 380)] = 100e3      # low thrust
    thrust[t >= 380] = 350e3                    # landing burn end: high again
    modes = al.mode_sequence(t, mu_f, thrust, t_meco_s=110.0, t_separation_s=112.0)
    assert np.all(modes[t < 110] == Mode.TVC)
    assert np.all(modes[(t >= 110) & (t < 112)] == Mode.OPEN_LOOP)
    assert np.all(modes[(t >= 112) & (t < 150)] == Mode.FINS_THRUSTERS)
    # once dropped, chatter above mu_f_low (but below recover) does not bring fins back
    assert np.all(modes[(t >= 150) & (t < 250)] == Mode.THRUSTERS)
    assert np.all(modes[(t >= 250) & (t < 288)] == Mode.FINS_TVC)
    assert np.all(modes[(t >= 288) & (t < 320)] == Mode.TVC_FINS)
    assert np.all(modes[(t >= 320) & (t < 380)] == Mode.FINS_TVC)
    assert np.all(modes[t >= 380] == Mode.TVC_FINS)
    # one-way sequence: never back to modes 0-3 after reaching 4/5
    first_final = np.argmax(modes >= Mode.FINS_TVC)
    assert np.all(modes[first_final:] >= Mode.FINS_TVC)


def test_fins_hand_over_to_the_tvc_when_the_dynamic_pressure_vanishes():
    """Near touchdown, at a landing thrust below high_thrust_n, |mu_f| falls towards zero:
    the TVC becomes primary (mode 5) once the fins' moment at 35 deg is below the TVC's at
    3 deg, and the fins come back only above authority_hysteresis times it."""
    cfg = AllocationConfig()
    t = np.arange(112.0, 300.0, 1.0)
    mu_c = np.full(t.size, 2.0)                                # 1/s^2 at the landing thrust
    tvc = 2.0 * cfg.tvc_primary_high_thrust_rad
    fin = cfg.fin_primary_max_rad
    mu_f = np.where(t < 200.0, 0.0, -3.0)                    # exo arc: thrusters (mode 3)
    mu_f[t >= 270] = -0.9 * tvc / fin                        # fins weaker than the TVC
    mu_f[t >= 280] = -1.2 * tvc / fin                        # inside the hysteresis band
    mu_f[t >= 290] = -2.0 * tvc / fin                        # authority back
    thrust = np.full(t.size, 0.5 * cfg.high_thrust_n)       # low thrust throughout
    modes = al.mode_sequence(t, mu_f, thrust, t_meco_s=110.0, t_separation_s=112.0,
                             config=cfg, mu_c=mu_c)
    assert np.all(modes[(t >= 200) & (t < 270)] == Mode.FINS_TVC)
    assert np.all(modes[(t >= 270) & (t < 290)] == Mode.TVC_FINS)
    assert np.all(modes[t >= 290] == Mode.FINS_TVC)
    # without the TVC effectiveness the choice is Table 3's, on the thrust alone
    assert np.all(al.mode_sequence(t, mu_f, thrust, 110.0, 112.0, cfg)[t >= 200]
                  == Mode.FINS_TVC)

def test_config_from_toml_mapping():
    from rlvstab.config.allocation import load_allocation
    cfg = load_allocation({"fin_primary_max_deg": 30, "high_thrust_n": 5e5,
                           "mu_f_low_per_s2": 0.02, "mu_f_recover_per_s2": 0.03},
                          source="v.toml")
    assert cfg.fin_primary_max_rad == pytest.approx(D(30.0)) and cfg.high_thrust_n == 5e5
    assert AllocationConfig.from_mapping({"fin_primary_max_rad": D(30.0)}) == \
        load_allocation({"fin_primary_max_deg": 30})
    with pytest.raises(ConfigError, match="v.toml: control_allocation.fin_max_deg: value "
                                          "-1 out of range; allowed: a finite number in"):
        load_allocation({"fin_max_deg": -1}, source="v.toml")
    with pytest.raises(ConfigError, match="v.toml: control_allocation.bogus: unknown key"):
        load_allocation({"bogus": 1}, source="v.toml")
    with pytest.raises(ConfigError, match="v.toml: control_allocation.bogus: unknown key"):
        AllocationConfig.from_mapping({"bogus": 1}, source="v.toml")
    with pytest.raises(ConfigError, match="hysteresis"):
        AllocationConfig.from_mapping({"mu_f_low_per_s2": 0.1, "mu_f_recover_per_s2": 0.05})
    with pytest.raises(ConfigError, match=">= 0"):
        AllocationConfig(fin_primary_max_rad=-1.0)
    assert AllocationConfig.from_mapping(None) == AllocationConfig()


def test_allocate_channels_pitch_yaw_and_roll_damping():
    c = al.allocate_channels(m_pitch=-0.4, m_yaw=0.2, phi_dot_radps=0.01, mode=Mode.FINS_TVC,
                             mu_c=1.0, mu_f_pitch=-2.0, mu_f_yaw=2.0, mu_t=0.0)
    assert c.beta_fin_1_rad == c.beta_fin_2_rad == pytest.approx(-0.2)   # -m/mu_f, Eq. 54
    assert c.beta_fin_3_rad == pytest.approx(-0.1 + 0.001)               # Eq. (53)
    assert c.beta_fin_4_rad == pytest.approx(-0.1 - 0.001)
    assert c.beta_tvc_y_rad == 0.0 and c.unallocated_pitch == pytest.approx(0.0)
    o = al.allocate_channels(1.0, 1.0, 0.5, Mode.OPEN_LOOP, 1.0, 1.0, 1.0, 1.0)
    assert (o.beta_fin_3_rad, o.beta_fin_4_rad, o.unallocated_pitch) == (0.0, 0.0, 1.0)


def test_config_from_vehicle_takes_physical_limits_unless_overridden():
    from types import MappingProxyType, SimpleNamespace

    veh = SimpleNamespace(engine=SimpleNamespace(tvc_max_rad=D(8.0)),
                          fins=SimpleNamespace(max_deflection_rad=D(30.0)),
                          thrusters=SimpleNamespace(max_command=1.0), source="veh.toml",
                          options=MappingProxyType({"control_allocation":
                                                    {"fin_max_rad": D(25.0)}}))
    cfg = AllocationConfig.from_vehicle(veh)
    assert cfg.tvc_max_rad == pytest.approx(D(8.0))
    assert cfg.fin_max_rad == pytest.approx(D(25.0))          # section wins
    assert cfg.fin_primary_max_rad == pytest.approx(D(30.0))  # the vehicle's fin limit
    bad = SimpleNamespace(options={"control_allocation": {"nope": 1}}, source="veh.toml")
    with pytest.raises(ConfigError, match="veh.toml"):
        AllocationConfig.from_vehicle(bad)


def test_boostback_mode_between_separation_and_the_end_of_the_burn():
    """RTLS extension of Table 3: mode 6 (TVC primary, thrusters secondary) from the fast
    flip to the end of the boostback burn, then the Table-3 sequence from mode 2."""
    t = np.arange(100.0, 200.0, 0.5)
    mu_f = np.where(t < 170, 0.5, 0.001)
    modes = al.mode_sequence(t, mu_f, 0.0, t_meco_s=110.0, t_separation_s=112.0,
                             boostback_s=(115.0, 160.0))
    assert np.all(modes[(t >= 112) & (t < 115)] == Mode.FINS_THRUSTERS)
    assert np.all(modes[(t >= 115) & (t < 160)] == Mode.BOOSTBACK)
    assert np.all(modes[(t >= 160) & (t < 170)] == Mode.FINS_THRUSTERS)
    assert np.all(modes[t >= 170] == Mode.THRUSTERS)


def test_boostback_allocation_tvc_to_its_gimbal_limit_then_thrusters():
    cfg = al.AllocationConfig()
    mu_c, mu_t = 30.0, 0.02
    small = al.allocate(-1.0, Mode.BOOSTBACK, mu_c, mu_f=0.3, mu_t=mu_t, config=cfg)
    assert small.beta_tvc_rad == pytest.approx(1.0 / mu_c) and small.beta_thr == 0.0
    assert small.beta_fin_rad == 0.0
    m = -(mu_c * cfg.tvc_max_rad + 0.5 * mu_t)
    big = al.allocate(m, Mode.BOOSTBACK, mu_c, mu_f=0.3, mu_t=mu_t, config=cfg)
    assert big.beta_tvc_rad == pytest.approx(cfg.tvc_max_rad)
    assert big.beta_thr == pytest.approx(0.5) and abs(big.unallocated) < 1e-12
    # engine off (the flips): no TVC authority, the thrusters take the whole moment
    off = al.allocate(-0.01, Mode.BOOSTBACK, 0.0, mu_f=0.3, mu_t=mu_t, config=cfg)
    assert off.beta_tvc_rad == 0.0 and off.beta_thr == pytest.approx(0.5)


def test_mode5_below_high_thrust_gives_the_tvc_its_low_thrust_authority():
    """Near touchdown (mode 5 at a landing thrust, Q ~ 0.1 kPa) the fins' moment at 35 deg
    is below the TVC's at 3 deg: with Table 3's 3 deg the remainder drove the fins to their
    limit (Eq. 55) for a moment they cannot make; ``tvc_primary_low_thrust_rad`` gives the
    TVC its authority there instead.  At high thrust Table 3's 3 deg holds."""
    from rlvstab.config.loader import load_vehicle
    from rlvstab.control.closed_loop_law import ChannelAllocator
    cfg = AllocationConfig(tvc_primary_low_thrust_rad=D(15.0))
    mu_c, mu_f, mu_t = 4.0, -0.03, 0.02            # measured at 10 m (RTLS, 42 kN)
    m = -mu_c * D(8.0)                              # needs 8 deg of TVC
    high = al.allocate(m, Mode.TVC_FINS, mu_c, mu_f, mu_t, config=cfg)
    assert high.beta_tvc_rad == pytest.approx(D(3.0))
    assert abs(high.beta_fin_rad) > D(35.0)         # Eq. (55): the remainder, not a moment
    low = al.allocate(m, Mode.TVC_FINS, mu_c, mu_f, mu_t, config=cfg, low_thrust=True)
    assert low.beta_tvc_rad == pytest.approx(D(8.0)) and low.beta_fin_rad == 0.0
    assert _moment(low, mu_c, mu_f, mu_t) == pytest.approx(m, rel=1e-15)
    sat = al.allocate(-mu_c * D(20.0), Mode.TVC_FINS, mu_c, mu_f, mu_t, config=cfg,
                      low_thrust=True)
    assert sat.beta_tvc_rad == pytest.approx(D(15.0))
    # the other modes do not change with the thrust
    for mode in (Mode.FINS_TVC, Mode.TVC, Mode.BOOSTBACK):
        assert al.allocate(m, mode, mu_c, mu_f, mu_t, config=cfg, low_thrust=True) == \
            al.allocate(m, mode, mu_c, mu_f, mu_t, config=cfg)
    # the closed loop's allocator and the vectorised one agree with allocate
    ch = ChannelAllocator(cfg)
    for lt, ref in ((False, high), (True, low)):
        assert ch(m, int(Mode.TVC_FINS), mu_c, mu_f, mu_t, lt) == (
            ref.beta_tvc_rad, ref.beta_fin_rad, ref.beta_thr)
    v = al.allocate_array([m, m], [int(Mode.TVC_FINS)] * 2, mu_c, mu_f, mu_t, config=cfg,
                          thrust_n=[cfg.high_thrust_n, cfg.high_thrust_n - 1.0])
    assert v["beta_tvc_rad"].tolist() == pytest.approx([high.beta_tvc_rad, low.beta_tvc_rad])
    # default: Table 3's 3 deg (unchanged); the reference vehicle file sets its gimbal's 15
    assert AllocationConfig().primary_max(Mode.TVC_FINS, True) == pytest.approx(D(3.0))
    assert AllocationConfig.from_vehicle(load_vehicle()).tvc_primary_low_thrust_rad == \
        pytest.approx(D(15.0))
