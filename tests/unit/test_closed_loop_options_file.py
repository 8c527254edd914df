"""The closed loop's options file (``rlvstab/data/control/closed_loop.toml``).

Its tables are the one source of the keyword defaults of
:func:`rlvstab.missions.closed_loop.simulate_closed_loop` (read in SI, ``*_deg`` keys in
radians, the very floats ``math.radians`` gives), and a bad value in a copy of it is one
line naming the file and the dotted key
(:func:`rlvstab.config.closed_loop.closed_loop_defaults`).
"""

from __future__ import annotations

import inspect
import math
from pathlib import Path

import pytest
from fixtures.data_files import assert_reader_error

from rlvstab.config.closed_loop import closed_loop_defaults, closed_loop_path
from rlvstab.missions import closed_loop
from rlvstab.missions.closed_loop_attitude import ClosedLoopAttitude
from rlvstab.studies import schedules

ROOT = Path(__file__).resolve().parents[2]

#: The documented defaults (docs/closed-loop-design.md, items 1-4 and 2a).
DOCUMENTED = {
    "sigma_d_s": 0.2, "k_phi_s": 0.1, "alpha_limiter": True, "trim_margin": 0.8,
    "slew_rate_radps": math.radians(3.0), "thrust_gate_rad": math.radians(30.0),
    "terminal_hold_s": 1.0, "aero_authority_blend": (0.05, 0.2),
    "terminal_tilt_window_s": 3.0, "terminal_tilt_max_rad": math.radians(4.0),
    "reference_shaper": (3.0, 1.0, math.radians(20.0), math.radians(20.0)),
}


def test_the_packaged_file_holds_the_documented_values_bit_for_bit():
    values = closed_loop_defaults()
    assert values == DOCUMENTED
    for name, v in DOCUMENTED.items():     # the same floats, not merely close ones
        assert type(values[name]) is type(v), name
    text = closed_loop_path().read_text(encoding="utf-8")
    assert "slew_rate_deg_s = 3.0" in text and "rate_max_deg_s = 20.0" in text


def test_the_flights_defaults_are_the_files():
    """Also the schedules' entry point (what :func:`rlvstab.studies.flights.fly` calls and
    :func:`~rlvstab.studies.flights.canonical_options` reads), which passes its
    ``sigma_d_s`` on to the flight."""
    values = closed_loop_defaults()
    for fn in (closed_loop.simulate_closed_loop, closed_loop.closed_loop_ballistic_pad,
               ClosedLoopAttitude.__init__, schedules.simulate_closed_loop):
        params = inspect.signature(fn).parameters
        shared = [n for n in values
                  if n in params and params[n].default is not inspect.Parameter.empty]
        assert shared, fn
        for name in shared:
            assert params[name].default == values[name], (fn.__name__, name)
    assert closed_loop.REFERENCE_SHAPER == values["reference_shaper"]
    assert len(inspect.signature(closed_loop.simulate_closed_loop).parameters.keys()
               & values.keys()) == len(values) - 1       # thrust_gate_rad: the attitude's


def _edited(tmp_path, old, new, name="closed_loop.toml"):
    text = closed_loop_path().read_text(encoding="utf-8")
    assert old in text
    p = tmp_path / name
    p.write_text(text.replace(old, new, 1), encoding="utf-8")
    return p


def test_an_edited_copy_is_read_in_si(tmp_path):
    p = _edited(tmp_path, "terminal_tilt_max_deg = 4.0", "terminal_tilt_max_deg = 5.0")
    assert closed_loop_defaults(p)["terminal_tilt_max_rad"] == pytest.approx(
        math.radians(5.0))
    p2 = _edited(tmp_path, "aero_authority_blend = [0.05, 0.2]",
                 "aero_authority_blend = [0, 1]", "blend.toml")
    assert closed_loop_defaults(p2)["aero_authority_blend"] == (0.0, 1.0)


@pytest.mark.parametrize("old, new, key, allowed", [
    ("sigma_d_s = 0.2", "sigma_d_s = 0.0", "closed_loop.sigma_d_s", "(0, 10] s"),
    ("trim_margin = 0.8", "trim_margin = 1.2", "closed_loop.trim_margin", "(0, 1]"),
    ("alpha_limiter = true", "alpha_limiter = 1", "closed_loop.alpha_limiter",
     "true or false"),
    ("terminal_tilt_max_deg = 4.0", "terminal_tilt_max_deg = 90.0",
     "closed_loop.terminal_tilt_max_deg", "(0, 90) deg"),
    ("aero_authority_blend = [0.05, 0.2]", "aero_authority_blend = [0.2, 0.05]",
     "closed_loop.aero_authority_blend", "0 <= lo < hi"),
    ("aero_authority_blend = [0.05, 0.2]", "aero_authority_blend = 0.05",
     "closed_loop.aero_authority_blend", "a list [lo, hi]"),
    ("k_phi_s = 0.1", "k_phi_s = 0.1\nk_phi = 0.2", "closed_loop.k_phi", "allowed"),
    ("acc_max_deg_s2 = 20.0", "acc_max_deg_s2 = -1.0", "reference_shaper.acc_max_deg_s2",
     "deg/s^2"),
    ("wn_radps = 3.0 ", "# wn_radps = 3.0 ", "reference_shaper.wn_radps", "missing key"),
    ("[reference_shaper]", "[reference_shapers]", "reference_shapers", "allowed"),
])
def test_a_bad_value_is_one_line_naming_the_file_and_the_key(tmp_path, old, new, key, allowed):
    assert_reader_error(closed_loop_defaults, _edited(tmp_path, old, new), key, allowed)


def test_the_file_is_listed_in_the_readme_and_the_configuration_notes():
    for doc in ("README.md", "docs/configuration.md"):
        text = (ROOT / doc).read_text(encoding="utf-8")
        assert "rlvstab/data/control/closed_loop.toml" in text, doc
        assert "closed_loop_defaults" in text, doc
