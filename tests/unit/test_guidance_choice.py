"""The recovery guidance law by name (rlvstab.missions.laws) and its path into fly()."""

from __future__ import annotations

import pytest

from rlvstab.errors import ConfigError
from rlvstab.missions import load_mission
from rlvstab.missions.guidance import RECOVERY_LAWS
from rlvstab.missions.laws import GUIDANCES, guidance_of, with_guidance
from rlvstab.studies import Store, flights
from rlvstab.studies.store import content_key


def test_the_names_are_the_loop_s_laws():
    assert set(GUIDANCES) == set(RECOVERY_LAWS)


def test_with_guidance_changes_the_law_and_the_content_key_only():
    m = load_mission("drl")
    own = guidance_of(m)
    assert with_guidance(m, None) is m and with_guidance(m, own) is m
    other = next(g for g in GUIDANCES if g != own)
    o = with_guidance(m, other)
    assert guidance_of(o) == other and guidance_of(m) == own
    assert content_key(o) != content_key(m)
    assert o.replace(recovery=m.recovery) == m


def test_an_unknown_law_names_the_flag():
    with pytest.raises(ConfigError, match="--guidance.*allowed: convex, ctv, ctv-drag"):
        with_guidance(load_mission("drl"), "pid")


def test_fly_with_guidance_is_the_mission_with_that_law():
    store = Store()
    a = flights.fly(mission="drl", guidance="ctv", store=store)
    b = flights.fly(mission=with_guidance(load_mission("drl"), "ctv"), store=store)
    assert a is b   # one memo entry: the law is part of the mission's content
