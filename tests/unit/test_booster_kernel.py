"""The numba-compiled booster step equals the Python right-hand side and RK4 step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlvstab.config.loader import load_vehicle
from rlvstab.dynamics.booster import BoosterInput, booster_6dof
from rlvstab.missions.config import load_mission
from rlvstab.missions.runner import build_setup
from rlvstab.sim.engine import unrolled_rk4_step

bk = pytest.importorskip("rlvstab.missions.booster_kernel")
if not bk.numba_available():
    pytest.skip("numba not installed", allow_module_level=True)


@pytest.fixture(scope="module")
def system_and_vehicle():
    vehicle = load_vehicle()
    setup = build_setup(vehicle, load_mission("drl"), gravity_model="j2")
    return booster_6dof(vehicle, setup.env), vehicle, setup


def _random_case(rng, vehicle, setup):
    """A state between the pad and 120 km, any attitude and rates, random commands."""
    r_pad = np.asarray(setup.r_pad_e)
    up = r_pad / np.linalg.norm(r_pad)
    r = r_pad + up * rng.uniform(0.0, 120e3) + rng.normal(0.0, 5e3, 3)
    v = rng.normal(0.0, 800.0, 3)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w = rng.normal(0.0, 0.3, 3)
    m_prop0 = vehicle.tanks.fuel_mass_kg + vehicle.tanks.oxidizer_mass_kg
    x = [float(v_) for v_ in (*r, *v, *q, *w, rng.uniform(-10.0, m_prop0 + 10.0))]
    payload = bool(rng.integers(2))
    table = vehicle.aero.full_vehicle if payload else vehicle.aero.first_stage
    u = BoosterInput(float(rng.uniform(0.0, 1.2 * vehicle.engine.thrust_max_n)),
                     *(float(a) for a in rng.uniform(-0.4, 0.4, 6)),
                     *(float(a) for a in rng.uniform(-1.5, 1.5, 2)),
                     tuple(float(a) for a in rng.normal(0.0, 20.0, 3)),
                     tuple(float(a) for a in rng.normal(0.0, 1e-4, 3)), payload,
                     table.coefficients)
    return float(rng.uniform(0.0, 600.0)), x, u


def _kernel_p(step, u):
    cells = dict(zip(step.__code__.co_freevars, (c.cell_contents for c in step.__closure__)))
    return cells["params"](u.aero_coefficients)


def _kernel_u(u):
    return (*u[:9], *u[9], *u[10], u[11])


def _assert_close(a, b, rtol=1e-12):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = np.maximum(np.abs(a), np.abs(b))
    assert np.all(np.abs(a - b) <= rtol * scale + 1e-300), np.max(np.abs(a - b) / scale)


def test_compiled_rhs_equals_python(system_and_vehicle):
    system, vehicle, setup = system_and_vehicle
    step = bk.compiled_booster_step(system)
    assert step is not None
    rhs = bk._compiled_rhs()
    rng = np.random.default_rng(11)
    for _ in range(300):
        t, x, u = _random_case(rng, vehicle, setup)
        _assert_close(rhs(t, tuple(x), (_kernel_u(u), _kernel_p(step, u))),
                      system.derivatives(t, x, u))


def test_compiled_step_equals_python_rk4(system_and_vehicle):
    system, vehicle, setup = system_and_vehicle
    step = bk.compiled_booster_step(system)
    rk4 = unrolled_rk4_step(14)
    rng = np.random.default_rng(12)
    for _ in range(300):
        t, x, u = _random_case(rng, vehicle, setup)
        _assert_close(step(t, x, u, 0.1), rk4(system.derivatives, t, x, u, 0.1))


def test_above_the_atmosphere_and_at_rest(system_and_vehicle):
    """No aerodynamics above h_aero_max and at zero airspeed: both paths still agree."""
    system, vehicle, setup = system_and_vehicle
    step = bk.compiled_booster_step(system)
    rk4 = unrolled_rk4_step(14)
    r = np.asarray(setup.r_pad_e)
    W = setup.env.omega
    for scale in (1.0, 1.0 + 200e3 / np.linalg.norm(r)):
        rs = r * scale
        x = [*map(float, rs), -W * float(rs[1]), W * float(rs[0]), 0.0, 0.0, 0.0, 0.0, 1.0,
             0.0, 0.0, 0.0, 1000.0]
        u = BoosterInput(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0, 0.0),
                         (0.0, 0.0, 0.0), True, vehicle.aero.full_vehicle.coefficients)
        _assert_close(step(0.0, x, u, 0.1), rk4(system.derivatives, 0.0, x, u, 0.1))
        assert all(math.isfinite(v) for v in step(0.0, x, u, 0.1))


def test_other_models_get_no_kernel(system_and_vehicle):
    system, vehicle, setup = system_and_vehicle
    from rlvstab.dynamics.rigid_body import NoGravity, RigidBody6DOF
    other = RigidBody6DOF(system.model, NoGravity(), extra_state_names=("propellant_kg",))
    assert bk.compiled_booster_step(other) is None
