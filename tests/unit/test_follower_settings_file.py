"""The follower's settings file (``rlvstab/data/guidance/follower.toml``).

Its ``[follower]`` table is the one source of :class:`FollowerSettings`' defaults (read in
SI, ``*_deg`` keys in radians), and a bad value in a copy of it is one line naming the
file and the dotted key (:func:`rlvstab.config.follower.follower_defaults`).
"""

from __future__ import annotations

import dataclasses
import math

import pytest
from fixtures.data_files import assert_reader_error

from rlvstab.config.follower import follower_defaults, follower_path
from rlvstab.errors import ConfigError
from rlvstab.guidance.convex.follower import FollowerSettings


def test_the_packaged_file_gives_every_default_of_the_follower():
    values = follower_defaults()
    fields = {f.name for f in dataclasses.fields(FollowerSettings)}
    assert set(values) == fields
    default = FollowerSettings()
    for name in fields:
        assert getattr(default, name) == values[name], name
    text = follower_path().read_text(encoding="utf-8")
    assert "cone_margin_deg = 3.0" in text and "terminal_tilt_deg = 25.0" in text
    assert values["cone_margin_rad"] == math.radians(3.0)          # degrees at the edge
    assert values["flare_turn_rate_radps"] == math.inf              # the key is absent


def _edited(tmp_path, old, new, name="follower.toml"):
    text = follower_path().read_text(encoding="utf-8")
    assert old in text
    p = tmp_path / name
    p.write_text(text.replace(old, new), encoding="utf-8")
    return p


def test_an_edited_copy_is_read_in_si(tmp_path):
    p = _edited(tmp_path, "replan_period_s = 6.0", "replan_period_s = 4.0")
    p2 = _edited(tmp_path, "# flare_turn_rate_deg_s = 3.0", "flare_turn_rate_deg_s = 3.0",
                 "flare.toml")
    assert follower_defaults(p)["replan_period_s"] == 4.0
    assert follower_defaults(p2)["flare_turn_rate_radps"] == pytest.approx(math.radians(3.0))
    # the edited file's settings build a follower as the packaged ones do
    assert FollowerSettings(**follower_defaults(p)).replan_period_s == 4.0


@pytest.mark.parametrize("old, new, key, allowed", [
    ("replan_period_s = 6.0", "replan_period_s = -1.0", "follower.replan_period_s",
     "(0, 600] s"),
    ("max_iter = 4", "max_iter = 2.5", "follower.max_iter", "integer"),
    ("air_relative = true", "air_relative = 1", "follower.air_relative", "true or false"),
    ("t_go_factors = [1.0, 1.08, 0.93, 1.17, 0.86]", "t_go_factors = [1.0, -0.5]",
     "follower.t_go_factors", "a non-empty list of finite numbers > 0"),
    ("blend_s = 1.0", "blend_s = 1.0\nblend_seconds = 2.0", "blend_seconds", "allowed"),
    ("air_relative_q_high_pa = 0.0", "air_relative_q_high_pa = -5.0",
     "follower.air_relative_q_high_pa", "[0, 1e+06] Pa"),
])
def test_a_bad_value_is_one_line_naming_the_file_and_the_key(tmp_path, old, new, key, allowed):
    assert_reader_error(follower_defaults, _edited(tmp_path, old, new), key, allowed)


def test_a_fade_that_does_not_rise_is_one_line(tmp_path):
    p = _edited(tmp_path, "air_relative_q_low_pa = 0.0", "air_relative_q_low_pa = 50.0")
    p.write_text(p.read_text(encoding="utf-8").replace(
        "air_relative_q_high_pa = 0.0", "air_relative_q_high_pa = 10.0"), encoding="utf-8")
    with pytest.raises(ConfigError) as exc:
        follower_defaults(p)
    msg = str(exc.value)
    assert len(msg.splitlines()) == 1 and "follower.air_relative_q_high_pa" in msg
    assert "above air_relative_q_low_pa" in msg
