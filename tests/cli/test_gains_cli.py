"""``rlvstab gains``: CSV columns, the pole-placement closed form on the written rows, the
JSON document, key times, figures, --iterate and one-line errors (exit code 2)."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from rlvstab import cli
from rlvstab.studies import flights

REQUIRED = ("t_s, q_pa, mach, alpha_eff_deg, thrust_n, mass_kg, x_cg_m, x_cp_m, j_n_kgm2, "
            "c_n_alpha_per_rad, mu_alpha, mu_f, mu_alpha_prime, mu_c, mu_t, kp, kd, "
            "gain_margin_db, phase_margin_deg, mode").split(", ")


#: A private mission cache for this module (tests/cli/conftest.py).
pytestmark = pytest.mark.usefixtures("module_cache")


def run(capsys, *args):
    rc = cli.main(["gains", *args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def _rows(path):
    with open(path, newline="") as fh:
        r = csv.DictReader(fh)
        return r.fieldnames, [{k: float(v) for k, v in row.items()} for row in r]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The default command (closed-loop DRL, w_n = 4 rad/s, zeta = 0.8: the flight the
    session's other command-line tests store in its cache) writing CSV and JSON."""
    d = tmp_path_factory.mktemp("gains")
    rc = cli.main(["gains", "--csv", str(d / "g.csv"), "--json", str(d / "g.json")])
    assert rc == 0
    return d


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    """A non-default design (w_n = 3 rad/s, zeta = 0.7) on the perfect-attitude flight
    (the closed loop would fly its own schedule: another closed-loop design)."""
    d = tmp_path_factory.mktemp("gains-designed")
    rc = cli.main(["gains", "--wn", "3", "--zeta", "0.7", "--attitude", "perfect",
                   "--csv", str(d / "g.csv"), "--json", str(d / "g.json")])
    assert rc == 0
    return d


@pytest.mark.parametrize("case, wn, zeta", [("written", 4.0, 0.8), ("designed", 3.0, 0.7)])
def test_csv_has_the_issue_columns_and_reproduces_the_pole_placement(request, case, wn, zeta):
    names, rows = _rows(request.getfixturevalue(case) / "g.csv")
    assert [n for n in REQUIRED if n not in names] == []
    assert len(rows) > 3000                        # the whole 10 Hz schedule, not key times
    mu = np.array([r["mu_alpha_prime"] for r in rows])
    kp = np.array([r["kp"] for r in rows])
    kd = np.array([r["kd"] for r in rows])
    # Eq. (52): s^2 + kd s + kp - mu' = s^2 + 2 zeta wn s + wn^2
    np.testing.assert_allclose(kp, wn * wn + mu, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(kd, 2 * zeta * wn, rtol=1e-9)
    # Eq. (33) on the written rows
    mua = np.array([r["mu_alpha"] for r in rows])
    muf = np.array([r["mu_f"] for r in rows])
    np.testing.assert_allclose(mu, mua + muf, rtol=1e-8, atol=1e-8)   # 10 digits written


def test_csv_physics_launch_unstable_tvc_then_open_loop(written):
    _, rows = _rows(written / "g.csv")
    t = np.array([r["t_s"] for r in rows])
    q = np.array([r["q_pa"] for r in rows])
    mode = np.array([r["mode"] for r in rows])
    i = int(np.argmax(np.where(t < 110, q, -1)))
    # Fig. 8a: without fins the booster is aerodynamically unstable at launch max Q, and the
    # fins hardly change it (mu_alpha' ~ mu_alpha)
    assert rows[i]["mu_alpha"] > 0 and rows[i]["x_cp_m"] > rows[i]["x_cg_m"]
    assert abs(rows[i]["mu_f"]) < 0.2 * rows[i]["mu_alpha"]
    # Table 3: TVC until MECO (110 s), open loop until separation (112 s)
    assert set(mode[(t > 1) & (t < 109.9)]) == {0}
    assert set(mode[(t > 110.05) & (t < 111.95)]) == {1}
    # an open-loop-unstable plant has a gain-reduction margin (negative dB) = mu/kp
    r = rows[i]
    assert r["gain_margin_db"] == pytest.approx(20 * math.log10(r["mu_alpha_prime"] / r["kp"]),
                                                rel=1e-6)


def test_json_is_the_report_gains_mapping(written, designed):
    mine = json.loads((designed / "g.json").read_text())
    assert mine["wn_radps"] == 3.0 and mine["zeta"] == 0.7
    assert "drl mission, perfect attitude" in mine["trajectory"]
    doc = json.loads((written / "g.json").read_text())
    for k in ("wn_radps", "zeta", "sigma_d_s", "schedule", "poles", "thresholds", "phases",
              "key_times_s", "phase_minima", "flagged_regions", "trajectory"):
        assert k in doc, k
    assert doc["wn_radps"] == 4.0 and doc["zeta"] == 0.8 and doc["sigma_d_s"] == 0.2
    assert doc["thresholds"] == {"gain_margin_db": 6.0, "phase_margin_deg": 30.0}
    n = len(doc["schedule"]["t_s"])
    assert len(doc["poles"]["real"]) == n and len(doc["poles"]["real"][0]) == 3
    # the third pole of Eq. (52) is the filter's -1/sigma_d
    assert doc["poles"]["real"][0][2] == pytest.approx(-5.0)
    assert [p["name"] for p in doc["phase_minima"]] == [p[0] for p in doc["phases"]]
    assert "drl mission, closed-loop attitude" in doc["trajectory"]      # the default
    for f in doc["flagged_regions"]:
        assert f["t_start_s"] <= f["t_end_s"] and f["reason"]


def test_table_lists_the_key_times_and_phase_minima(capsys):
    rc, out, _ = run(capsys)
    assert rc == 0
    for name in ("lift-off+", "max Q", "MECO-", "separation", "re-entry", "re-ignition",
                 "max rec. Q-alpha", "touchdown-"):
        assert name in out, name
    assert "minimum margins per phase" in out and "flagged regions" in out
    first = out.splitlines()[0]        # which trajectory: mission, attitude, guidance
    assert first.startswith("trajectory: drl mission, closed-loop attitude, ")
    assert " guidance" in first and "python-control check: off" in out


def test_verify_checks_against_python_control(capsys):
    rc, out, _ = run(capsys, "--verify", "3")
    assert rc == 0
    line = next(ln for ln in out.splitlines() if ln.startswith("python-control check"))
    err = float(line.rsplit(" ", 1)[1])
    assert err < 1e-6


def test_plot_writes_a_png(capsys, tmp_path):
    p = tmp_path / "fig8.png"
    rc, _, _ = run(capsys, "--plot", str(p))
    assert rc == 0
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, flag", [
    (["--wn", "0"], "--wn"), (["--zeta", "-1"], "--zeta"), (["--wn", "nan"], "--wn"),
    (["--mission", "nosuch"], "--mission"), (["--plot", "x.jpg"], "--plot"),
    (["--verify", "-1"], "--verify"), (["--iterate", "--max-iter", "0"], "--max-iter"),
])
def test_bad_input_is_one_line_exit_2(capsys, tmp_path, args, flag):
    rc, out, err = run(capsys, *args)
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and flag in err
    assert not list(tmp_path.iterdir())


def test_a_file_that_is_not_a_mission_is_one_line_exit_2(capsys, tmp_path):
    bad = tmp_path / "notes.toml"
    bad.write_text('title = "not a mission"\n')
    rc, _, err = run(capsys, "--mission", str(bad), "--csv", str(tmp_path / "g.csv"))
    assert rc == 2 and len(err.strip().splitlines()) == 1 and str(bad) in err
    assert not (tmp_path / "g.csv").exists()


def test_a_mission_without_trajectory_is_one_line_exit_2(capsys, monkeypatch):
    from rlvstab.sim.trajectory import Trajectory
    from rlvstab.studies import flights

    class Empty:
        trajectory = Trajectory(time_s=np.array([0.0]), columns={}, events={}, phases=[],
                                meta={})
        meta = {}
        landed = False

    monkeypatch.setattr(flights, "fly", lambda *a, **k: Empty())
    rc, _, err = run(capsys)
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "no trajectory to schedule on" in err


def test_a_failing_simulation_is_one_line_exit_2(capsys, monkeypatch):
    from rlvstab.errors import SimulationError
    from rlvstab.studies import flights

    def boom(*a, **k):
        raise SimulationError("non-finite state at t = 12 s")

    monkeypatch.setattr(flights, "fly", boom)
    rc, _, err = run(capsys)
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "non-finite" in err


def test_iterate_without_closed_loop_says_so(capsys, monkeypatch):
    monkeypatch.setattr(flights, "closed_loop_available", lambda: False)
    rc, _, err = run(capsys, "--iterate")
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "closed-loop" in err


def test_closed_loop_attitude_falls_back_when_unavailable(capsys, monkeypatch):
    monkeypatch.setattr(flights, "closed_loop_available", lambda: False)
    rc, out, _ = run(capsys, "--attitude", "closed-loop")
    assert rc == 0 and "not available: perfect attitude used instead" in out


@pytest.mark.skipif(not flights.closed_loop_available(), reason="no closed-loop simulator")
def test_iterate_reports_iterations_and_change(capsys, tmp_path):
    rc, out, _ = run(capsys, "--iterate", "--max-iter", "1", "--json", str(tmp_path / "i.json"))
    assert rc in (0, 1)                      # 1: not converged within --max-iter
    line = next(ln for ln in out.splitlines() if ln.startswith("iterations:"))
    assert "1 closed-loop simulation" in line
    doc = json.loads((tmp_path / "i.json").read_text())
    assert len(doc["iterations"]) == 1 and doc["converged"] is (rc == 0)
    assert doc["iterations"][0]["stiffness_error_wn2"] >= 0
    assert "closed-loop attitude" in doc["trajectory"]
    assert "after 1 design iteration" in doc["trajectory"]


def test_report_data_builds_the_stability_section():
    from rlvstab.analysis.gain_study import analyse
    from rlvstab.config.loader import load_vehicle
    from rlvstab.reporting.sections import stability_section
    from rlvstab.studies.gains import load_result

    v = load_vehicle()
    res, _ = load_result(v, "drl")
    ga = analyse(v, res, 4.0, 0.8)
    data = ga.to_dict()
    assert data["wn_radps"] == 4.0 and np.asarray(data["poles"]["poles"]).dtype.kind == "c"
    sec = stability_section(ga)
    assert sec.status == "ok", sec.error
