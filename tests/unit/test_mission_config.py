"""Mission files through the one TOML validator: ranges on every number (issue 11).

Each bad value gives one line naming the file, the dotted key, the value and what is
allowed (``rlvstab.errors.ConfigError``, exit code 2 on the command line).
"""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import pytest
from fixtures.mission_files import assert_one_line_error
from fixtures.mission_files import edited_drl_file as _mission_file

from rlvstab.cli import main
from rlvstab.errors import ConfigError
from rlvstab.missions.config import MISSION_SPEC, load_ascent_profile, load_mission


@pytest.mark.parametrize("old, new, key, allowed", [
    ("k_r = 6.0", "k_r = 0.0", "recovery.k_r", "a finite number in (0, 100]"),
    ("k_r = 6.0", "k_r = -6.0", "recovery.k_r", "a finite number in (0, 100]"),
    ("k_v = -2.0", "k_v = 0.0", "recovery.k_v", "a finite number in [-100, 0)"),
    ("k_v = -2.0", "k_v = 2.0", "recovery.k_v", "a finite number in [-100, 0)"),
    ("k_v = -2.0", "k_v = nan", "recovery.k_v", "is not finite"),
    ("t_final_s = 390.0", "t_final_s = 100.0", "recovery.t_final_s", "after separation"),
    ("t_final_s = 390.0", "t_final_s = 9000.0", "recovery.t_final_s", "(0, 5000] s"),
    ("t_final_s = 390.0", "t_final_s = inf", "recovery.t_final_s", "is not finite"),
    ("degree = 120", "degree = 12.5", "gravity.degree", "an integer in [0, 120]"),
    ("order = 120", "order = 121", "gravity.order", "[0, 120]"),
    ("separation_s = 112.0", "separation_s = 100.0", "timing.separation_s", "[110, 1000] s"),
    ('guidance = "convex"', 'guidance = "pid"', "recovery.guidance",
     "allowed: convex, ctv, ctv-drag"),
    ('guidance = "convex"', 'terminal_law = "pid"', "recovery.terminal_law",
     "allowed: convex, ctv, ctv-drag"),
    ('guidance = "convex"', 'guidance = "ctv"\nterminal_law = "convex"',
     "recovery.terminal_law", "the same law as recovery.guidance (ctv)"),
    ("cone_deg = 20.0", "cone_deg = 0.0", "recovery.convex.cone_deg",
     "a finite number in (0, 90) deg"),
    ("cone_deg = 20.0", "cone_deg = 90.0", "recovery.convex.cone_deg",
     "a finite number in (0, 90) deg"),
    ("cone_deg = 20.0", "cone_deg = -5", "recovery.convex.cone_deg", "(0, 90) deg"),
    ("n_nodes = 40", "n_nodes = 40.5", "recovery.convex.n_nodes", "an integer in [5, 400]"),
    ("solver_tolerance = 1e-6", "solver_tolerance = 0.0", "recovery.convex.solver_tolerance",
     "a finite number in (0, 0.01)"),
    ("solver_tolerance = 1e-6", "solver_tolerance = 0.1", "recovery.convex.solver_tolerance",
     "a finite number in (0, 0.01)"),
    ("t_flight_max_s = 120.0", "t_flight_max_s = 30.0", "recovery.convex.t_flight_max_s",
     "(40, 1000] s"),
    ("# q_max_kpa = 45.0", "q_max_kpa = 0", "recovery.convex.q_max_kpa", "(0, 1000] kPa"),
    ("lift = true", "lift = 1", "recovery.convex.lift", "true or false"),
    ("scan_to_m = 14000.0", "scan_to_m = 3000.0", "pad.scan_to_m", "[5000, 100000] m"),
    ("drag_dispersion = 0.1", "drag_dispersion = 0.5", "pad.drag_dispersion", "[0, 0.5)"),
    ('mode = "reachable"', 'mode = "downrange"', "pad.mode",
     "allowed: ballistic, reachable, fixed"),
    ("lift = true", "lift = true\nkappa_deg = 5", "recovery.convex.kappa_deg",
     "allowed: cone_deg, pointing_speed_mps"),
    ("[landing]", "[landing]\nbogus = 1", "landing.bogus", "allowed: vz_max_mps"),
])
def test_bad_value_is_one_line_naming_file_key_value_and_allowed(tmp_path, old, new, key,
                                                                 allowed):
    msg = assert_one_line_error(_mission_file(tmp_path, **{old: new}), key, allowed)
    assert "allowed: " in msg


def test_gains_are_checked_and_defaulted_in_one_place(tmp_path):
    rec = {f.key: f for f in MISSION_SPEC["recovery"]}
    assert (rec["k_r"].default, rec["k_v"].default) == (6.0, -2.0)   # Eq. (47), energy-optimal
    path = _mission_file(tmp_path, **{"k_r = 6.0": "# k_r", "k_v = -2.0": "# k_v"})
    m = load_mission(path)
    assert (m.recovery.k_r, m.recovery.k_v) == (6.0, -2.0)


def test_degrees_are_converted_once_at_load(tmp_path):
    m = load_mission(_mission_file(tmp_path, **{"rate_deg_s = 1.0": "rate_deg_s = 2.5",
                                                "retro_cone_deg = 0.0": "retro_cone_deg = 10"}))
    assert m.flip_rate_radps == math.radians(2.5)
    assert m.recovery.retro_cone_rad == math.radians(10.0)
    assert math.isnan(m.flip_end_theta_rad)                              # "auto"


def test_the_recovery_law_is_named_by_guidance_or_its_former_key(tmp_path):
    law = 'guidance = "convex"'
    assert load_mission("drl").recovery.guidance == "convex"
    for text in ('terminal_law = "ctv"', 'guidance = "ctv"\nterminal_law = "ctv"'):
        folder = tmp_path / str(len(text))
        folder.mkdir()
        m = load_mission(_mission_file(folder, **{law: text}))
        assert m.recovery.guidance == m.recovery.terminal_law == "ctv"


def test_convex_settings_are_read_in_si_and_reach_the_law(tmp_path):
    pytest.importorskip("cvxpy")
    from rlvstab.config.loader import load_vehicle
    from rlvstab.guidance.convex import DescentSpec
    from rlvstab.missions.guidance import RECOVERY_LAWS
    from rlvstab.missions.runner import build_setup
    m = load_mission(_mission_file(tmp_path, **{
        "cone_deg = 20.0": "cone_deg = 12.5",
        "# q_max_kpa = 45.0": "q_max_kpa = 45", "n_nodes = 40": "n_nodes = 30",
        "t_flight_min_s = 40.0": "t_flight_min_s = 50",
        "solver_tolerance = 1e-6": "solver_tolerance = 2e-7"}))
    c = m.recovery.convex
    assert (c.cone_rad, c.q_max_pa, c.n_nodes) == (math.radians(12.5), 45e3, 30)
    assert load_mission("drl").recovery.convex.solver_tolerance == 1e-6
    assert load_mission("drl").recovery.convex.q_max_pa == math.inf      # absent: none
    vehicle = load_vehicle()
    law = RECOVERY_LAWS[m.recovery.guidance](build_setup(vehicle, m), m.recovery)
    assert law.spec.pointing_half_angle_rad == math.radians(12.5)
    assert law.spec.q_max_pa == 45e3 and law.socp.n == 30
    assert law.t_bounds_s == (50.0, 120.0)
    st = law.socp.settings                          # Clarabel's, all three tolerances
    assert st.tol_gap_abs == st.tol_gap_rel == st.tol_feas == 2e-7
    # the vehicle's throttle range, not the file's
    assert (law.spec.thrust_min_n, law.spec.thrust_max_n) == (
        vehicle.engine.thrust_min_n, vehicle.engine.thrust_max_n)
    # every [recovery.convex] default is the descent problem's, but for the touchdown rate,
    # the approach speed (2 m/s: docs/convex-guidance.md, "Terminal flare and approach") and
    # the terminal corridor (200 m, 5 deg: "Terminal corridor"; the problem's default: none)
    spec = DescentSpec(isp_s=1.0, thrust_min_n=1.0, thrust_max_n=2.0, dry_mass_kg=1.0,
                       s_ref_m2=1.0)
    defaults = load_mission("drl").recovery.convex.spec_overrides()
    assert {k: v for k, v in defaults.items() if getattr(spec, k) != v} == {
        "touchdown_speed_mps": 1.0, "approach_speed_mps": 2.0, "corridor_height_m": 200.0}


def test_a_planned_thrust_below_the_engine_floor_names_the_mission_key(tmp_path):
    pytest.importorskip("cvxpy")
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions.guidance import RECOVERY_LAWS
    from rlvstab.missions.runner import build_setup
    path = _mission_file(tmp_path, **{"thrust_plan_fraction = 0.8":
                                      "thrust_plan_fraction = 0.01"})
    m = load_mission(path)
    with pytest.raises(ConfigError) as err:
        RECOVERY_LAWS["convex"](build_setup(load_vehicle(), m), m.recovery)
    msg = str(err.value)
    assert msg.startswith(f"{path}: recovery.convex.thrust_plan_fraction: value 0.01 ")
    assert "throttle range" in msg and "; allowed: " in msg and "\n" not in msg


def test_a_recovery_throttle_range_that_is_empty_exits_2(tmp_path, capsys):
    from rlvstab.config.loader import load_vehicle
    src = Path(load_vehicle().source)
    text = src.read_text()
    bad = re.sub(r"(?m)^thrust_min_n\s*=.*$", "thrust_min_n = 900000.0", text, count=1)
    assert bad != text
    bad = bad.replace('"../aero/', f'"{src.parent.parent / "aero"}/')
    (tmp_path / "v.toml").write_text(bad)
    rc = main(["simulate", "--vehicle", str(tmp_path / "v.toml")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "\n" not in err and "engine.thrust_min_n" in err
    assert "must be < thrust_max_n" in err


@pytest.mark.parametrize("old, new, key", [
    ("cone_deg = 20.0", "cone_deg = 95.0", "recovery.convex.cone_deg"),
    ('guidance = "convex"', 'guidance = "zem"', "recovery.guidance"),
    ("k_r = 6.0", "k_r = 0.0", "recovery.k_r"),
    ("k_v = -2.0", "k_v = nan", "recovery.k_v"),
    ("t_final_s = 390.0", "t_final_s = 50.0", "recovery.t_final_s"),
])
def test_cli_prints_one_line_and_exits_2(tmp_path, capsys, old, new, key):
    rc = main(["simulate", "--mission", _mission_file(tmp_path, **{old: new})])
    err = capsys.readouterr().err
    assert rc == 2 and key in err and err.strip().count("\n") == 0, err


@pytest.mark.parametrize("row, key", [("200.0,91.0,0.0,-5.0", "thrust_n"),
                                      ("0.0,91.0,0.0,900000.0", "t_s"),
                                      ("200.0,nan,0.0,900000.0", "theta_deg")])
def test_bad_ascent_table_names_file_column_and_allowed(tmp_path, row, key):
    src = load_mission("drl").ascent.source
    lines = Path(src).read_text().splitlines()
    bad = tmp_path / "ascent.csv"
    bad.write_text("\n".join(lines + [row]) + "\n")
    with pytest.raises(ConfigError) as err:
        load_ascent_profile(bad)
    msg = str(err.value)
    assert msg.startswith(f"{bad}: {key}: ") and "; allowed: " in msg and "\n" not in msg


def _copy_of_drl(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    copy = folder / "my.toml"
    shutil.copy(load_mission("drl").source, copy)
    return copy


def test_a_copied_mission_uses_the_packaged_data_it_does_not_ship_and_says_so(tmp_path):
    drl = load_mission("drl")
    copy = _copy_of_drl(tmp_path / "elsewhere")
    m = load_mission(str(copy))
    assert m.ascent.source == drl.ascent.source
    assert (m.ascent.thrust_n == drl.ascent.thrust_n).all()
    assert m.source == str(copy) and drl.notes == ()
    assert len(m.notes) == 1 and "ascent.profile" in m.notes[0]
    assert "is not beside" in m.notes[0] and drl.ascent.source in m.notes[0]


def test_a_data_file_shipped_beside_the_copy_wins(tmp_path):
    copy = _copy_of_drl(tmp_path / "missions")
    (tmp_path / "ascent").mkdir()
    mine = tmp_path / "ascent" / "ascent_profile.csv"
    shutil.copy(load_mission("drl").ascent.source, mine)
    m = load_mission(str(copy))
    assert m.ascent.source == str(mine.resolve()) and m.notes == ()


def test_a_data_file_found_nowhere_says_how_to_fix_it(tmp_path, capsys):
    copy = _copy_of_drl(tmp_path)
    copy.write_text(re.sub(r'profile = "[^"]*"', 'profile = "mine.csv"', copy.read_text()))
    assert main(["simulate", "--mission", str(copy)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"{copy}: ascent.profile: file 'mine.csv' not found" in err
    assert "copy it beside the mission file or give an absolute path" in err


def test_simulate_flies_a_copy_passed_as_mission(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("RLVSTAB_CACHE", "off")
    copy = _copy_of_drl(tmp_path / "elsewhere")
    assert main(["simulate", "--mission", str(copy)]) == 0
    out, err = capsys.readouterr()
    assert "rlvstab DRL" in out
    assert err.startswith("rlvstab simulate: note: ascent.profile = '../ascent/")
