"""A numba kernel is compiled by one process at a time (issue 13, the first report after an
install): a second process that needs it meanwhile waits and loads the first one's disk
cache, or (``compile_once(wait=False)``) goes on without it."""

from __future__ import annotations

import math
import multiprocessing as mp

import pytest

from rlvstab.vehicle import compiled

if not compiled.numba_available():
    pytest.skip("numba not installed", allow_module_level=True)


def _loop(x, n):
    """A small numba kernel (a compile of a few tenths of a second)."""
    s = 0.0
    for i in range(n):
        s += x * math.sqrt(i + 1.0)
    return s


def _fresh_kernel(folder):
    """:func:`_loop` jitted with its cache in ``folder``, compiles one at a time."""
    import numba
    from numba.core import config
    saved = config.CACHE_DIR
    config.CACHE_DIR = str(folder)
    try:
        return compiled.one_compile_at_a_time(numba.njit(cache=True)(_loop))
    finally:
        config.CACHE_DIR = saved


def _call_at_once(kernel, barrier, out):
    barrier.wait()
    kernel(1.5, 10)
    out.put((sum(kernel.stats.cache_misses.values()), sum(kernel.stats.cache_hits.values())))


def test_two_processes_needing_a_kernel_at_once_compile_it_once(tmp_path):
    """Two forked processes call an uncompiled kernel at the same moment: one compiles it,
    the other waits for its cache and loads it (numba alone would compile it in both)."""
    kernel = _fresh_kernel(tmp_path)
    ctx = mp.get_context("fork")
    barrier, out = ctx.Barrier(2), ctx.Queue()
    procs = [ctx.Process(target=_call_at_once, args=(kernel, barrier, out)) for _ in range(2)]
    for p in procs:
        p.start()
    counts = sorted(out.get(timeout=120) for _ in procs)
    for p in procs:
        p.join(timeout=60)
    assert counts == [(0, 1), (1, 0)]          # (compiles, loads) of each process


def test_a_kernel_compiling_elsewhere_is_not_waited_for_when_asked(tmp_path):
    """While another holder has the kernel's lock, compile_once(wait=False) answers False
    and compiles nothing; once it is free the kernel compiles and gives the Python
    function's value; a new dispatcher of the same function then finds it on disk, for
    that signature only."""
    kernel = _fresh_kernel(tmp_path)
    with compiled._compile_lock(kernel, wait=True) as held:   # as another process's compile
        assert held
        assert compiled.compile_once(kernel, (1.5, 10), wait=False) is False
        assert not kernel.signatures
    assert compiled.compile_once(kernel, (1.5, 10), wait=False)
    assert len(kernel.signatures) == 1 and kernel(1.5, 10) == _loop(1.5, 10)
    again = _fresh_kernel(tmp_path)
    assert compiled.on_disk(again) and compiled.on_disk(again, compiled._signature((2.0, 3)))
    assert not compiled.on_disk(again, compiled._signature((2.0, 3.0)))   # a float n


def test_perfect_attitude_step_flies_python_while_the_kernel_compiles_elsewhere(monkeypatch):
    """The perfect-attitude step does not wait for another process's compile: it takes
    the Python step (the same floats) and asks again after RETRY_S, then uses the
    kernel."""
    from rlvstab.config.loader import load_vehicle
    from rlvstab.dynamics.translational import TranslationalDynamics, TranslationalInput
    from rlvstab.missions import translational_kernel as tk
    from rlvstab.missions.config import load_mission
    from rlvstab.missions.runner import build_setup
    setup = build_setup(load_vehicle(), load_mission("drl"))
    step = tk.compiled_translational_step(TranslationalDynamics(setup.env))
    asked, python = [], []
    busy = {"on": True}

    def compile_once(kernel, args, wait):
        asked.append(wait)
        return not busy["on"] and compiled.compile_once(kernel, args, wait)
    python_step = tk.translational_step
    monkeypatch.setattr(tk, "compile_once", compile_once)
    monkeypatch.setattr(tk, "translational_step",
                        lambda *a: python.append(1) or python_step(*a))
    monkeypatch.setattr(tk, "_ready", {"ok": False, "retry_s": -math.inf})
    monkeypatch.setattr(tk, "RETRY_S", 3600.0)
    r = [float(v) for v in setup.r_pad_e]
    x = [r[0], r[1], r[2] + 5e3, 100.0, 0.0, -50.0, 20e3]
    u = TranslationalInput(5e5, (0.0, 0.0, 1.0), (3.0, 0.0, 0.0), (0.0, 0.0, 0.0), 2e4,
                           setup.stage_coefficients)
    first = step(300.0, x, 0.1, u)
    assert step(300.0, x, 0.1, u) == first
    assert asked == [False] and len(python) == 2           # no new look within RETRY_S
    busy["on"] = False
    monkeypatch.setattr(tk, "_ready", {"ok": False, "retry_s": -math.inf})
    assert step(300.0, x, 0.1, u) == first                 # the kernel: the same floats
    assert asked == [False, False] and len(python) == 2


def test_closed_loop_step_waits_for_the_kernel(monkeypatch):
    """The closed loop's step asks for its kernel once, waiting for another process's
    compile (its Python 6-DOF step would cost more than the wait)."""
    from rlvstab.config.loader import load_vehicle
    from rlvstab.dynamics.booster import BoosterInput, booster_6dof
    from rlvstab.missions import booster_kernel as bk
    from rlvstab.missions.config import load_mission
    from rlvstab.missions.runner import build_setup
    vehicle = load_vehicle()
    setup = build_setup(vehicle, load_mission("drl"))
    asked = []
    real = bk.compile_once
    monkeypatch.setattr(bk, "compile_once",
                        lambda kernel, args, wait: asked.append(wait) or real(kernel, args,
                                                                              wait))
    step = bk.compiled_booster_step(booster_6dof(vehicle, setup.env))
    r = [float(v) for v in setup.r_pad_e]
    x = [*r, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1000.0]
    u = BoosterInput(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0, 0.0),
                     (0.0, 0.0, 0.0), True, vehicle.aero.full_vehicle.coefficients)
    assert step(0.0, x, u, 0.01) == step(0.0, x, u, 0.01)
    assert asked == [True]
