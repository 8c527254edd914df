"""Vehicle configuration loader: defaults from the paper, units, hashing, optional sections."""

from __future__ import annotations

import dataclasses
import json
import math
import re
import shutil
from pathlib import Path

import pytest

import rlvstab
from rlvstab.config import OPTIONAL_SECTIONS, load_toml, load_vehicle
from rlvstab.config.loader import VEHICLE_SPEC, default_vehicle_path
from rlvstab.errors import ConfigError

DEFAULT = default_vehicle_path()
SOURCES = DEFAULT.parent.parent / "SOURCES.md"


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def test_public_entry_point_is_the_loader(vehicle):
    assert rlvstab.load_vehicle is load_vehicle
    assert rlvstab.load_vehicle().to_dict() == vehicle.to_dict()


def test_default_has_the_papers_values(vehicle):
    # Table 1
    assert vehicle.engine.isp_s == 282.0
    assert vehicle.engine.oxidizer_fuel_mass_ratio == 2.56
    assert vehicle.engine.oxidizer_fuel_density_ratio == 1.42
    assert (vehicle.tanks.fuel_mass_kg, vehicle.tanks.oxidizer_mass_kg) == (25913.0, 66337.0)
    # Sec. II.G
    t = vehicle.tanks
    assert (t.fuel_tank_height_m, t.oxidizer_tank_height_m) == (1.2, 5.4)
    assert (t.fuel_tank_depth_m, t.oxidizer_tank_depth_m, t.radius_m) == (3.30, 5.97, 1.4)
    # Table 2
    assert dataclasses.astuple(vehicle.dry) == (2750.0, 4.60, 3981.0, 40267.0)
    assert dataclasses.astuple(vehicle.payload) == (43000.0, 12.91, 44000.0, 3.0e6)
    # Secs. II.C, II.E, II.F, III.A
    assert (vehicle.fins.area_m2, vehicle.fins.c_fin_max) == (0.54, 6.0)
    assert vehicle.thrusters.thrust_n == 400.0
    assert vehicle.thrusters.x_thr_m == vehicle.fins.x_fin_m        # paper: x_thr = x_fin
    assert (vehicle.aero.r_ref_m, vehicle.aero.k_h) == (1.5, 1.74e-4)
    assert vehicle.engine.boostback_thrust_n == 600.0e3
    assert vehicle.aero.s_ref_m2 == pytest.approx(math.pi * 1.5 ** 2, rel=1e-5)


def test_degrees_become_radians(vehicle):
    s = vehicle.site
    assert s.latitude_rad == pytest.approx(math.radians(5.2), rel=1e-15)
    assert s.longitude_rad == pytest.approx(math.radians(-52.8), rel=1e-15)
    assert s.azimuth_rad == pytest.approx(math.radians(-0.02), rel=1e-15)
    assert vehicle.engine.tvc_max_rad == pytest.approx(math.radians(15.0))
    assert vehicle.fins.max_deflection_rad == pytest.approx(math.radians(35.0))


def test_geometry_is_consistent(vehicle):
    t, a = vehicle.tanks, vehicle.aero
    assert t.fuel_tank_top_m == pytest.approx(4.5)           # 1.2 + 3.30
    assert t.fuel_tank_top_m <= t.oxidizer_tank_height_m
    assert t.oxidizer_tank_top_m == pytest.approx(11.37)     # 5.4 + 5.97
    assert t.oxidizer_tank_top_m <= a.length_m
    assert t.radius_m < a.body_radius_m == pytest.approx(1.5, rel=1e-5)
    # Table 1 density ratio from the tanks: (66337/5.97)/(25913/3.30) = 11111.73/7852.42 = 1.415
    rho = (66337 / 5.97) / (25913 / 3.30)
    assert rho == pytest.approx(1.4151, abs=1e-4)
    assert abs(rho - vehicle.engine.oxidizer_fuel_density_ratio) < 0.01 * 1.42


def test_vehicle_is_frozen(vehicle):
    with pytest.raises(dataclasses.FrozenInstanceError):
        vehicle.engine.isp_s = 300.0
    with pytest.raises(TypeError):
        vehicle.options["x"] = {}


def test_aero_tables_loaded(vehicle):
    from rlvstab.vehicle.aerodynamics import AeroTable
    assert isinstance(vehicle.aero.full_vehicle, AeroTable)
    assert isinstance(vehicle.aero.first_stage, AeroTable)
    assert Path(vehicle.aero.first_stage_path).is_file()


def test_to_dict_is_json_and_summarises_tables(vehicle):
    d = json.loads(json.dumps(vehicle.to_dict()))
    assert d["engine"]["isp_s"] == 282.0
    assert d["site"]["latitude_rad"] == pytest.approx(math.radians(5.2))
    fs = d["aero"]["first_stage"]
    assert fs["alpha_deg_range"] == pytest.approx([0.0, 180.0])
    assert d["input_hash"] == vehicle.input_hash == vehicle.hash


def _copy_default(tmp_path: Path) -> Path:
    """Copy the default vehicle and its aero tables into tmp_path (same relative layout)."""
    (tmp_path / "vehicle").mkdir()
    shutil.copytree(DEFAULT.parent.parent / "aero", tmp_path / "aero")
    dst = tmp_path / "vehicle" / "v.toml"
    shutil.copy(DEFAULT, dst)
    return dst


def test_input_hash_tracks_every_input_file(tmp_path, vehicle):
    path = _copy_default(tmp_path)
    h0 = load_vehicle(path).input_hash
    assert h0 == vehicle.input_hash                 # same bytes -> same key
    assert re.fullmatch(r"[0-9a-f]{64}", h0)
    # a comment in the TOML changes the bytes, hence the key
    path.write_text(path.read_text() + "\n# edited\n")
    h1 = load_vehicle(path).input_hash
    assert h1 != h0
    # an aero-table change changes the key too
    table_before = load_vehicle(path).aero.first_stage
    csv = tmp_path / "aero" / "first_stage.csv"
    lines = csv.read_text().splitlines()
    cols = lines[1].split(",")
    cols[2] = "0.25"                                              # C_D at (0 deg, Mach 0)
    lines[1] = ",".join(cols)
    csv.write_text("\n".join(lines) + "\n")
    v2 = load_vehicle(path)
    assert v2.input_hash != h1
    assert v2.aero.first_stage.coefficients(0.0, 0.0)[0] != \
        table_before.coefficients(0.0, 0.0)[0]                     # new content parsed
    assert v2.aero.first_stage.coefficients(0.0, 0.0)[0] == pytest.approx(0.25)


def test_table_paths_are_relative_to_the_file_not_the_cwd(tmp_path, monkeypatch):
    _copy_default(tmp_path)
    monkeypatch.chdir(tmp_path / "aero")                  # somewhere else
    v = load_vehicle(Path("..") / "vehicle" / "v.toml")
    assert Path(v.aero.full_vehicle_path) == (tmp_path / "aero" / "full_vehicle.csv").resolve()


def test_optional_section_is_passed_through(tmp_path):
    path = _copy_default(tmp_path)
    assert "control_allocation" in OPTIONAL_SECTIONS
    text = path.read_text()
    assert "\n[control_allocation]\n" in text        # the reference vehicle has one
    path.write_text(text.replace("\n[control_allocation]\n",
                                 "\n[control_allocation]\nfin_max_deg = 35.0\n"))
    v = load_vehicle(path)
    # validated and converted once, at load: SI names and radians, only the keys given
    assert dict(v.options["control_allocation"]) == {
        "fin_max_rad": math.radians(35.0), "tvc_primary_low_thrust_rad": math.radians(15.0)}


def test_unknown_key_error_carries_file_key_value(tmp_path):
    path = _copy_default(tmp_path)
    path.write_text(path.read_text().replace("[site]\n", "[site]\nheight_m = 3.0\n"))
    with pytest.raises(ConfigError) as info:
        load_vehicle(path)
    e = info.value
    assert (e.source, e.key, e.value) == (str(path), "site.height_m", 3.0)
    assert "allowed: latitude_deg, longitude_deg, altitude_m, azimuth_deg" in str(e)


def test_density_ratio_consistency(tmp_path):
    path = _copy_default(tmp_path)
    path.write_text(path.read_text().replace("oxidizer_fuel_density_ratio = 1.42",
                                             "oxidizer_fuel_density_ratio = 1.60"))
    with pytest.raises(ConfigError, match="engine.oxidizer_fuel_density_ratio"):
        load_vehicle(path)


def test_inertia_triangle_inequality(tmp_path):
    path = _copy_default(tmp_path)
    path.write_text(path.read_text().replace("moi_axial_kgm2 = 3981.0",
                                             "moi_axial_kgm2 = 90000.0"))
    with pytest.raises(ConfigError, match="dry.moi_axial_kgm2"):
        load_vehicle(path)


def test_pivot_must_be_below_cg(tmp_path):
    path = _copy_default(tmp_path)
    path.write_text(path.read_text().replace("x_pvp_m = 0.30", "x_pvp_m = 5.0"))
    with pytest.raises(ConfigError, match="engine.x_pvp_m"):
        load_vehicle(path)


def test_load_toml_generic(tmp_path):
    good = tmp_path / "m.toml"
    good.write_text('a = 1\n[b]\nc = "x"\n')
    assert load_toml(good, "mission file") == {"a": 1, "b": {"c": "x"}}
    bad = tmp_path / "bad.toml"
    bad.write_text("a = \n")
    with pytest.raises(ConfigError, match=r"malformed TOML in mission file.*line 1") as info:
        load_toml(bad, "mission file")
    assert info.value.source == str(bad)
    with pytest.raises(ConfigError, match="mission file not found"):
        load_toml(tmp_path / "missing.toml", "mission file")
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ConfigError, match="UTF-8"):
        load_toml(binary, "mission file")


def test_every_default_value_cites_its_source():
    # Every "key = value" line of default.toml carries a comment naming its source.
    for line in DEFAULT.read_text().splitlines():
        if re.match(r"^\s*\w+\s*=", line):
            assert re.search(r"#\s*(paper|reconstructed|label)", line), line


def test_every_spec_key_is_in_the_default_file():
    doc = load_toml(DEFAULT)
    for section, fields in VEHICLE_SPEC.items():
        table = doc[section] if section else doc
        assert sorted(f.key for f in fields) == sorted(
            k for k, v in table.items() if not isinstance(v, dict)), section


def test_sources_document_every_reconstructed_value():
    text = SOURCES.read_text()
    section = ""
    for line in DEFAULT.read_text().splitlines():
        sec = re.match(r"^\[(\w+)\]", line)
        if sec:
            section = sec.group(1)
        m = re.match(r"^\s*(\w+)\s*=.*#\s*reconstructed", line)
        if m:
            assert f"`{section}.{m.group(1)}`" in text, m.group(1)
    assert "SOURCES_aero.md" in text
