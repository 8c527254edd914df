"""Aerodynamics (paper Sec. II.C, Eqs. 10-20) and the reconstructed tables (Figs. 2-3)."""

from __future__ import annotations

import csv
import importlib.util
import math
import sys
try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib
from pathlib import Path

import numpy as np
import pytest

from rlvstab.errors import ConfigError
from rlvstab.vehicle.aerodynamics import (
    AeroTable, aero_angles, aero_force_body, aero_moment_body, default_tables,
    dynamic_pressure, heat_flux_sutton_graves, load_aero_table, q_alpha,
)

REPO = Path(__file__).resolve().parents[2]
AERO_DIR = REPO / "rlvstab" / "data" / "aero"
RAD = math.pi / 180.0

# ---- CG stations from Tables 1-2 and Eq. (42) (heights from the first-stage base) -------
# Fuel 25 913 kg in a 3.30 m tank from 1.2 m, oxidizer 66 337 kg in 5.97 m from 5.4 m,
# dry 2 750 kg at 4.60 m, payload 43 000 kg at 12.91 m.
#   lift-off: (25913*(1.2+1.65) + 66337*(5.4+2.985) + 2750*4.6 + 43000*12.91) / 137999
#           = (73852.05 + 556236.75 + 12650 + 555130) / 137999 = 8.68 m
#   MECO (90.3 % burnt, eta = 0.097): fuel 2513.6 kg at 1.2+0.160 = 1.360 m,
#           oxidizer 6434.7 kg at 5.4+0.290 = 5.690 m, + dry + payload (54 698 kg) = 11.11 m
#   after separation (payload dropped, 11 698 kg) = (3418.5+36612+12650)/11698 = 4.50 m
X_CG_LIFTOFF = (25913 * (1.2 + 1.65) + 66337 * (5.4 + 2.985) + 2750 * 4.6 + 43000 * 12.91) / 137999
_ETA = 0.097
_FUEL, _OX = 25913 * _ETA, 66337 * _ETA
X_CG_MECO = ((_FUEL * (1.2 + _ETA * 3.30 / 2) + _OX * (5.4 + _ETA * 5.97 / 2) + 2750 * 4.6
              + 43000 * 12.91) / (_FUEL + _OX + 2750 + 43000))
X_CG_DESCENT = ((_FUEL * (1.2 + _ETA * 3.30 / 2) + _OX * (5.4 + _ETA * 5.97 / 2) + 2750 * 4.6)
                / (_FUEL + _OX + 2750))


def _rows(name):
    with open(AERO_DIR / name, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def tables():
    return default_tables()


def test_cg_arithmetic_matches_hand_calculation():
    assert X_CG_LIFTOFF == pytest.approx(8.68, abs=0.01)
    assert X_CG_MECO == pytest.approx(11.11, abs=0.01)
    assert X_CG_DESCENT == pytest.approx(4.50, abs=0.01)


# ---- schema ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["full_vehicle.csv", "first_stage.csv"])
def test_shipped_table_schema_and_grid(name):
    with open(AERO_DIR / name, newline="") as fh:
        header = fh.readline().strip().split(",")
    assert header == ["alpha_deg", "mach", "cd", "cl", "xcp_m"]
    rows = _rows(name)
    keys = [(float(r["alpha_deg"]), float(r["mach"])) for r in rows]
    assert keys == sorted(keys)  # sorted by alpha then Mach
    t = load_aero_table(AERO_DIR / name)
    assert t.alpha_rad[0] == 0.0 and t.alpha_rad[-1] == pytest.approx(math.pi, abs=1e-12)
    assert len(rows) == t.alpha_rad.size * t.mach.size


def test_default_tables_are_the_shipped_files(tables):
    fv = load_aero_table(AERO_DIR / "full_vehicle.csv")
    assert np.array_equal(tables.full_vehicle.cd, fv.cd)
    assert np.array_equal(tables.first_stage.xcp_m,
                          load_aero_table(AERO_DIR / "first_stage.csv").xcp_m)


# ---- Eq. (19) and symmetry ------------------------------------------------------------
@pytest.mark.parametrize("name, attr", [("full_vehicle.csv", "full_vehicle"),
                                        ("first_stage.csv", "first_stage")])
def test_c_n_equals_eq19_on_every_row_and_opposes_crossflow(tables, name, attr):
    t = getattr(tables, attr)
    for r in _rows(name):
        a, m = float(r["alpha_deg"]) * RAD, float(r["mach"])
        eq19 = float(r["cl"]) * math.cos(a) + float(r["cd"]) * math.sin(a)
        assert t.c_n(a, m) == pytest.approx(eq19, abs=1e-9)
        # contract: C_N >= 0 means the normal force opposes the crossflow
        assert eq19 >= -1e-6


@pytest.mark.parametrize("attr", ["full_vehicle", "first_stage"])
def test_lift_vanishes_at_0_90_180_so_normal_force_equals_drag_at_90(tables, attr):
    t = getattr(tables, attr)
    for m in t.mach:
        assert t.coefficients(0.0, m)[1] == 0.0
        assert t.coefficients(math.pi, m)[1] == 0.0
        cd90, cl90, _ = t.coefficients(math.pi / 2, m)
        assert abs(cl90) < 1e-6
        assert t.c_n(math.pi / 2, m) == pytest.approx(cd90, abs=1e-6)
    assert np.all(t.cd >= 0.0)


@pytest.mark.parametrize("attr", ["full_vehicle", "first_stage"])
def test_slender_body_normal_force_slope_at_zero(tables, attr):
    # Slender-body theory (Jorgensen's potential term): dC_N/da = 2 per rad at 0 deg
    # (A_b = A_ref); the viscous term is quadratic in alpha.
    t = getattr(tables, attr)
    for m in (0.3, 0.8, 2.0, 5.0):
        assert t.c_n_alpha(0.0, m) == pytest.approx(2.0, rel=0.05)


def test_first_stage_base_first_slope_is_negative_mirror(tables):
    # Base-first, the reversed flat-topped stage has the same slender-body slope, with the
    # sign of a mirror image: C_N falls to 0 at 180 deg -> C_N_alpha ~ -2 per rad.
    for m in (0.3, 0.8, 2.0, 5.0):
        assert tables.first_stage.c_n_alpha(math.pi, m) == pytest.approx(-2.0, rel=0.05)


@pytest.mark.parametrize("attr", ["full_vehicle", "first_stage"])
def test_tables_are_continuous_in_alpha(tables, attr):
    t = getattr(tables, attr)
    da_deg = np.diff(t.alpha_rad)[:, None] / RAD
    for arr, scale in ((t.cd, np.abs(t.cd).max()), (t.cl, np.abs(t.cl).max())):
        # no step larger than 5 % of the coefficient's range per degree
        assert np.all(np.abs(np.diff(arr, axis=0)) / da_deg <= 0.05 * scale)
    assert np.all(np.abs(np.diff(t.xcp_m, axis=0)) / da_deg <= 2.0)  # m per deg


def test_blunt_base_first_drag_exceeds_ogive_nose_first_drag(tables):
    fv = tables.full_vehicle
    for m in (0.3, 0.8, 1.2, 3.0):
        cd0 = fv.coefficients(0.0, m)[0]
        cd180 = fv.coefficients(math.pi, m)[0]
        assert cd180 > 2.0 * cd0
    # transonic drag rise of the forward C_A0 (peak between M 1 and 1.3)
    cd = [fv.coefficients(0.0, m)[0] for m in (0.5, 1.1, 3.0)]
    assert cd[1] > cd[0] and cd[1] > cd[2]


# ---- the paper's statements (Sec. II.C, IV.A, V.A) ------------------------------------
def test_cp_ahead_of_cg_in_powered_ascent(tables):
    # "the CP is located in front of the CG during ascent": full vehicle, alpha <= 10 deg,
    # against the CG anywhere between lift-off and MECO
    fv = tables.full_vehicle
    for a_deg in (0.0, 0.5, 1.0, 2.0, 5.0, 10.0):
        for m in fv.mach:
            assert fv.coefficients(a_deg * RAD, m)[2] > max(X_CG_LIFTOFF, X_CG_MECO) + 5.0


def test_cp_behind_cg_in_descent(tables):
    # "... and behind during descent": first stage base-first (150-180 deg), CP between the
    # base and the CG
    fs = tables.first_stage
    for a_deg in (150.0, 160.0, 170.0, 175.0, 178.0, 180.0):
        margin = 1.0 if a_deg >= 170.0 else 0.0
        for m in fs.mach:
            assert fs.coefficients(a_deg * RAD, m)[2] < X_CG_DESCENT - margin


def _mu_sign(t, a, m, x_cg):
    """Sign of mu_alpha (Eq. 17): (x_CP - x_CG) C_N_alpha (Q S / J > 0)."""
    return (t.coefficients(a, m)[2] - x_cg) * t.c_n_alpha(a, m)


def test_mu_alpha_unstable_in_ascent_and_base_first_descent(tables):
    for m in (0.3, 0.8, 1.2, 2.0, 5.0):
        for a_deg in (0.5, 2.0, 5.0, 10.0):
            assert _mu_sign(tables.full_vehicle, a_deg * RAD, m, X_CG_LIFTOFF) > 0.0
        for a_deg in (150.0, 160.0, 170.0, 175.0, 179.0):
            assert _mu_sign(tables.first_stage, a_deg * RAD, m, X_CG_DESCENT) > 0.0


def test_regions_of_negative_c_n_alpha_between_90_and_180(tables):
    # Paper Sec. IV.A (Fig. 8a): narrow regions of marginal stability from C_N_alpha < 0
    # with x_CP > x_CG, between 90 and 180 deg.
    fs = tables.first_stage
    grid = np.arange(90.5, 180.0, 0.5) * RAD
    for m in (0.3, 0.8, 1.2, 2.0, 5.0):
        cna = np.array([fs.c_n_alpha(a, m) for a in grid])
        xcp = np.array([fs.coefficients(a, m)[2] for a in grid])
        assert np.any(cna < 0.0)
        marginal = (cna < 0.0) & (xcp > X_CG_DESCENT)
        assert 0 < marginal.sum() < 0.6 * grid.size  # present, but narrow


# ---- interpolation ------------------------------------------------------------------------
def _toy():
    return AeroTable(alpha_rad=np.array([0.0, 1.0, math.pi]), mach=np.array([0.0, 2.0]),
                     cd=np.array([[1.0, 3.0], [2.0, 4.0], [5.0, 7.0]]),
                     cl=np.zeros((3, 2)), xcp_m=np.array([[10.0, 12.0], [9.0, 11.0], [0.0, 2.0]]))


def test_bilinear_interpolation_and_clamping():
    t = _toy()
    assert t.coefficients(0.5, 1.0) == pytest.approx((2.5, 0.0, 10.5))  # cell centre
    assert t.coefficients(1.0, 2.0)[0] == 4.0                           # node
    assert t.coefficients(1.0, 50.0) == t.coefficients(1.0, 2.0)        # Mach clamped
    assert t.coefficients(1.0, -1.0) == t.coefficients(1.0, 0.0)
    assert t.coefficients(-0.2, 0.0) == t.coefficients(0.0, 0.0)        # alpha clamped
    assert t.coefficients(4.0, 0.0) == t.coefficients(math.pi, 0.0)
    out = t.coefficients(0.3, 0.7)
    assert all(type(v) is float for v in out)  # hot path: plain floats


def test_array_version_matches_scalar(tables):
    t = tables.first_stage
    rng = np.random.default_rng(1)
    a = rng.uniform(-0.1, math.pi + 0.1, 200)
    m = rng.uniform(-0.5, 12.0, 200)
    cd, cl, xcp = t.coefficients_array(a, m)
    for k in range(a.size):
        assert (cd[k], cl[k], xcp[k]) == pytest.approx(t.coefficients(a[k], m[k]), abs=1e-12)
    assert np.allclose(t.c_n(a, m), [t.c_n(x, y) for x, y in zip(a, m)])


def test_single_mach_table_is_usable():
    t = AeroTable(alpha_rad=np.array([0.0, math.pi]), mach=np.array([0.5]),
                  cd=np.array([[1.0], [3.0]]), cl=np.zeros((2, 1)), xcp_m=np.ones((2, 1)))
    assert t.coefficients(math.pi / 2, 3.0)[0] == pytest.approx(2.0)


# ---- Eqs. (10)-(16), (20) -------------------------------------------------------------
def test_dynamic_pressure_eq10():
    assert dynamic_pressure(1.225, 100.0) == pytest.approx(6125.0)


def test_aero_angles_eq12_eq14():
    assert aero_angles(100.0, 0.0, 100.0) == pytest.approx((math.pi / 4, 0.0, math.pi / 4))
    assert aero_angles(100.0, 100.0, 0.0) == pytest.approx((0.0, math.pi / 4, math.pi / 4))
    assert aero_angles(-50.0, 0.0, 0.0)[2] == pytest.approx(math.pi)  # base first
    assert aero_angles(0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)
    rng = np.random.default_rng(3)
    for v in rng.normal(size=(50, 3)) * 300.0:
        a, b, ae = aero_angles(*v)
        assert ae == pytest.approx(math.acos(math.cos(a) * math.cos(b)), abs=1e-9)


def test_force_at_zero_alpha_is_pure_drag_along_minus_x():
    fx, fy, fz = aero_force_body(1000.0, 7.0, 0.3, 0.0, 0.0, 250.0, 0.0, 0.0)
    assert (fx, fy, fz) == pytest.approx((-2100.0, 0.0, 0.0))


def test_force_base_first_pushes_towards_the_nose():
    fx, fy, fz = aero_force_body(1000.0, 7.0, 1.0, 0.0, math.pi, -250.0, 0.0, 0.0)
    assert fx == pytest.approx(7000.0) and fy == 0.0 and fz == 0.0


def test_force_at_90_deg_is_pure_crossflow_drag():
    # v_air along +z_b: C_N = C_D, C_A = -C_L (= 0 here), force along -z_b
    fx, fy, fz = aero_force_body(1000.0, 7.0, 5.0, 0.0, math.pi / 2, 0.0, 0.0, 80.0)
    assert fx == pytest.approx(0.0, abs=1e-9) and fy == 0.0
    assert fz == pytest.approx(-35000.0)


def test_force_decomposes_into_drag_along_minus_v_and_lift_normal_to_it():
    q, s, cd, cl = 2000.0, 7.0686, 0.8, 0.4
    v = np.array([120.0, -40.0, 70.0])
    _, _, ae = aero_angles(*v)
    f = np.array(aero_force_body(q, s, cd, cl, ae, *v))
    vhat = v / np.linalg.norm(v)
    assert -f @ vhat == pytest.approx(q * s * cd)                    # Eq. (13), drag
    assert np.linalg.norm(f - (f @ vhat) * vhat) == pytest.approx(q * s * cl)  # lift
    assert abs(np.cross([1.0, 0.0, 0.0], v) @ f) < 1e-6 * q * s  # in the x_b-v plane
    # lift along -z_v, z_v = -sin(a) x_b + cos(a) e_perp (Eq. 13: F_V = -Q S [C_D, 0, C_L])
    e_perp = np.array([0.0, v[1], v[2]]) / math.hypot(v[1], v[2])
    z_v = -math.sin(ae) * np.array([1.0, 0.0, 0.0]) + math.cos(ae) * e_perp
    assert f @ z_v == pytest.approx(-q * s * cl)


def test_force_with_no_crossflow_has_no_normal_component():
    assert aero_force_body(1e4, 7.0, 0.5, 0.2, 0.0, 300.0, 0.0, 0.0)[1:] == (0.0, 0.0)


def test_moment_eq16_sign_destabilising_when_cp_ahead_of_cg():
    # small positive alpha (v_z > 0): the normal force pushes along -z; with the CP ahead
    # of the CG the pitch moment about +y is positive, i.e. it increases alpha (unstable).
    _, _, ae = aero_angles(300.0, 0.0, 15.0)
    f = aero_force_body(3e4, 7.07, 0.3, 0.1, ae, 300.0, 0.0, 15.0)
    mx, my, mz = aero_moment_body(20.0, 9.0, *f)
    assert mx == 0.0 and mz == pytest.approx(0.0) and my > 0.0
    assert my == pytest.approx(-(20.0 - 9.0) * f[2])
    r = np.array([20.0 - 9.0, 0.0, 0.0])
    assert np.allclose(np.cross(r, f), (mx, my, mz))


def test_sutton_graves_eq20_value_in_w_per_m2():
    # 1.74e-4 * sqrt(0.01 / 1.5) * 2000^3 = 1.74e-4 * 0.0816497 * 8e9 = 113 656 W/m^2
    assert heat_flux_sutton_graves(0.01, 2000.0, 1.5, 1.74e-4) == pytest.approx(113656.4, rel=1e-5)
    assert heat_flux_sutton_graves(0.0, 2000.0, 1.5, 1.74e-4) == 0.0


def test_q_alpha_reduced_to_first_quadrant():
    assert q_alpha(1000.0, 5.0 * RAD) == pytest.approx(1000.0 * 5.0 * RAD)
    assert q_alpha(1000.0, 170.0 * RAD) == pytest.approx(1000.0 * 10.0 * RAD)
    assert q_alpha(1000.0, math.pi) == pytest.approx(0.0, abs=1e-12)


# ---- loader errors ------------------------------------------------------------------------
GOOD = ["alpha_deg,mach,cd,cl,xcp_m",
        "0,0.5,0.3,0,20", "0,2,0.4,0,21",
        "90,0.5,5,0,14", "90,2,9,0,14",
        "180,0.5,1,0,1", "180,2,1.4,0,1.5"]


def _write(tmp_path, lines, name="bad_table.csv"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


def test_loader_accepts_a_minimal_good_table(tmp_path):
    t = load_aero_table(_write(tmp_path, GOOD, "good.csv"))
    assert t.mach.tolist() == [0.5, 2.0] and t.alpha_rad.size == 3
    assert t.coefficients(math.pi / 2, 0.5)[0] == 5.0


BAD = {
    "missing column": [GOOD[0].replace(",xcp_m", "")] + [r.rsplit(",", 1)[0] for r in GOOD[1:]],
    "extra column": [GOOD[0] + ",cm"] + [r + ",0" for r in GOOD[1:]],
    "non-numeric": GOOD[:3] + ["90,0.5,abc,0,14"] + GOOD[4:],
    "nan": GOOD[:3] + ["90,0.5,nan,0,14"] + GOOD[4:],
    "infinite": GOOD[:3] + ["90,0.5,5,inf,14"] + GOOD[4:],
    "incomplete grid": GOOD[:4] + GOOD[5:],
    "duplicate point": GOOD[:3] + [GOOD[2]] + GOOD[3:],
    "non-monotonic alpha": [GOOD[0], GOOD[3], GOOD[4], GOOD[1], GOOD[2]] + GOOD[5:],
    "decreasing mach": [GOOD[0], GOOD[2], GOOD[1]] + GOOD[3:],
    "alpha short of 180": GOOD[:5] + ["170,0.5,1,0,1", "170,2,1.4,0,1.5"],
    "negative cd": GOOD[:3] + ["90,0.5,-5,0,14"] + GOOD[4:],
    "negative mach": ["alpha_deg,mach,cd,cl,xcp_m", "0,-1,0.3,0,20", "180,-1,1,0,1"],
    "ragged row": GOOD[:3] + ["90,0.5,5,0"] + GOOD[4:],
    "empty": [""],
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_loader_rejects_malformed_tables_naming_the_file(tmp_path, case):
    p = _write(tmp_path, BAD[case], f"table_{case.replace(' ', '_')}.csv")
    with pytest.raises(ConfigError) as err:
        load_aero_table(p)
    msg = str(err.value)
    assert p.name in msg and "allowed" in msg
    assert "\n" not in msg  # one line for the CLI


def test_loader_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="no_such_table.csv"):
        load_aero_table(tmp_path / "no_such_table.csv")


def test_loader_messages_name_column_and_value(tmp_path):
    with pytest.raises(ConfigError) as err:
        load_aero_table(_write(tmp_path, BAD["non-numeric"]))
    assert err.value.key == "cd" and err.value.value == "abc" and "row 4" in str(err.value)
    with pytest.raises(ConfigError) as err:
        load_aero_table(_write(tmp_path, BAD["alpha short of 180"]))
    assert "0 to 180" in str(err.value)


# ---- regeneration ---------------------------------------------------------------------------
def test_reconstruction_script_reproduces_the_shipped_tables(tmp_path):
    spec = importlib.util.spec_from_file_location("reconstruct_aero",
                                                  REPO / "scripts" / "reconstruct_aero.py")
    if spec is None or not (REPO / "scripts" / "reconstruct_aero.py").is_file():
        pytest.skip("scripts/reconstruct_aero.py not present beside the package")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses need the module registered
    try:
        spec.loader.exec_module(mod)
    finally:
        sys.modules.pop(spec.name, None)
    geo = tomllib.loads((AERO_DIR / "geometry.toml").read_text())
    tabs, _ = mod.reconstruct(geo)
    for name, fname in (("full vehicle", "full_vehicle.csv"), ("first stage", "first_stage.csv")):
        out = tmp_path / fname
        mod.write_csv(out, *tabs[name])
        assert out.read_bytes() == (AERO_DIR / fname).read_bytes(), (
            f"{fname} is stale: rerun scripts/reconstruct_aero.py")


# ---- continuous C_N_alpha for the gain design (AeroTable.c_n_alpha_knots) ---------------
def _table_from_cn(cn, alpha_deg, mach=(0.5, 2.0), scale=(1.0, 1.5)):
    """Table whose C_N (Eq. 19) at the knots is ``cn(alpha) * scale[j]`` in Mach column j:
    C_D = C_N sin(a), C_L = C_N cos(a) give C_L cos(a) + C_D sin(a) = C_N."""
    a = np.radians(np.asarray(alpha_deg, float))
    c = np.outer(cn(a), scale)
    return AeroTable(alpha_rad=a, mach=np.asarray(mach, float), cd=c * np.sin(a)[:, None],
                     cl=c * np.cos(a)[:, None], xcp_m=np.ones_like(c))


# the shipped first-stage grid near 180 deg: 2.5 deg steps, then 1 deg from 170 deg
_UNEVEN_DEG = np.concatenate([np.arange(0.0, 170.0, 2.5), np.arange(170.0, 181.0, 1.0)])


def test_c_n_alpha_knots_is_exact_for_a_quadratic_normal_force():
    """Three-point knot slopes are exact for a quadratic C_N, also on an uneven grid, and
    their linear interpolation is then the exact (linear) derivative between the knots."""
    p = (0.3, -1.2, 0.4)                                   # C_N = p0 + p1 a + p2 a^2
    t = _table_from_cn(lambda a: p[0] + p[1] * a + p[2] * a * a, _UNEVEN_DEG)
    a = np.radians(np.linspace(2.5, 179.0, 2001))          # inside the end cells excluded
    for j, m in enumerate((0.5, 2.0)):
        exact = (p[1] + 2.0 * p[2] * a) * (1.0, 1.5)[j]
        np.testing.assert_allclose(t.c_n_alpha_knots(a, m), exact, rtol=0, atol=1e-12)
    # bilinear in Mach between the columns (the scale is 1 at 0.5 and 1.5 at 2.0)
    a0 = math.radians(100.0)
    assert t.c_n_alpha_knots(a0, 1.25) == pytest.approx(1.25 * (p[1] + 2 * p[2] * a0), abs=1e-12)
    assert type(t.c_n_alpha_knots(a0, 1.25)) is float


def test_c_n_alpha_knots_is_continuous_where_the_difference_jumps():
    """C_N = sin(2a): at a knot the +-0.25 deg difference of the piecewise-linear table
    jumps by the change of the interval slopes; the knot slope has no jump and is within
    the three-point formula's truncation error (h_- h_+ max|C_N'''| / 6) of 2 cos(2a)."""
    t = _table_from_cn(lambda a: np.sin(2.0 * a), _UNEVEN_DEG)
    eps = 1e-9
    for knot_deg in (167.5, 170.0, 100.0):
        k = math.radians(knot_deg)
        left, right = t.c_n_alpha_knots(np.array([k - eps, k + eps]), 0.5)
        assert abs(right - left) < 1e-6
        dl, dr = t.c_n_alpha(np.array([k - math.radians(0.3), k + math.radians(0.3)]), 0.5)
        assert abs(dr - dl) > 100 * abs(right - left)      # the difference does jump
    a = np.radians(_UNEVEN_DEG[1:-1])
    h = np.radians(2.5)
    np.testing.assert_allclose(t.c_n_alpha_knots(a, 0.5), 2.0 * np.cos(2.0 * a), rtol=0,
                               atol=h * h * 8.0 / 6.0)
