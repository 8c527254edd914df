"""RTLS boostback sequencing (Sec. III.A) and its closed-loop variant, the burn started with
the fast flip (``[boostback] closed_loop_flip_rate_deg_s``, docs/closed-loop-design.md).
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import pytest

from rlvstab.cli import main
from rlvstab.config.loader import load_vehicle
from rlvstab.errors import ConfigError
from rlvstab.guidance.flip import boostback_schedule
from rlvstab.missions.closed_loop_attitude import boostback_window
from rlvstab.missions.config import load_mission
from rlvstab.missions.guidance import MissionGuidance
from rlvstab.missions.runner import build_setup
from rlvstab.missions.setup import BOOSTBACK, EXO

D = math.radians


def test_schedule_of_the_paper_burns_after_the_flip():
    """25 -> 180 deg at 10 deg/s from 115 s: the flip ends at 130.5 s, the 30 s burn
    follows it."""
    assert boostback_schedule(115.0, D(25.0), D(180.0), D(10.0), 30.0) == pytest.approx(
        (115.0, 130.5, 130.5, 160.5))


def test_schedule_with_the_burn_in_the_flip_keeps_the_burn_duration():
    """The same propellant (30 s at the same thrust), the burn started with the flip."""
    t0, t_burn, t_flip_end, t_end = boostback_schedule(115.0, D(25.0), D(180.0), D(25.0),
                                                       30.0, burn_in_flip=True)
    assert (t0, t_burn, t_end) == pytest.approx((115.0, 115.0, 145.0))
    assert t_flip_end == pytest.approx(115.0 + 155.0 / 25.0)


def test_packaged_rtls_burns_through_its_flip_in_closed_loop_only():
    bb = load_mission("rtls").boostback
    assert bb.closed_loop_flip_rate_radps == pytest.approx(D(25.0))
    assert bb.burn_in_flip(True) and not bb.burn_in_flip(False)
    assert bb.flip_rate(True) == pytest.approx(D(25.0))
    assert bb.flip_rate(False) == pytest.approx(D(10.0))       # perfect attitude: the paper's
    none = dataclasses.replace(bb, closed_loop_flip_rate_radps=float("nan"))
    assert not none.burn_in_flip(True) and none.flip_rate(True) == bb.flip_rate_radps


@pytest.fixture(scope="module")
def rtls_setup():
    vehicle = load_vehicle()
    mission = load_mission("rtls")
    return vehicle, mission, build_setup(vehicle, mission)


def _commands(setup, closed_loop, times):
    g = MissionGuidance(setup, False, True, D(60.0), 0.0, closed_loop=closed_loop)
    s = (*setup.r_launch_e, 0.0, 0.0, 0.0)      # the state does not enter before recovery
    return {t: g.command(t, s, 1.0e4, (0.0, 0.0, 0.0)) for t in times}


def test_guidance_lights_the_boostback_engine_with_the_flip_in_closed_loop(rtls_setup):
    """Closed loop: 600 kN from the start of the flip (115 s), the pitch ramping at 25
    deg/s to 180 deg, the burn over at 145 s; perfect attitude: the engine off through the
    flip (10 deg/s) and the burn from 130.5 s to 160.5 s (the paper's sequence, unchanged).
    The allocation's mode-6 window is the closed-loop schedule."""
    vehicle, mission, setup = rtls_setup
    theta_sep = mission.ascent.reference(mission.meco_s)[0]
    times = (114.9, 115.5, 117.0, 125.0, 144.9, 145.1, 131.0, 160.4, 160.6)
    cl = _commands(setup, True, times)
    pa = _commands(setup, False, times)
    assert cl[114.9].thrust_n == 0.0 and cl[114.9].phase == EXO
    for t in (115.5, 117.0):
        assert cl[t].thrust_n == mission.boostback.thrust_n and cl[t].phase == BOOSTBACK
        assert cl[t].theta_rad == pytest.approx(theta_sep + D(25.0) * (t - 115.0))
    assert cl[125.0].theta_rad == pytest.approx(math.pi) and cl[144.9].phase == BOOSTBACK
    assert cl[145.1].thrust_n == 0.0 and cl[145.1].phase == EXO
    for t in (115.5, 117.0, 125.0):
        assert pa[t].thrust_n == 0.0 and pa[t].phase == EXO
    assert pa[131.0].phase == BOOSTBACK and pa[160.4].phase == BOOSTBACK
    assert pa[160.6].phase == EXO and pa[131.0].theta_rad == math.pi
    t0, t_end = boostback_window(mission)
    assert (t0, t_end) == pytest.approx((115.0, 145.0), abs=1e-9)


def _rtls_copy(tmp_path, old, new):
    src = Path(load_mission("rtls").source)
    text = src.read_text()
    text = re.sub(r'profile = "[^"]*"', f'profile = "{src.parent.parent}/ascent/'
                  'ascent_profile.csv"', text)
    assert old in text
    (tmp_path / "r.toml").write_text(text.replace(old, new, 1))
    return str(tmp_path / "r.toml")


@pytest.mark.parametrize("value, allowed", [("0.0", "(0, 90] deg/s"),
                                            ("120.0", "(0, 90] deg/s"),
                                            ("true", "a finite number in (0, 90] deg/s")])
def test_bad_closed_loop_flip_rate_is_one_line_and_exits_2(tmp_path, capsys, value,
                                                            allowed):
    path = _rtls_copy(tmp_path, "closed_loop_flip_rate_deg_s = 25.0",
                      f"closed_loop_flip_rate_deg_s = {value}")
    with pytest.raises(ConfigError) as err:
        load_mission(path)
    msg = str(err.value)
    key = "boostback.closed_loop_flip_rate_deg_s"
    assert msg.startswith(f"{path}: {key}: ") and allowed in msg and "\n" not in msg
    assert err.value.key == key
    rc = main(["simulate", "--mission", path])
    out = capsys.readouterr().err
    assert rc == 2 and key in out and out.strip().count("\n") == 0, out


def test_without_the_key_the_closed_loop_flies_the_paper_sequence(tmp_path):
    path = _rtls_copy(tmp_path, "closed_loop_flip_rate_deg_s = 25.0", "")
    m = load_mission(path)
    assert not m.boostback.burn_in_flip(True)
    assert boostback_window(m) == pytest.approx((115.0, 115.0 + 155.0 / 10.0 + 30.0),
                                                abs=0.1)
