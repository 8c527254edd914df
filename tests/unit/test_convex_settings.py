"""The convex law's rate bounds in the mission file (``[recovery.convex]``).

``turn_rate_deg_s`` and ``thrust_rate_kn_s`` are read in SI, validated like the other
keys (one line naming the file, the dotted key, the value and what is allowed) and reach
both the plans (:class:`~rlvstab.guidance.convex.DescentSpec`) and the follower, which
reads them from the same spec.
"""

from __future__ import annotations

import math

import pytest
from fixtures.mission_files import assert_one_line_error
from fixtures.mission_files import edited_drl_file as _mission_file

from rlvstab.missions.config import load_mission


@pytest.mark.parametrize("old, new, key, allowed", [
    ("turn_rate_deg_s = 10.0", "turn_rate_deg_s = 0", "recovery.convex.turn_rate_deg_s",
     "a finite number in (0, 180] deg/s"),
    ("turn_rate_deg_s = 10.0", "turn_rate_deg_s = -5", "recovery.convex.turn_rate_deg_s",
     "(0, 180] deg/s"),
    ("turn_rate_deg_s = 10.0", 'turn_rate_deg_s = "fast"',
     "recovery.convex.turn_rate_deg_s", "a finite number"),
    ("thrust_rate_kn_s = 400.0", "thrust_rate_kn_s = 0.0",
     "recovery.convex.thrust_rate_kn_s", "a finite number in (0, 100000] kN/s"),
    ("thrust_rate_kn_s = 400.0", "thrust_rate_kn_s = inf",
     "recovery.convex.thrust_rate_kn_s", "is not finite"),
])
def test_a_bad_rate_bound_is_one_line_naming_the_key(tmp_path, old, new, key, allowed):
    assert_one_line_error(_mission_file(tmp_path, **{old: new}), key, allowed)


def test_rate_bounds_are_read_in_si_and_reach_plans_and_follower(tmp_path):
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions.guidance import RECOVERY_LAWS
    from rlvstab.missions.runner import build_setup
    m = load_mission(_mission_file(tmp_path, **{
        "turn_rate_deg_s = 10.0": "turn_rate_deg_s = 5",
        "thrust_rate_kn_s = 400.0": "thrust_rate_kn_s = 250"}))
    c = m.recovery.convex
    assert (c.turn_rate_rad_s, c.thrust_rate_nps) == (math.radians(5.0), 250e3)
    drl = load_mission("drl").recovery.convex
    assert (drl.turn_rate_rad_s, drl.thrust_rate_nps) == (math.radians(10.0), 400e3)
    law = RECOVERY_LAWS[m.recovery.guidance](build_setup(load_vehicle(), m), m.recovery)
    assert law.spec.turn_rate_max_radps == math.radians(5.0)
    assert law.spec.thrust_rate_max_nps == 250e3
    assert law.socp.spec is law.spec          # the follower reads the bounds from here


@pytest.mark.parametrize("key, new, allowed", [
    ("flare_height_m", "flare_height_m = -1.0", "[0, 500] m"),
    ("flare_height_m", "flare_height_m = 600.0", "[0, 500] m"),
    ("flare_tilt_deg", "flare_tilt_deg = 30", "[0, 25] deg"),
    ("flare_turn_rate_deg_s", "flare_turn_rate_deg_s = 0", "(0, 180] deg/s"),
    ("flare_turn_rate_height_m", "flare_turn_rate_height_m = -5.0", "[0, 500] m"),
    ("shaper_air_frame_q_kpa", "shaper_air_frame_q_kpa = -1", "[0, 1000] kPa"),
    ("shaper_air_frame_tau_s", "shaper_air_frame_tau_s = 100", "[0, 60] s"),
    ("trim_feedforward_q_full_kpa", "trim_feedforward_q_full_kpa = 0.5",
     "0 (off) or (1, 1000] kPa"),
    ("trim_feedforward_q_min_kpa", "trim_feedforward_q_min_kpa = -1", "[0, 1000] kPa"),
    ("start_max_iter", "start_max_iter = 0", "[1, 100]"),
    ("descent_base_first_q_kpa", 'descent_base_first_q_kpa = "low"', "a finite number"),
])
def test_a_bad_flare_setting_is_one_line_naming_the_key(tmp_path, key, new, allowed):
    line = next(ln for ln in open(load_mission("drl").source).read().splitlines()
                if ln.startswith(key + " "))
    assert_one_line_error(_mission_file(tmp_path, **{line: new}), f"recovery.convex.{key}",
                          allowed)


def test_the_flare_is_read_in_si_and_reaches_the_follower(tmp_path):
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions.guidance import RECOVERY_LAWS
    from rlvstab.missions.runner import build_setup
    src = open(load_mission("drl").source).read().splitlines()
    h_line = next(ln for ln in src if ln.startswith("flare_height_m"))
    t_line = next(ln for ln in src if ln.startswith("flare_tilt_deg"))
    g_line = next(ln for ln in src if ln.startswith("guidance ="))
    r_line = next(ln for ln in src if ln.startswith("flare_turn_rate_deg_s"))
    m = load_mission(_mission_file(tmp_path, **{
        g_line: 'guidance = "convex"', h_line: "flare_height_m = 35",
        t_line: "flare_tilt_deg = 2", r_line: "flare_turn_rate_deg_s = 4"}))
    c = m.recovery.convex
    assert (c.flare_height_m, c.flare_tilt_rad) == (35.0, math.radians(2.0))
    assert c.flare_turn_rate_rad_s == math.radians(4.0)
    # absent: the flare keeps the command's turn-rate bound
    assert load_mission(_mission_file(tmp_path, **{r_line: ""})).recovery.convex \
        .flare_turn_rate_rad_s == math.inf
    setup = build_setup(load_vehicle(), m)
    # perfect attitude: no flare (it would only take horizontal authority away)
    assert RECOVERY_LAWS[m.recovery.guidance](setup, m.recovery).settings.flare_height_m == 0
    setup.attitude = "closed-loop"          # as simulate_closed_loop marks its setup
    law = RECOVERY_LAWS[m.recovery.guidance](setup, m.recovery)
    assert law.settings.flare_height_m == 35.0
    assert law.settings.flare_tilt_rad == math.radians(2.0)
    assert law.settings.flare_turn_rate_radps == math.radians(4.0)
    # the height the turn-rate bound closes below: the file's, or the flare height absent
    assert law.settings.flare_turn_rate_height_m == c.flare_turn_rate_height_m is not None
    hr_line = next(ln for ln in src if ln.startswith("flare_turn_rate_height_m"))
    m2 = load_mission(_mission_file(tmp_path, **{hr_line: ""}))
    assert m2.recovery.convex.flare_turn_rate_height_m is None
    law2 = RECOVERY_LAWS[m2.recovery.guidance](setup, m2.recovery)
    assert law2.settings.flare_turn_rate_height_m is None


@pytest.mark.parametrize("key, new, allowed", [
    ("corridor_height_m", "corridor_height_m = -10.0", "[0, 5000] m"),
    ("corridor_radius_m", "corridor_radius_m = -1", "[0, 1000] m"),
    ("corridor_half_angle_deg", "corridor_half_angle_deg = 90", "[0, 90) deg"),
    ("corridor_half_angle_deg", 'corridor_half_angle_deg = "steep"', "a finite number"),
])
def test_a_bad_corridor_setting_is_one_line_naming_the_key(tmp_path, key, new, allowed):
    line = next(ln for ln in open(load_mission("drl").source).read().splitlines()
                if ln.startswith(key + " "))
    assert_one_line_error(_mission_file(tmp_path, **{line: new}), f"recovery.convex.{key}",
                          allowed)


def test_a_bad_corridor_speed_is_one_line_naming_the_key(tmp_path):
    line = next(ln for ln in open(load_mission("drl").source).read().splitlines()
                if ln.startswith("# corridor_speed_mps"))
    assert_one_line_error(_mission_file(tmp_path, **{line: "corridor_speed_mps = 0"}),
                          "recovery.convex.corridor_speed_mps", "(0, 1000] m/s")


def test_the_corridor_is_read_in_si_and_reaches_the_plans(tmp_path):
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions.guidance import RECOVERY_LAWS
    from rlvstab.missions.runner import build_setup
    src = open(load_mission("drl").source).read().splitlines()
    g_line = next(ln for ln in src if ln.startswith("guidance ="))
    a_line = next(ln for ln in src if ln.startswith("corridor_half_angle_deg"))
    v_line = next(ln for ln in src if ln.startswith("# corridor_speed_mps"))
    m = load_mission(_mission_file(tmp_path, **{
        g_line: 'guidance = "convex"', a_line: "corridor_half_angle_deg = 6",
        v_line: "corridor_speed_mps = 2.5"}))
    c = m.recovery.convex
    assert c.corridor_half_angle_rad == math.radians(6.0) and c.corridor_speed_mps == 2.5
    drl = load_mission("drl").recovery.convex
    assert (drl.corridor_height_m, drl.corridor_radius_m) == (200.0, 1.0)
    assert drl.corridor_speed_mps == math.inf                  # absent: no speed bound
    setup = build_setup(load_vehicle(), m)
    # perfect attitude: no corridor (23 of 23 land without; docs/convex-guidance.md)
    law = RECOVERY_LAWS[m.recovery.guidance](setup, m.recovery)
    assert law.spec.corridor_height_m == 0.0 and law.socp.ic is None
    setup.attitude = "closed-loop"          # as simulate_closed_loop marks its setup
    law = RECOVERY_LAWS[m.recovery.guidance](setup, m.recovery)
    assert law.spec.corridor_height_m == 200.0
    assert law.spec.corridor_half_angle_rad == math.radians(6.0)
    assert law.spec.corridor_speed_mps == 2.5
    assert law.socp.ic is not None                  # the plans carry the corridor's slacks


@pytest.mark.parametrize("key, new, allowed", [
    ("wind_feedforward_height_m", "wind_feedforward_height_m = -5", "[0, 5000] m"),
    ("terminal_gain_floor_s", "terminal_gain_floor_s = 0", "(0, 60] s"),
    ("cone_margin_deg", "cone_margin_deg = -1", "[0, 90) deg"),
    ("cone_margin_deg", "cone_margin_deg = 20", "[0, 20) deg"),     # not below kappa
    ("air_relative_q_min_kpa", "air_relative_q_min_kpa = -0.5", "[0, 1000] kPa"),
    ("air_relative_q_full_kpa", "air_relative_q_full_kpa = 0.4", "0 (no fade) or (0.5, 1000]"),
])
def test_a_bad_closed_loop_follower_setting_is_one_line_naming_the_key(tmp_path, key, new,
                                                                        allowed):
    line = next(ln for ln in open(load_mission("drl").source).read().splitlines()
                if ln.startswith(key + " "))
    assert_one_line_error(_mission_file(tmp_path, **{line: new}), f"recovery.convex.{key}",
                          allowed)


@pytest.mark.parametrize("mission, margin_deg", [("drl", 5.0), ("rtls", 5.0)])
def test_the_closed_loop_follower_settings_reach_the_closed_loop_only(mission, margin_deg,
                                                                      tmp_path):
    """The wind feed-forward, the zero-effort gains' floor, the cone margin and the
    air-relative fade of the mission file are the closed loop's (``docs/convex-guidance.md``,
    "Gusts at the deck" and "Air-relative fade"; both files keep the command 5 deg inside
    the cone, the follower's default 3 deg); under perfect attitude the follower keeps its
    defaults, so those flights are unchanged."""
    from rlvstab.config.loader import load_vehicle
    from rlvstab.guidance.convex.follower import FollowerSettings
    from rlvstab.missions.guidance import RECOVERY_LAWS
    from rlvstab.missions.runner import build_setup
    m = load_mission(mission)
    c = m.recovery.convex
    assert (c.wind_feedforward_height_m, c.terminal_gain_floor_s) == (50.0, 4.5)
    margin = None if margin_deg is None else math.radians(margin_deg)
    assert c.cone_margin_rad == margin
    setup = build_setup(load_vehicle(), m)
    law = RECOVERY_LAWS[m.recovery.guidance](setup, m.recovery)
    assert law.settings == FollowerSettings()
    assert law.settings.terminal_gain_floor_s == 2.5
    setup.attitude = "closed-loop"          # as simulate_closed_loop marks its setup
    st = RECOVERY_LAWS[m.recovery.guidance](setup, m.recovery).settings
    assert (st.wind_feedforward_height_m, st.terminal_gain_floor_s) == (50.0, 4.5)
    assert st.cone_margin_rad == (FollowerSettings().cone_margin_rad if margin is None
                                  else margin)
    assert (st.air_relative_q_low_pa, st.air_relative_q_high_pa) == (500.0, 2000.0)
    assert st.inversion_prior_plan and c.inversion_prior_plan
    assert (c.air_relative_q_low_pa, c.air_relative_q_high_pa) == (500.0, 2000.0)
