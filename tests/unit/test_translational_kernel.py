"""The numba-compiled perfect-attitude step is the Python step: the same right-hand side
(Eq. 7 in ECEF with Eq. 26), the same RK4 step, the same whole flight, bit for bit."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from rlvstab.config.loader import load_vehicle
from rlvstab.dynamics.translational import TranslationalDynamics, TranslationalInput
from rlvstab.missions import attitude as attitude_mod
from rlvstab.missions.config import load_mission
from rlvstab.missions.guidance import translational_step
from rlvstab.missions.laws import with_guidance
from rlvstab.missions.runner import build_setup, simulate_mission

tk = pytest.importorskip("rlvstab.missions.translational_kernel")
if not tk.numba_available():
    pytest.skip("numba not installed", allow_module_level=True)


@pytest.fixture(scope="module")
def setup_and_vehicle():
    vehicle = load_vehicle()
    return build_setup(vehicle, load_mission("drl")), vehicle


def _random_case(rng, vehicle, setup):
    """A state from below the pad to above the atmosphere, any velocity and thrust axis,
    wind, residual gravity, an attached payload or not, a near-empty tank."""
    r_pad = np.asarray(setup.r_pad_e)
    up = r_pad / np.linalg.norm(r_pad)
    r = r_pad + up * rng.uniform(-1e3, 160e3) + rng.normal(0.0, 5e3, 3)
    v = rng.normal(0.0, 900.0, 3)
    xb = rng.normal(size=3)
    xb /= np.linalg.norm(xb)
    m_prop0 = vehicle.tanks.fuel_mass_kg + vehicle.tanks.oxidizer_mass_kg
    x = [float(a) for a in (*r, *v, rng.uniform(-5.0, m_prop0))]
    payload = bool(rng.integers(2))
    coeffs = setup.full_coefficients if payload else setup.stage_coefficients
    thrust = 0.0 if rng.random() < 0.2 else float(rng.uniform(0.0, vehicle.engine.thrust_max_n))
    u = TranslationalInput(thrust, tuple(float(a) for a in xb),
                           tuple(float(a) for a in rng.normal(0.0, 20.0, 3)),
                           tuple(float(a) for a in rng.normal(0.0, 1e-4, 3)),
                           float(vehicle.dry.mass_kg + (vehicle.payload.mass_kg if payload
                                                        else 0.0)), coeffs)
    return x, u


def test_compiled_step_is_the_python_step_bit_for_bit(setup_and_vehicle):
    setup, vehicle = setup_and_vehicle
    dyn = TranslationalDynamics(setup.env)
    step = tk.compiled_translational_step(dyn)
    assert step is not None
    rng = np.random.default_rng(21)
    for _ in range(400):
        x, u = _random_case(rng, vehicle, setup)
        dt = float(rng.choice([0.1, 0.02, 1e-3]))
        assert step(0.0, x, dt, u) == translational_step(dyn.derivatives, 0.0, x, dt, u)


def test_an_empty_tank_stays_empty(setup_and_vehicle):
    """Eq. (26) with thrust on a tank with 1 kg left: both steps floor the propellant at 0."""
    setup, vehicle = setup_and_vehicle
    dyn = TranslationalDynamics(setup.env)
    step = tk.compiled_translational_step(dyn)
    r = [float(a) for a in np.asarray(setup.r_pad_e) * (1.0 + 5e3 / 6.4e6)]
    x = [*r, 0.0, 0.0, -100.0, 1.0]
    u = TranslationalInput(vehicle.engine.thrust_max_n, (0.0, 0.0, 1.0), (0.0, 0.0, 0.0),
                           (0.0, 0.0, 0.0), float(vehicle.dry.mass_kg), setup.stage_coefficients)
    out = step(0.0, x, 0.1, u)
    assert out[6] == 0.0
    assert out == translational_step(dyn.derivatives, 0.0, x, 0.1, u)


def test_other_coefficient_models_take_the_python_step(setup_and_vehicle):
    """A coefficients function that is not an AeroTable's (e.g. a user's model) is called
    by the Python step: the compiled step gives its numbers, not the table's."""
    setup, vehicle = setup_and_vehicle
    dyn = TranslationalDynamics(setup.env)
    step = tk.compiled_translational_step(dyn)
    rng = np.random.default_rng(5)
    x, u = _random_case(rng, vehicle, setup)
    r_low = [float(a) for a in np.asarray(setup.r_pad_e) * (1.0 + 10e3 / 6.4e6)]
    x = [*r_low, 300.0, 0.0, -300.0, x[6]]

    def doubled(alpha, mach):
        cd, cl, xcp = setup.stage_coefficients(alpha, mach)
        return 2.0 * cd, 2.0 * cl, xcp

    mine = u._replace(aero_coefficients=doubled)
    assert step(0.0, x, 0.1, mine) == translational_step(dyn.derivatives, 0.0, x, 0.1, mine)
    assert step(0.0, x, 0.1, mine) != step(0.0, x, 0.1, u)


def test_whole_flight_is_bit_identical(setup_and_vehicle, monkeypatch):
    """A perfect-attitude DRL in severe gusts (ctv-drag: the cheap law) flown with the
    Python and with the compiled step: every state of the trajectory is the same float."""
    _, vehicle = setup_and_vehicle
    mission = with_guidance(load_mission("drl"), "ctv-drag", "guidance")
    flown = []
    for compiled in (False, True):
        monkeypatch.setattr(attitude_mod, "use_compiled", lambda c=compiled: c)
        flown.append(simulate_mission(vehicle, mission, wind="severe", seed=3))
    a, b = (r.trajectory for r in flown)
    assert a.time_s.size == b.time_s.size > 3000
    for name in ("r_r_x_m", "r_r_y_m", "r_r_z_m", "v_r_z_mps", "propellant_kg"):
        assert np.array_equal(a[name], b[name]), name
    assert flown[0].indicators["landed"] == flown[1].indicators["landed"]


def test_compiled_step_waits_for_numba_or_enough_python_steps(monkeypatch):
    """One flight in a fresh process stays in Python (no numba import for it); a process
    that has flown COMPILE_AFTER_STEPS Python steps, or has numba loaded, compiles."""
    import numba
    monkeypatch.delitem(sys.modules, "numba")
    monkeypatch.setitem(tk._python_steps, "n", 0)
    assert not tk.use_compiled()
    tk.count_python_steps(tk.COMPILE_AFTER_STEPS - 1)
    assert not tk.use_compiled()
    tk.count_python_steps(1)
    assert tk.use_compiled()
    monkeypatch.setitem(tk._python_steps, "n", 0)
    monkeypatch.setitem(sys.modules, "numba", numba)
    assert tk.use_compiled()
