"""Simulation engine: RK4 order, ZOH inputs, phases, located events, error reporting."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlvstab.errors import ConfigError, SimulationError
from rlvstab.sim.engine import Event, Phase, rk4_step, simulate, time_event


def oscillator(t, x, u):
    return [x[1], -x[0]]


def test_rk4_fourth_order_convergence_on_harmonic_oscillator():
    errors = []
    steps = [0.2, 0.1, 0.05, 0.025]
    for dt in steps:
        tr = simulate(oscillator, [1.0, 0.0], 10.0, dt_s=dt)
        errors.append(abs(tr["x_0"][-1] - math.cos(10.0)) + abs(tr["x_1"][-1]
                                                               + math.sin(10.0)))
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(len(errors) - 1)]
    assert all(3.8 < p < 4.2 for p in orders), orders


def test_rk4_exact_for_constant_acceleration():
    # cubic-exact: a polynomial trajectory of degree <= 4 is integrated exactly
    x = rk4_step(lambda t, x, u: [x[1], -9.81], 0.0, [100.0, 5.0], None, 0.7)
    assert x[0] == pytest.approx(100.0 + 5.0 * 0.7 - 0.5 * 9.81 * 0.7 ** 2, abs=1e-12)
    assert x[1] == pytest.approx(5.0 - 9.81 * 0.7, abs=1e-12)


def test_grid_and_time_axis():
    tr = simulate(oscillator, [1.0, 0.0], 1.05, dt_s=0.1)
    assert len(tr) == 12 and tr.time_s[-1] == pytest.approx(1.05)
    np.testing.assert_allclose(tr.time_s[:11], np.arange(11) * 0.1, atol=1e-15)
    assert tr.meta["termination"] == "t_final"
    assert tr.phases == [("flight", 0.0, pytest.approx(1.05))]


def test_dropped_body_ground_contact_located_to_1e6_s():
    g, h0, v0 = 9.80665, 1000.0, 12.0
    t_hit = (v0 + math.sqrt(v0 * v0 + 2 * g * h0)) / g   # analytic: h(t) = 0
    ground = Event("ground_contact", lambda t, x: x[0], terminal=True, direction=-1)
    tr = simulate(lambda t, x, u: [x[1], -g], [h0, v0], 100.0, dt_s=0.1, events=[ground])
    assert abs(tr.events["ground_contact"] - t_hit) < 1e-6
    assert tr.time_s[-1] == pytest.approx(tr.events["ground_contact"])
    assert abs(tr["x_0"][-1]) < 1e-4   # state at the event: h = |v| * 1e-6 s at most
    assert tr.meta["termination"] == "ground_contact"


def test_zero_order_hold_input():
    # controller samples t at each step start; u held -> x(t) = sum of u_k dt exactly
    calls = []

    def ctrl(t, x):
        calls.append(t)
        return (math.floor(t * 10 + 1e-9) + 1.0,)   # 1, 2, 3, ... on successive steps

    tr = simulate(lambda t, x, u: [u[0]], [0.0], 1.0, dt_s=0.1, controller=ctrl,
                  input_names=["rate"])
    np.testing.assert_allclose(calls, np.arange(10) * 0.1, atol=1e-12)
    assert tr["x_0"][-1] == pytest.approx(0.1 * sum(range(1, 11)), abs=1e-12)
    np.testing.assert_allclose(tr["rate"][:10], np.arange(1, 11))


def test_phases_switch_located_with_state_reset():
    # climb at 1 m/s until x = 0.55, then the phase "drop" subtracts 10 and descends at 2
    climb = Phase("climb", switch=Event("apex", lambda t, x: x[0] - 0.55, direction=1),
                  controller=lambda t, x: (1.0,),
                  on_exit=lambda t, x: [x[0] - 10.0])
    descend = Phase("descend", controller=lambda t, x: (-2.0,))
    tr = simulate(lambda t, x, u: [u[0]], [0.0], 1.0, dt_s=0.1, phases=[climb, descend])
    assert tr.events["apex"] == pytest.approx(0.55, abs=1e-7)
    (n1, a1, b1), (n2, a2, b2) = tr.phases
    assert (n1, n2) == ("climb", "descend")
    assert b1 == pytest.approx(0.55, abs=1e-7) and a2 == b1 and b2 == pytest.approx(1.0)
    assert tr["x_0"][-1] == pytest.approx(0.55 - 10.0 - 2.0 * 0.45, abs=1e-6)
    # two rows at the switch time (before and after the reset) and back on the grid
    i = int(np.argmin(abs(tr.time_s - 0.55)))
    assert tr.time_s[i] == tr.time_s[i + 1]
    assert tr["phase_code"][i] == 0 and tr["phase_code"][i + 1] == 1
    assert 0.6 in np.round(tr.time_s, 12)


def test_time_event_and_non_terminal_events():
    sep = time_event("separation", 0.333)
    zero = Event("crossing", lambda t, x: x[0])   # both directions, not terminal
    tr = simulate(oscillator, [1.0, 0.0], 8.0, dt_s=0.1, events=[sep, zero])
    assert tr.events["separation"] == pytest.approx(0.333, abs=1e-9)
    crossings = [t for name, t in tr.meta["event_log"] if name == "crossing"]
    # RK4 at dt = 0.1 has a phase error of ~1e-6 over a few radians
    np.testing.assert_allclose(crossings, [math.pi / 2, 3 * math.pi / 2, 5 * math.pi / 2],
                               atol=2e-5)
    assert tr.time_s[-1] == pytest.approx(8.0)   # non-terminal: the run goes on


def test_nan_raises_simulation_error_with_time_phase_quantity():
    def rhs(t, x, u):
        return [x[1], float("nan") if t > 0.45 else -1.0]

    class Sys:
        state_names = ("h_m", "v_mps")
        derivatives = staticmethod(rhs)

    with pytest.raises(SimulationError) as info:
        simulate(Sys(), [0.0, 0.0], 2.0, dt_s=0.1, phases=[Phase("coast")])
    err = info.value
    assert err.time_s == pytest.approx(0.5)
    assert err.phase == "coast"
    assert err.quantity in ("h_m", "v_mps")
    assert "t = 0.500 s" in str(err) and "coast" in str(err)


def test_divergence_bound_raises():
    bounds = [("|x| (position)", (0,), 100.0)]
    with pytest.raises(SimulationError) as info:
        simulate(lambda t, x, u: [x[0]], [1.0], 10.0, dt_s=0.1, bounds=bounds)
    assert info.value.quantity == "|x| (position)"
    assert info.value.time_s == pytest.approx(math.log(100.0), abs=0.1)


def test_exception_in_dynamics_becomes_simulation_error():
    with pytest.raises(SimulationError, match="math domain error") as info:
        simulate(lambda t, x, u: [math.sqrt(x[0])], [-1.0], 1.0)
    assert info.value.quantity == "derivatives" and info.value.phase == "flight"


def test_bad_arguments_are_config_errors():
    with pytest.raises(ConfigError):
        simulate(oscillator, [1.0, 0.0], 1.0, dt_s=0.0)
    with pytest.raises(ConfigError):
        simulate(oscillator, [1.0, 0.0], -1.0)
    with pytest.raises(ConfigError):
        Event("x", lambda t, x: 0.0, direction=2)


def test_outputs_callback_adds_columns():
    tr = simulate(oscillator, [1.0, 0.0], 1.0,
                  outputs=lambda t, X, U: {"energy_j": 0.5 * (X[:, 0] ** 2 + X[:, 1] ** 2)})
    np.testing.assert_allclose(tr["energy_j"], 0.5, atol=1e-7)


def test_output_arrays_grow_beyond_preallocation(monkeypatch):
    import rlvstab.sim.engine as engine
    monkeypatch.setattr(engine, "_initial_capacity", lambda *a: 3)
    phases = [Phase(f"p{i}", switch=time_event(f"s{i}", 0.25 * (i + 1)),
                    on_exit=lambda t, x: [x[0] + 1.0]) for i in range(3)] + [Phase("last")]
    tr = simulate(lambda t, x, u: [1.0], [0.0], 2.0, dt_s=0.1, phases=phases)
    # dx/dt = 1 plus three unit jumps; rows: 21 grid points + 3 events x 2 rows, minus the
    # grid point 0.5 that coincides with the event s1 (not stored twice)
    assert tr["x_0"][-1] == pytest.approx(2.0 + 3.0, abs=1e-12)
    assert len(tr) == 21 + 6 - 1
    assert np.count_nonzero(np.isclose(tr.time_s, 0.5)) == 2
    np.testing.assert_allclose(np.diff(tr["x_0"])[np.diff(tr.time_s) > 0],
                               np.diff(tr.time_s)[np.diff(tr.time_s) > 0], atol=1e-12)
    assert [p[0] for p in tr.phases] == ["p0", "p1", "p2", "last"]


def test_phase_without_controller_gets_no_input():
    seen = []

    def rhs(t, x, u):
        seen.append(u)
        return [0.0 if u is None else u[0]]

    p1 = Phase("powered", switch=time_event("cutoff", 0.5), controller=lambda t, x: (2.0,))
    p2 = Phase("coast")
    tr = simulate(rhs, [0.0], 1.0, dt_s=0.1, phases=[p1, p2], input_names=["thrust"])
    assert tr["x_0"][-1] == pytest.approx(1.0, abs=1e-12)   # 2 * 0.5, then nothing
    assert seen[-1] is None
    coast = tr["phase_code"] == 1
    assert np.all(tr["thrust"][~coast][:-1] == 2.0)
    assert np.all(np.isnan(tr["thrust"][coast][1:-1]))


def test_unrolled_rk4_is_bit_identical_to_rk4_step():
    from rlvstab.sim.engine import unrolled_rk4_step

    def f(t, x, u):
        return [x[1] * u, -math.sin(x[0]) + t, x[0] * x[2] - 0.3 * x[1]]

    step = unrolled_rk4_step(3)
    x = [0.3, -1.2, 2.5]
    for h in (0.1, 0.037, 1.5):
        assert step(f, 0.7, x, 1.3, h) == rk4_step(f, 0.7, x, 1.3, h)
    with pytest.raises(ConfigError):
        unrolled_rk4_step(0)
