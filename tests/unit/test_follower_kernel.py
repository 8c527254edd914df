"""The numba-compiled convex follower command is the Python command (issue 12, speed): the
same floats on random states, plans and commands in force, the same whole severe-gust
flight, bit for bit; other models (a user's coefficient function) stay in Python."""

from __future__ import annotations

import math
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from rlvstab.config.loader import load_vehicle
from rlvstab.guidance.convex import follower as fol
from rlvstab.guidance.convex.problem import DescentSpec
from rlvstab.missions.config import load_mission
from rlvstab.missions.runner import build_setup, simulate_mission
from rlvstab.studies.store import Store
from rlvstab.vehicle.compiled import numba_available

fk = pytest.importorskip("rlvstab.guidance.convex.follower_kernel")
if not numba_available():
    pytest.skip("numba not installed", allow_module_level=True)


@pytest.fixture(scope="module")
def setup():
    return build_setup(load_vehicle(), load_mission("drl"))


@pytest.fixture(scope="module")
def kernel():
    if not fk.linalg_agrees():
        pytest.skip("numba's BLAS/LAPACK differ from numpy's here: the Python path is kept")
    return fk._compiled()[0]


def _spec(setup) -> DescentSpec:
    return DescentSpec(isp_s=setup.engine.isp_s, thrust_min_n=setup.thrust_min_n,
                       thrust_max_n=setup.thrust_max_n, dry_mass_kg=setup.m_dry_kg,
                       s_ref_m2=setup.env.s_ref, touchdown_speed_mps=1.0)


#: follower settings the random cases draw from: the default, the closed loop's terminal
#: settings (flare, its turn-rate bound closing from 20 m, wind feed-forward, gains held
#: from 4.5 s, the air-relative turn faded in over 0.5-2 kPa, the inversion pulled towards
#: the plan), inertial following
SETTINGS = (fol.FollowerSettings(),
            fol.FollowerSettings(flare_height_m=50.0, flare_turn_rate_radps=math.radians(3.0),
                                 flare_turn_rate_height_m=20.0, wind_feedforward_height_m=50.0,
                                 terminal_gain_floor_s=4.5,
                                 cone_margin_rad=math.radians(4.0), air_relative_q_low_pa=500.0,
                                 air_relative_q_high_pa=2000.0, inversion_prior_plan=True),
            fol.FollowerSettings(air_relative=False, terminal_gain_floor_s=0.0))


def _plan(rng, t_end):
    """A plan's nodes (the follower reads times, u, r, v): descending base first towards
    the pad, some nodes without thrust."""
    n = int(rng.integers(5, 41))
    t = np.concatenate([[0.0], np.sort(rng.uniform(0.0, t_end, n - 2)), [t_end]])
    v = np.column_stack([rng.normal(0.0, 30.0, n), rng.normal(0.0, 30.0, n),
                         -np.linspace(rng.uniform(50.0, 1500.0), 1.0, n)])
    u = -v / np.linalg.norm(v, axis=1)[:, None] * rng.uniform(5.0, 60.0, (n, 1)) \
        + rng.normal(0.0, 3.0, (n, 3))
    u[rng.random(n) < 0.1] = 0.0
    r = np.column_stack([rng.normal(0.0, 500.0, n), rng.normal(0.0, 500.0, n),
                         np.linspace(rng.uniform(100.0, 25e3), 0.0, n)])
    return fol._Active(SimpleNamespace(t_s=t, u_mps2=u, r_m=r, v_mps=v), 0.0)


def _case(rng, setup, spec):
    """Arguments of ``follow_command``: from the deck to 30 km, base first in gusts, the
    command in force near the air flow (or none: ignition), before, in and past the plan,
    blending from a previous plan or not."""
    t_end = rng.uniform(20.0, 110.0)
    act = _plan(rng, t_end)
    act.t0_s = float(rng.uniform(250.0, 300.0))
    prev = _plan(rng, t_end * rng.uniform(0.9, 1.1)) if rng.random() < 0.5 else None
    if prev is not None:
        prev.t0_s = act.t0_s - float(rng.uniform(0.0, 6.0))
    t_s = act.t0_s + float(rng.uniform(-1.0, t_end + 5.0))
    t_switch = t_s - float(rng.uniform(0.0, 2.0)) if prev is not None else -math.inf
    h = float(rng.choice([rng.uniform(-1.0, 60.0), rng.uniform(0.0, 600.0),
                          rng.uniform(0.0, 30e3)]))
    r = (float(rng.normal(0.0, 50.0)), float(rng.normal(0.0, 50.0)), h)
    speed = rng.uniform(0.5, 1500.0)
    d = np.array([0.0, 0.0, -1.0]) + rng.normal(0.0, 0.4, 3)
    v = tuple((speed * d / np.linalg.norm(d)).tolist())
    wind = tuple(rng.normal(0.0, 12.0, 3).tolist()) if rng.random() < 0.8 else (0.0, 0.0, 0.0)
    m = float(rng.uniform(8e3, 13e3))
    g = tuple((np.array([0.0, 0.0, -9.8]) + rng.normal(0.0, 0.01, 3)).tolist())
    has_e, has_thrust = rng.random() < 0.85, rng.random() < 0.85
    va = np.array(v) - np.array(wind)
    e = -va / np.linalg.norm(va) + rng.normal(0.0, 0.2, 3)
    e = tuple((e / np.linalg.norm(e)).tolist())
    thrust = float(rng.uniform(0.9 * spec.thrust_min_n, 1.05 * spec.thrust_max_n))
    t_cmd = t_s - float(rng.choice([0.1, 3.0, 30.0])) if rng.random() < 0.9 else -math.inf
    cmd = (e, has_e, thrust, has_thrust, t_cmd)
    st = SETTINGS[int(rng.integers(len(SETTINGS)))]
    prm = fol.ConvexDescentGuidance.parameters(SimpleNamespace(settings=st,
                                                               socp=SimpleNamespace(spec=spec)))
    t_final = act.t0_s + t_end

    def plans(arrays):
        nodes = (lambda a: a.node_arrays()) if arrays else (lambda a: a.node_lists())
        other = act if prev is None else prev
        return (nodes(act), act.t0_s, nodes(other), other.t0_s, prev is not None,
                t_switch, t_final)

    return (t_s, r, v, wind, m, g), plans, cmd, prm


def _bits(out):
    e, thrust, *counts = out
    return np.array([*e, thrust]).view(np.int64).tolist(), counts


def test_compiled_command_is_the_python_command_bit_for_bit(setup, kernel):
    """On 600 random cases the compiled command gives the Python command's direction,
    thrust and counter increments, float for float (both branches of each limit seen)."""
    spec = _spec(setup)
    atm, coef = setup.env.density_sound, setup.stage_coefficients
    dens_args, coef_args = atm.__self__.kernel_args(), coef.__self__.kernel_args()
    rng = np.random.default_rng(12)
    seen = np.zeros(3, dtype=int)
    for _ in range(600):
        state, plans, cmd, prm = _case(rng, setup, spec)
        py = fol.follow_command(*state, plans(False), cmd, prm, atm, (), coef, (), True,
                                fol.bisect_right)
        nb = kernel(*state, plans(True), cmd, prm, dens_args, coef_args)
        assert _bits(nb) == _bits(py)
        seen += py[2:]
    assert np.all(seen > 5) and np.all(seen < 590), seen


def test_compiled_linear_algebra_is_numpys(kernel):
    """The command's damped solves and the response's product, compiled (numba's BLAS and
    LAPACK calls), equal numpy's: the probe the kernel is enabled by holds here."""
    assert fk.linalg_agrees()
    gain = np.eye(3) + np.array([[-40.0, 3.0, 0.5], [2.0, -38.0, 1.0], [0.1, 0.2, 0.3]])
    basis = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
    args = (gain, np.array([1.0, -2.0, 0.5]), basis, np.ones((2, 3)), basis, 0.25)
    for a, b in zip(fk._compiled()[1](*args), fk.linalg_probe(*args)):
        assert np.array_equal(a, b)


def test_other_models_take_the_python_command(setup, monkeypatch):
    """A coefficients function that is not an AeroTable's (a user's model) or another
    atmosphere gets no compiled command: the follower stays on the Python path."""
    monkeypatch.setitem(fol._PYTHON_COMMANDS, "n", fk.COMPILE_COLD_AFTER_COMMANDS)
    atm, coef = setup.env.density_sound, setup.stage_coefficients
    assert fk.compiled_command(SimpleNamespace(atmosphere=atm, coefficients=coef)) is not None
    mine = SimpleNamespace(atmosphere=atm, coefficients=lambda a, m: coef(a, m))
    assert fk.compiled_command(mine) is None
    assert fk.compiled_command(SimpleNamespace(atmosphere=lambda h: atm(h),
                                               coefficients=coef)) is None
    assert fk.compiled_command(SimpleNamespace(atmosphere=atm, coefficients=None)) is None


def test_compiled_command_waits_for_enough_python_commands(monkeypatch):
    """The first flight of a process stays in Python, numba loaded or not (loading the
    compiled command costs more than a flight saves); once the process has given
    COMPILE_AFTER_COMMANDS Python commands (fewer than one flight's) it loads the kernel
    if numba's disk cache holds it (or this process compiled it), and compiles it only
    after COMPILE_COLD_AFTER_COMMANDS (more than a report's process gives: the first
    report after an install stays in Python)."""
    assert "numba" in sys.modules
    state = {"disk": False}
    monkeypatch.setattr(fk, "_compiled",
                        lambda: (SimpleNamespace(signatures=[]), SimpleNamespace(signatures=[])))
    monkeypatch.setattr(fk, "on_disk", lambda d: state["disk"])
    for n, disk, use in ((0, True, False), (fk.COMPILE_AFTER_COMMANDS - 1, True, False),
                         (fk.COMPILE_AFTER_COMMANDS, True, True),
                         (fk.COMPILE_AFTER_COMMANDS, False, False),
                         (fk.COMPILE_COLD_AFTER_COMMANDS - 1, False, False),
                         (fk.COMPILE_COLD_AFTER_COMMANDS, False, True)):
        monkeypatch.setitem(fol._PYTHON_COMMANDS, "n", n)
        state["disk"] = disk
        assert fk.use_compiled() is use, (n, disk)
    assert fk.COMPILE_AFTER_COMMANDS < 800        # a severe DRL flight gives ~900
    # a report's process flies at most about a dozen convex flights of up to ~1 100
    # commands: it never compiles them; a campaign worker does after some 50 flights
    assert 30 * 1100 < fk.COMPILE_COLD_AFTER_COMMANDS <= 100 * 1000


def test_whole_severe_flight_is_bit_identical(kernel, monkeypatch):
    """The default DRL (convex guidance, perfect attitude) in severe gusts flown with the
    Python and with the compiled command: every column of the trajectory is the same
    float, and the compiled flight made its commands compiled."""
    vehicle, mission, store = load_vehicle(), load_mission("drl"), Store()
    monkeypatch.setitem(fol._PYTHON_COMMANDS, "n", fk.COMPILE_COLD_AFTER_COMMANDS)
    calls = {"n": 0}
    chosen = fk.compiled_command

    def counted(guidance):
        k = chosen(guidance)
        assert k is not None

        def run(*a):
            calls["n"] += 1
            return k(*a)
        return run

    flown = []
    from rlvstab.missions import convex_law
    for choose in (lambda g: None, counted):
        monkeypatch.setattr(convex_law, "_compiled_command", choose)
        flown.append(simulate_mission(vehicle, mission, wind="severe", seed=3, store=store))
    a, b = (r.trajectory for r in flown)
    assert calls["n"] > 500
    assert a.names == b.names and a.time_s.size == b.time_s.size > 3000
    for name in a.names:
        assert np.array_equal(a[name], b[name], equal_nan=True), name
    assert flown[0].indicators["landed"] and flown[1].indicators["landed"]
