"""``rlvstab trim``: the issue-6 JSON shape exactly, Eq. (56) on the written curves, key
points finite or null, the default time, figures and one-line errors (exit code 2)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rlvstab import cli
from rlvstab.commands.trim import parse_wind_grid
from rlvstab.errors import ConfigError

CONDITION_KEYS = {"q_pa", "mach", "alpha0_deg", "airspeed_mps", "thrust_n", "x_cg_m", "x_cp_m",
                  "x_pvp_m", "x_fin_m", "s_ref_m2", "s_fin_m2", "c_fin_max", "configuration"}
KEY_POINT_KEYS = {"fin_only_no_wind_deg", "split_tvc_deg", "split_fin_deg",
                  "max_wind_fins_only_mps", "max_wind_fixed_fin_tvc_mps", "max_wind_both_mps"}


#: A private mission cache for this module (tests/cli/conftest.py).
pytestmark = pytest.mark.usefixtures("module_cache")


def run(capsys, *args):
    rc = cli.main(["trim", *args])
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.fixture(scope="module")
def doc300(tmp_path_factory):
    """--corners JSON at 320 s (recovery burn, engine on, trimmable on the closed-loop DRL)."""
    p = tmp_path_factory.mktemp("trim") / "t320.json"
    assert cli.main(["trim", "--t", "320", "--corners", "--json", str(p)]) == 0
    return json.loads(p.read_text())


@pytest.fixture(scope="module")
def doc335(tmp_path_factory):
    """The design card's command, ``rlvstab trim --t 335``, as JSON."""
    p = tmp_path_factory.mktemp("trim") / "t335.json"
    assert cli.main(["trim", "--t", "335", "--json", str(p)]) == 0
    return json.loads(p.read_text())


def _finite_or_null(v):
    return v is None or (isinstance(v, (int, float)) and math.isfinite(v))


def test_json_has_the_issue_shape(doc300):
    assert set(doc300) == {"t_s", "condition", "key_points", "corners", "curves",
                           "trajectory"}
    assert " guidance" in doc300["trajectory"]
    assert doc300["t_s"] == 320.0
    assert CONDITION_KEYS <= set(doc300["condition"])
    assert doc300["condition"]["configuration"] == "first_stage"
    assert KEY_POINT_KEYS <= set(doc300["key_points"])
    for k in KEY_POINT_KEYS:
        assert _finite_or_null(doc300["key_points"][k]), k
    grid = {(c["mu_alpha_scale"], c["mu_f_scale"]) for c in doc300["corners"]}
    assert grid == {(a, f) for a in (0.7, 1.0, 1.3) for f in (0.7, 1.0, 1.3)}
    for c in doc300["corners"]:
        assert set(c) >= {"mu_alpha_scale", "mu_f_scale", "key_points"}
        assert all(_finite_or_null(c["key_points"][k]) for k in KEY_POINT_KEYS)
    labels = {c["label"] for c in doc300["corners"] if c["label"]}
    assert labels == {"Fig. 16a: mu_f -30 %", "Fig. 16b: mu_alpha +30 %"}
    assert [c["wind_mps"] for c in doc300["curves"]] == list(np.arange(-15.0, 46.0, 5.0))
    for c in doc300["curves"]:
        assert set(c) == {"wind_mps", "fin_deg", "tvc_deg"}
        assert len(c["fin_deg"]) == len(c["tvc_deg"])


def test_written_curves_satisfy_eq56(doc300):
    """Every written (fin, TVC) point balances the pitch moment of Eq. (56) to 1e-9."""
    from rlvstab.analysis.trim import (FlightCondition, _terms_scale, trim_residual)
    from rlvstab.config.loader import load_vehicle

    c = dict(doc300["condition"])
    c["alpha0_rad"] = math.radians(c.pop("alpha0_deg"))
    cond = FlightCondition(t_s=doc300["t_s"], **c)
    c_n = load_vehicle().aero.first_stage.c_n
    n = 0
    for cur in doc300["curves"]:
        f = np.radians(np.array(cur["fin_deg"], float))
        tv = np.radians(np.array(cur["tvc_deg"], float))
        ok = np.isfinite(f)                       # NaN (null) separates the pieces
        f, tv = f[ok], tv[ok]
        assert np.all(np.abs(f) <= math.radians(35) + 1e-12)
        assert np.all(np.abs(tv) <= math.radians(15) + 1e-12)
        res = trim_residual(cond, c_n, f, tv, cur["wind_mps"])
        scale = _terms_scale(cond, c_n, f, tv, cur["wind_mps"])
        assert np.all(np.abs(res) <= 1e-9 * scale + 1e-12)
        n += f.size
    assert n > 100


def test_key_points_physics(doc300):
    kp = doc300["key_points"]
    # TVC relieves the fins: the split point needs less fin than the fin-only trim
    assert abs(kp["split_fin_deg"]) < abs(kp["fin_only_no_wind_deg"])
    assert kp["split_tvc_deg"] in (10.0, -10.0)
    # more authority tolerates at least as much wind ("not trimmable" is null): wherever
    # the fins alone trim a wind, fins and TVC at full authority trim it too
    if kp["max_wind_fins_only_mps"] is not None:
        assert kp["max_wind_both_mps"] is not None
        assert kp["max_wind_both_mps"] >= kp["max_wind_fins_only_mps"]
    # the split fin lies inside the fin authority, so (4) is a special case of (5), and
    # the split condition itself (no wind) is trimmable with the fins held there
    assert abs(kp["split_fin_deg"]) <= kp["fin_max_deg"] + 1e-9
    assert kp["max_wind_fixed_fin_tvc_mps"] is not None or kp["limited"][
        "max_wind_fixed_fin_tvc_mps"]
    if kp["max_wind_both_mps"] is not None and kp["max_wind_fixed_fin_tvc_mps"] is not None:
        assert kp["max_wind_both_mps"] >= kp["max_wind_fixed_fin_tvc_mps"]
    # one source for each limit: the key points and the curves use the vehicle file's
    assert (kp["fin_max_deg"], kp["tvc_max_deg"]) == (pytest.approx(35.0), pytest.approx(15.0))
    # scaling mu_alpha and mu_f together leaves the fin-only trim angle unchanged (Eq. 56
    # without TVC is homogeneous in the two scales)
    by = {(c["mu_alpha_scale"], c["mu_f_scale"]): c["key_points"] for c in doc300["corners"]}
    assert by[(0.7, 0.7)]["fin_only_no_wind_deg"] == pytest.approx(
        by[(1.0, 1.0)]["fin_only_no_wind_deg"], abs=1e-9)
    if kp["max_wind_both_mps"] is None:
        assert by[(1.0, 1.0)]["max_wind_both_mps"] is None
    else:
        assert by[(1.0, 1.0)]["max_wind_both_mps"] == pytest.approx(kp["max_wind_both_mps"])


def test_default_time_is_the_max_recovery_q_alpha_of_the_closed_loop(capsys):
    rc, out, _ = run(capsys, "--wind", "0:20:10")
    assert rc == 0
    first = out.splitlines()[0]          # which trajectory: mission, attitude, guidance
    assert first.startswith("trajectory: drl mission, closed-loop attitude, ")
    assert " guidance" in first
    assert "maximum recovery Q-alpha" in out and "found on the trajectory" in out
    t = float(out.split("t = ")[1].split(" s")[0])
    assert 290.0 < t < 390.0
    assert "flight condition at t =" in out and "key points" in out
    rc2, out2, _ = run(capsys, "--wind", "0:20:10", "--at", "max-qalpha")
    assert rc2 == 0 and out2 == out


def test_at_reignition_is_the_first_thrust_and_base_first(capsys):
    rc, out, _ = run(capsys, "--at", "reignition", "--wind", "0")
    assert rc == 0
    line = next(ln for ln in out.splitlines() if ln.startswith("flight condition"))
    t = float(line.split("t = ")[1].split(" s")[0])
    thrust_kn = float(line.split("T = ")[1].split(" kN")[0])
    alpha0 = float(line.split("alpha0 = ")[1].split(" deg")[0])
    assert 280.0 < t < 340.0 and thrust_kn > 0.0       # the engine is on: TVC has a moment
    assert abs(alpha0) > 160.0                          # base-first


@pytest.fixture(scope="module")
def doc_qa(tmp_path_factory):
    """``rlvstab trim --at max-qalpha`` as JSON."""
    p = tmp_path_factory.mktemp("trim") / "qa.json"
    assert cli.main(["trim", "--at", "max-qalpha", "--json", str(p)]) == 0
    return json.loads(p.read_text())


@pytest.mark.parametrize("which", ["doc335", "doc_qa"])
def test_key_points_are_results_not_search_limits(which, request):
    """Acceptance: ``rlvstab trim --t 335`` and ``--at max-qalpha`` answer on the
    closed-loop DRL with key points inside the search ranges (a value at the search limit
    would be written null, limited), the engine on and the stage base-first."""
    doc = request.getfixturevalue(which)
    assert doc["condition"]["thrust_n"] > 0 and abs(doc["condition"]["alpha0_deg"]) > 150.0
    kp = doc["key_points"]
    for k in ("max_wind_fins_only_mps", "max_wind_fixed_fin_tvc_mps", "max_wind_both_mps"):
        assert not kp["limited"][k], k
        assert kp[k] is not None and 0.0 < kp[k] < kp["wind_search_max_mps"], k
    assert kp["fin_only_no_wind_deg"] is not None


def test_plot_writes_trim_and_q_alpha_figures(capsys, tmp_path):
    p = tmp_path / "trim.svg"
    rc, _, _ = run(capsys, "--t", "300", "--corners", "--plot", str(p))
    assert rc == 0
    assert p.read_text().lstrip().startswith("<?xml")
    assert (tmp_path / "trim-qalpha.svg").exists()


def test_wind_grid_parsing():
    np.testing.assert_allclose(parse_wind_grid("-15:45:5"), np.arange(-15.0, 46.0, 5.0))
    np.testing.assert_allclose(parse_wind_grid("0:1:0.25"), [0, 0.25, 0.5, 0.75, 1.0])
    assert parse_wind_grid("12").tolist() == [12.0]
    for bad in ("45:-15:5", "0:10:0", "0:10:-1", "", "a:b:c", "1:2", "0:1:inf"):
        with pytest.raises(ConfigError):
            parse_wind_grid(bad)


@pytest.mark.parametrize("args, words", [
    (["--t", "1000"], ["--t", "outside the trajectory"]),
    (["--t", "0"], ["--t", "dynamic pressure", "nearest time in the atmosphere"]),
    (["--wind", "45:-15:5"], ["--wind", "reversed"]),
    (["--wind", ""], ["--wind"]),
    (["--wind", "0:10:0"], ["--wind", "step"]),
    (["--fin-max", "45"], ["--fin-max", "(0, 35]", "fin limit"]),
    (["--fin-max", "0"], ["--fin-max"]),
    (["--tvc-max", "20"], ["--tvc-max", "(0, 15]"]),
    (["--split-tvc", "12", "--tvc-max", "10"], ["--split-tvc"]),
    (["--plot", "x.gif"], ["--plot"]),
])
def test_bad_input_is_one_line_exit_2(capsys, tmp_path, args, words):
    rc, out, err = run(capsys, *args, "--json", str(tmp_path / "t.json"))
    assert rc == 2
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err, (w, err)
    assert not (tmp_path / "t.json").exists()


def test_report_data_has_the_report_shape():
    from rlvstab.analysis.gain_study import trajectory_columns
    from rlvstab.analysis.trim_study import q_alpha_sweep
    from rlvstab.config.loader import load_vehicle
    from rlvstab.studies.gains import load_result
    from rlvstab.studies.trim import default_winds_mps, trim_study

    v = load_vehicle()
    res, _ = load_result(v, "drl")
    d = trim_study(v, res, times_s=[288.0, 300.0]).to_dict()
    assert [c["label"] for c in d["cases"]] == ["t = 288 s", "t = 300 s"]
    for c in d["cases"]:
        assert {"t_s", "condition", "key_points", "corners", "curves", "corner_curves",
                "fin_max_deg", "tvc_max_deg"} <= set(c)
        assert len(c["corner_curves"]) == 2
    sw = q_alpha_sweep(trajectory_columns(res.trajectory), dict(res.trajectory.events),
                       default_winds_mps())
    qa = np.asarray(sw.q_alpha_pa_rad)
    assert qa.shape == (13, len(sw.t_s))
    # Eq. (57): a wind changes Q alpha; without wind it is the trajectory's own
    i0 = list(sw.wind_mps).index(0.0)
    np.testing.assert_allclose(qa[i0], res.trajectory["q_alpha_pa_rad"][:qa.shape[1]],
                               rtol=1e-6, atol=1e-6)


def test_negative_wind_grid_parses_as_written_in_the_issue(capsys):
    """``--wind -15:45:5`` (space, leading minus) is a value, not an option."""
    rc, out, err = run(capsys, "--t", "300", "--wind", "-15:-5:5")
    assert rc == 0, err
    assert "winds: 3 from -15 to -5 m/s" in out


def test_t_and_at_exclude_each_other(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["trim", "--t", "300", "--at", "reignition"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and len(err.strip().splitlines()) == 1 and "--at" in err
