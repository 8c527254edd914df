"""The convex guidance's fast paths give the numpy formulas' values to the bit (issue 12,
speed): the follower's per-step float arithmetic on 3-vectors and the aerodynamic response
of the body axis (Eq. 13), each checked against the vectorised numpy expression it
replaces, on the reference booster's first-stage table and atmosphere.  Bitwise, not to a
tolerance: the flights must not change when the arithmetic gets faster.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlvstab.config.loader import load_vehicle
from rlvstab.guidance.convex import follower as fol
from rlvstab.guidance.convex.aero import direction_response, direction_response_pair
from rlvstab.missions.config import load_mission
from rlvstab.missions.runner import build_setup


@pytest.fixture(scope="module")
def models():
    setup = build_setup(load_vehicle(), load_mission("drl"))
    return setup.stage_coefficients, setup.env.density_sound, setup.env.s_ref


def _unit(x):
    return x / np.linalg.norm(x)


def _near(rng, axis, max_rad):
    """A unit vector within ``max_rad`` of the unit ``axis``."""
    return _unit(axis + math.tan(rng.uniform(0.0, max_rad)) * _unit(rng.normal(size=3)))


def test_float_vector_helpers_are_numpys_expressions():
    rng = np.random.default_rng(7)
    for _ in range(2000):
        a, b, u = (rng.normal(size=3) * rng.uniform(0.01, 1e3) for _ in range(3))
        ta, tb, tu = (tuple(x.tolist()) for x in (a, b, u))
        assert fol._dot3(ta, tb) == float(a @ b)
        assert fol._norm3(ta) == float(np.linalg.norm(a))
        assert np.array_equal(fol._cross3(ta, tb), np.cross(a, b))
        ea, eb = _unit(a), _unit(b)
        step = rng.uniform(0.0, 1.0)
        e, ang = fol._rotate_towards3(tuple(ea.tolist()), tuple(eb.tolist()), step)
        e_np, ang_np = fol.rotate_towards(ea, eb, step)
        assert np.array_equal(e, e_np) and ang == ang_np
        assert np.array_equal(fol._air_relative3(tu, ta, tb, 30.0),
                              fol.air_relative_command(u, a, b, 30.0))
    # the reversed target turns about a normal in both
    e, _ = fol._rotate_towards3((0.0, 0.0, 1.0), (0.0, 0.0, -1.0), 0.1)
    assert np.array_equal(e, fol.rotate_towards([0.0, 0.0, 1.0], [0.0, 0.0, -1.0], 0.1)[0])


def test_direction_response_pair_is_the_vectorised_response(models):
    """Base-first flows (thrust axis within 35 deg of -v_air) from the deck to 30 km, Mach
    0.1-4.5, and the command-in-force axis near the plan's: accelerations and the
    derivative ``D`` equal :func:`direction_response`'s to the bit."""
    coefficients, atmosphere, s_ref = models
    rng = np.random.default_rng(11)
    for _ in range(400):
        height = rng.uniform(0.0, 30e3)
        v_air = _near(rng, np.array([0.0, 0.0, -1.0]), 1.2) * rng.uniform(30.0, 1500.0)
        e_p = _near(rng, -_unit(v_air), math.radians(35.0))
        e_c = _near(rng, e_p, math.radians(5.0))
        mass = rng.uniform(8e3, 13e3)
        acc, jac = direction_response(height, v_air, mass, np.array([e_c, e_p]), s_ref,
                                      atmosphere, coefficients)
        a_c, a_p, jac2 = direction_response_pair(height, tuple(v_air.tolist()), mass,
                                                 tuple(e_c.tolist()), tuple(e_p.tolist()),
                                                 s_ref, atmosphere, coefficients)
        assert np.array_equal(acc[0], a_c) and np.array_equal(acc[1], a_p)
        assert np.array_equal(jac, jac2)
    # outside the air: zero response in both
    a_c, a_p, jac2 = direction_response_pair(1e6, (0.0, 0.0, -10.0), 1e4, (0.0, 0.0, 1.0),
                                             (0.0, 0.0, 1.0), s_ref, lambda h: (0.0, 300.0),
                                             coefficients)
    assert a_c == a_p == (0.0, 0.0, 0.0) and not np.any(jac2)
