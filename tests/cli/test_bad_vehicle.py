"""Malformed vehicle files give one clear stderr line (file + key), exit code 2, no traceback.

Each case edits the embedded default vehicle (with its aero-table paths made absolute) and
runs ``rlvstab vehicle --vehicle FILE``.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from rlvstab.cli import main
from rlvstab.config.loader import default_vehicle_path

DEFAULT = default_vehicle_path()
AERO_DIR = DEFAULT.parent.parent / "aero"


def _base_text() -> str:
    text = DEFAULT.read_text(encoding="utf-8")
    text = text.replace('"../aero/full_vehicle.csv"',
                        f'"{(AERO_DIR / "full_vehicle.csv").as_posix()}"')
    return text.replace('"../aero/first_stage.csv"',
                        f'"{(AERO_DIR / "first_stage.csv").as_posix()}"')


def _sub(text: str, key: str, new_line: str, section: str | None = None) -> str:
    """Replace the line ``key = ...`` (in ``section`` if given) with ``new_line``."""
    lines = text.splitlines()
    current = None
    for i, line in enumerate(lines):
        m = re.match(r"^\[(\w+)\]", line)
        if m:
            current = m.group(1)
        if re.match(rf"^{key}\s*=", line) and (section is None or current == section):
            lines[i] = new_line
            return "\n".join(lines) + "\n"
    raise AssertionError(f"key {key} not found")


def _bad_csv(tmp_path: Path) -> str:
    src = (AERO_DIR / "first_stage.csv").read_text().splitlines()
    cols = src[5].split(",")
    cols[2] = "nan"
    src[5] = ",".join(cols)
    p = tmp_path / "bad_first_stage.csv"
    p.write_text("\n".join(src) + "\n")
    return p.as_posix()


# (id, edit(text, tmp_path) -> text, substring expected in the error line)
CASES = [
    ("missing-key", lambda t, d: _sub(t, "isp_s", "", "engine"), "engine.isp_s"),
    ("wrong-type", lambda t, d: _sub(t, "isp_s", 'isp_s = "282"', "engine"), "engine.isp_s"),
    ("negative-mass", lambda t, d: _sub(t, "mass_kg", "mass_kg = -2750.0", "dry"),
     "dry.mass_kg"),
    ("nan", lambda t, d: _sub(t, "fuel_mass_kg", "fuel_mass_kg = nan", "tanks"),
     "tanks.fuel_mass_kg"),
    ("inf", lambda t, d: _sub(t, "thrust_n", "thrust_n = inf", "thrusters"),
     "thrusters.thrust_n"),
    ("bool-as-number", lambda t, d: _sub(t, "max_command", "max_command = true", "thrusters"),
     "thrusters.max_command"),
    ("unknown-key", lambda t, d: t.replace("[fins]\n", "[fins]\nspan_m = 1.0\n"),
     "fins.span_m"),
    ("unknown-section", lambda t, d: t + "\n[finz]\narea_m2 = 1.0\n", "finz"),
    ("tank-longer-than-stage",
     lambda t, d: _sub(t, "oxidizer_tank_depth_m", "oxidizer_tank_depth_m = 7.0", "tanks"),
     "tanks.oxidizer_tank_depth_m"),
    ("tanks-overlap",
     lambda t, d: _sub(t, "fuel_tank_depth_m", "fuel_tank_depth_m = 4.5", "tanks"),
     "tanks.oxidizer_tank_height_m"),
    ("tank-wider-than-body", lambda t, d: _sub(t, "radius_m", "radius_m = 1.6", "tanks"),
     "tanks.radius_m"),
    ("malformed-toml", lambda t, d: _sub(t, "isp_s", "isp_s = = 282", "engine"), "line"),
    ("thrust-min-above-max",
     lambda t, d: _sub(t, "thrust_min_n", "thrust_min_n = 900.0e3", "engine"),
     "engine.thrust_min_n"),
    ("latitude-100", lambda t, d: _sub(t, "latitude_deg", "latitude_deg = 100.0", "site"),
     "site.latitude_deg"),
    ("mass-ratio-inconsistent",
     lambda t, d: _sub(t, "oxidizer_fuel_mass_ratio", "oxidizer_fuel_mass_ratio = 3.0",
                       "engine"), "engine.oxidizer_fuel_mass_ratio"),
    ("bad-aero-path",
     lambda t, d: _sub(t, "full_vehicle_table", 'full_vehicle_table = "no/such/table.csv"',
                       "aero"), "aero.full_vehicle_table"),
    ("nan-in-aero-table",
     lambda t, d: _sub(t, "first_stage_table", f'first_stage_table = "{_bad_csv(d)}"', "aero"),
     "bad_first_stage.csv"),
    ("misspelt-section", lambda t, d: t.replace("[payload]", "[payload_x]"), "payload_x"),
    ("missing-section", lambda t, d: re.sub(r"\[payload\]\n(?:[^\[]*\n)", "", t),
     "missing section [payload]"),
]


@pytest.mark.parametrize("case_id,edit,expected", CASES, ids=[c[0] for c in CASES])
def test_bad_vehicle_one_line_exit_2(tmp_path, capsys, case_id, edit, expected):
    path = tmp_path / f"{case_id}.toml"
    path.write_text(edit(_base_text(), tmp_path), encoding="utf-8")
    code = main(["vehicle", "--vehicle", str(path)])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert lines[0].startswith("rlvstab vehicle: error: ")
    assert expected in lines[0], lines[0]
    # the file is named (the vehicle file, or the aero table it points to)
    assert str(path) in lines[0] or "bad_first_stage.csv" in lines[0]


def test_malformed_toml_names_line_and_column(tmp_path, capsys):
    path = tmp_path / "broken.toml"
    path.write_text(_sub(_base_text(), "isp_s", "isp_s = = 282", "engine"))
    assert main(["vehicle", "--vehicle", str(path)]) == 2
    err = capsys.readouterr().err
    lineno = next(i for i, line in enumerate(path.read_text().splitlines(), 1)
                  if line.startswith("isp_s = ="))
    assert f"line {lineno}" in err and "column" in err


def test_unknown_key_lists_allowed_keys(tmp_path, capsys):
    path = tmp_path / "typo.toml"
    path.write_text(_base_text().replace("thrust_max_n =", "thrust_mx_n ="))
    assert main(["vehicle", "--vehicle", str(path)]) == 2
    err = capsys.readouterr().err
    assert "engine.thrust_mx_n" in err and "allowed:" in err and "thrust_max_n" in err


def test_missing_vehicle_file(tmp_path, capsys):
    missing = tmp_path / "nope.toml"
    assert main(["vehicle", "--vehicle", str(missing)]) == 2
    err = capsys.readouterr().err
    assert str(missing) in err and "not found" in err and err.count("\n") == 1


def test_real_process_no_traceback(tmp_path):
    # End to end through the console entry point in a fresh interpreter.
    path = tmp_path / "neg.toml"
    path.write_text(_sub(_base_text(), "mass_kg", "mass_kg = -1.0", "payload"))
    proc = subprocess.run([sys.executable, "-m", "rlvstab", "vehicle", "--vehicle", str(path)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0
    assert "Traceback" not in proc.stderr
    assert "payload.mass_kg" in proc.stderr and str(path) in proc.stderr


def test_good_vehicle_prints_summary_and_json(tmp_path, capsys):
    import json

    path = tmp_path / "good.toml"
    path.write_text(_base_text())
    out_json = tmp_path / "vehicle.json"
    assert main(["vehicle", "--vehicle", str(path), "--json", str(out_json)]) == 0
    out = capsys.readouterr().out
    assert "lift-off" in out and "MECO" in out and "after separation" in out
    assert "138000.0" in out                       # lift-off mass, kg
    data = json.loads(out_json.read_text())
    mp = data["summary"]["mass_properties"]
    assert mp["lift-off"]["mass_kg"] == pytest.approx(138000.0)
    assert mp["after separation"]["mass_kg"] == pytest.approx(11698.25)
    assert data["vehicle"]["input_hash"] and data["vehicle"]["source"] == str(path)
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]  # atomic, cleaned


def test_json_that_cannot_be_written_is_one_line_before_the_summary(tmp_path, capsys):
    (tmp_path / "afile").write_text("x\n")
    code = main(["vehicle", "--json", str(tmp_path / "afile" / "v.json")])
    out, err = capsys.readouterr()
    assert code == 2 and "--json" in err and err.count("\n") == 1 and out == ""


def test_engine_line_names_the_recovery_throttle_and_the_ascent_peak(tmp_path, capsys):
    import json

    from rlvstab.missions import load_mission

    out_json = tmp_path / "v.json"
    assert main(["vehicle", "--json", str(out_json)]) == 0
    out = capsys.readouterr().out
    thrust = load_mission("drl").ascent.thrust_n
    assert "engine      recovery throttle range 10-800 kN (boostback 600 kN)" in out
    assert "engine      thrust" not in out
    assert (f"ascent (drl profile): {thrust[0] / 1e3:.0f} kN at lift-off, peak "
            f"{thrust.max() / 1e3:.0f} kN at t = ") in out
    assert thrust[0] > 2.2e6                       # the 2.2 MN lift-off, not 800 kN
    doc = json.loads(out_json.read_text())["ascent_thrust"]
    assert doc["peak_thrust_n"] == thrust.max() and doc["lift_off_thrust_n"] == thrust[0]
