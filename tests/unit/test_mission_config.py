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

from rlvstab.cli import main
from rlvstab.errors import ConfigError
from rlvstab.missions.config import MISSION_SPEC, load_ascent_profile, load_mission


def _mission_file(tmp_path, **edits) -> str:
    """A copy of the DRL mission (and its ascent table, same relative place), edited."""
    drl = load_mission("drl")
    shutil.copy(drl.ascent.source, tmp_path / "ascent.csv")
    text = Path(drl.source).read_text()
    text = re.sub(r'profile = "[^"]*"', 'profile = "ascent.csv"', text)
    for old, new in edits.items():
        assert old in text, old
        text = text.replace(old, new, 1)
    (tmp_path / "m.toml").write_text(text)
    return str(tmp_path / "m.toml")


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
    ('terminal_law = "ctv-drag"', 'terminal_law = "pid"', "recovery.terminal_law",
     "allowed: ctv, ctv-drag"),
    ("[landing]", "[landing]\nbogus = 1", "landing.bogus", "allowed: vz_max_mps"),
])
def test_bad_value_is_one_line_naming_file_key_value_and_allowed(tmp_path, old, new, key,
                                                                 allowed):
    path = _mission_file(tmp_path, **{old: new})
    with pytest.raises(ConfigError) as err:
        load_mission(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: {key}: ") and allowed in msg and "\n" not in msg
    assert err.value.key == key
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


@pytest.mark.parametrize("old, new, key", [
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
