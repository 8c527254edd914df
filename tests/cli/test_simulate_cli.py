"""``rlvstab simulate``: JSON shape and one-line errors for bad input (exit code 2)."""

import json
import subprocess
import sys

import pytest

from rlvstab.missions.config import load_mission

KEYS = {
    "top": {"mission", "guidance", "attitude", "wind", "seed", "landed", "launch", "recovery",
            "events"},
    "launch": {"propellant_burnt_pct", "max_q_kpa", "max_heat_flux_kw_m2"},
    "recovery": {"propellant_burnt_pct", "max_q_kpa", "max_heat_flux_kw_m2",
                 "touchdown_vz_mps", "touchdown_vxy_mps", "touchdown_rxy_m",
                 "propellant_margin_pct"},
    "events": {"meco_s", "separation_s", "separation_altitude_m", "apogee_s",
               "apogee_altitude_m", "apogee_mach", "reignition_s", "touchdown_s"},
}


#: A private mission cache for this module (tests/cli/conftest.py).
pytestmark = pytest.mark.usefixtures("module_cache")


def run(*args):
    return subprocess.run([sys.executable, "-m", "rlvstab", "simulate", *args],
                          capture_output=True, text=True)


def test_json_has_exactly_the_documented_shape(tmp_path):
    out = tmp_path / "drl.json"
    proc = run("--mission", "drl", "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "rlvstab DRL" in proc.stdout and "90.30" in proc.stdout
    doc = json.loads(out.read_text())
    assert set(doc) == KEYS["top"]
    for k in ("launch", "recovery", "events"):
        assert set(doc[k]) == KEYS[k]
    assert doc["mission"] == "drl" and doc["attitude"] == "perfect" and doc["wind"] == "none"
    assert doc["landed"] is True and doc["seed"] is None


def _mission_file(tmp_path, **edits):
    src = load_mission("drl").source
    text = open(src).read()
    ascent = (load_mission("drl").ascent.source)
    text = text.replace('profile = "../ascent/ascent_profile.csv"', f'profile = "{ascent}"')
    for old, new in edits.items():
        assert old in text
        text = text.replace(old, new)
    p = tmp_path / "m.toml"
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize("edit, needle", [
    ({"t_final_s = 390.0": "t_final_s = -5.0"}, "t_final_s"),
    ({"ignition_altitude_m = 25000.0": "ignition_altitude_m = 150000.0"}, "apogee"),
    ({'mode = "reachable"': 'mode = "fixed"\nlatitude_deg = 30.0\nlongitude_deg = -52.8'},
     "km from where the stage comes down"),
    ({"dt_s = 0.1": "dt_s = -0.1"}, "dt_s"),
    ({"[landing]": "[landing]\nbogus = 1"}, "unknown key"),
])
def test_bad_mission_files_give_one_line_and_exit_2(tmp_path, edit, needle):
    proc = run("--mission", _mission_file(tmp_path, **edit))
    assert proc.returncode == 2
    assert needle in proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and "Traceback" not in proc.stderr


def test_unknown_mission_and_wind_are_rejected():
    proc = run("--mission", "mars")
    assert proc.returncode == 2 and "unknown mission 'mars'" in proc.stderr
    proc = run("--wind", "hurricane")
    assert proc.returncode == 2 and "hurricane" in proc.stderr


def test_seed_without_wind_warns_in_one_line_and_is_dropped(tmp_path):
    out = tmp_path / "drl.json"
    proc = run("--seed", "3", "--wind", "none", "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    warnings = [ln for ln in proc.stderr.splitlines() if "warning" in ln]
    assert warnings == ["rlvstab simulate: warning: --seed 3 is unused with --wind none "
                        "(no gusts to draw)"]
    assert json.loads(out.read_text())["seed"] is None


def test_negative_seed_names_the_flag():
    proc = run("--seed", "-1", "--wind", "severe")
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip() == "rlvstab simulate: error: --seed: must be an integer >= 0, got -1"
