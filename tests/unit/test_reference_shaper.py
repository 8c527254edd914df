"""The reference model between the guidance and the attitude loop (smooth references)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlvstab.control.closed_loop_law import ReferenceShaper, direction_l

DT = 0.1


def _angle(a, b):
    return math.atan2(np.linalg.norm(np.cross(a, b)), float(np.dot(a, b)))


def _run(shaper, commands):
    xs, ws = [], []
    for c in commands:
        x, w = shaper.update(c)
        xs.append(np.array(x))
        ws.append(np.array(w))
    return np.array(xs), np.array(ws)


def test_small_step_is_the_critically_damped_second_order_response():
    """Unsaturated, a step of angle a is followed as a (1 - (1 + wn t) exp(-wn t))."""
    wn, a = 2.0, math.radians(1.0)
    sh = ReferenceShaper(wn, 1.0, math.radians(50.0), math.radians(500.0), DT, n_sub=50)
    sh.update(direction_l(0.5, 0.0))
    n = 60
    xs, ws = _run(sh, [direction_l(0.5 + a, 0.0)] * n)
    t = DT * np.arange(1, n + 1)
    th = np.arctan2(xs[:, 2], xs[:, 0]) - 0.5
    exact = a * (1.0 - (1.0 + wn * t) * np.exp(-wn * t))
    assert np.max(np.abs(th - exact)) < 0.01 * a
    assert np.all(th <= a * (1.0 + 1e-9))            # no overshoot (zeta = 1)


def test_large_step_is_rate_and_acceleration_limited_and_continuous():
    rate, acc = math.radians(10.0), math.radians(20.0)
    sh = ReferenceShaper(2.5, 1.0, rate, acc, DT)
    start, goal = direction_l(math.radians(150.0), 0.0), direction_l(math.radians(60.0), 0.4)
    sh.update(start)
    xs, ws = _run(sh, [goal] * 300)
    wn = np.linalg.norm(ws, axis=1)
    assert np.max(wn) <= rate * (1.0 + 1e-12)
    assert np.max(np.abs(np.diff(np.concatenate([[0.0], wn])))) <= acc * DT * (1.0 + 1e-9)
    # the rate stays normal to the direction (no spin about the body axis is commanded)
    assert np.max(np.abs(np.einsum("ij,ij->i", xs, ws))) < 1e-12
    # the direction moves continuously: at most rate * dt per period, and arrives
    steps = [_angle(xs[i], xs[i + 1]) for i in range(len(xs) - 1)]
    assert max(steps) <= rate * DT * (1.0 + 1e-9)
    assert _angle(xs[-1], np.array(goal)) < 1e-4


def test_ramp_is_followed_with_the_lag_two_zeta_over_wn():
    wn, rate = 3.0, math.radians(2.0)
    sh = ReferenceShaper(wn, 1.0, math.radians(30.0), math.radians(100.0), DT, n_sub=20)
    cmds = [direction_l(0.3 + rate * DT * k, 0.0) for k in range(200)]
    xs, ws = _run(sh, cmds)
    # the command is held over each period (a staircase lagging the ramp by dt / 2) and
    # the output is read at the end of the period, dt after the held sample
    lag = _angle(xs[-1], np.array(cmds[-1]))
    assert lag == pytest.approx(rate * (2.0 / wn - 0.5 * DT), rel=0.01)
    assert np.linalg.norm(ws[-1]) == pytest.approx(rate, rel=0.02)   # within the staircase


def test_reversed_command_turns_in_the_pad_plane():
    sh = ReferenceShaper(2.0, 1.0, math.radians(10.0), math.radians(10.0), DT)
    sh.update((1.0, 0.0, 0.0))
    xs, _ = _run(sh, [(-1.0, 0.0, 0.0)] * 400)
    assert np.max(np.abs(xs[:, 1])) < 1e-12
    assert _angle(xs[-1], np.array((-1.0, 0.0, 0.0))) < 1e-3


def test_invalid_parameters_are_rejected():
    with pytest.raises(ValueError):
        ReferenceShaper(0.0, 1.0, 1.0, 1.0, DT)


def _update_vector_form(sh, x_g):
    """ReferenceShaper.update as it was written before the components were (the vector
    form of its docstring): the reference of the bitwise test below."""
    if sh.x is None:
        sh.x = tuple(x_g)
        return sh.x, sh.w
    x, w = sh.x, sh.w
    wn2, c2 = sh.wn * sh.wn, 2.0 * sh.zeta * sh.wn
    h = sh.h
    for _ in range(sh.n_sub):
        ax = (x[1] * x_g[2] - x[2] * x_g[1], x[2] * x_g[0] - x[0] * x_g[2],
              x[0] * x_g[1] - x[1] * x_g[0])
        sn = math.sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2])
        cs = x[0] * x_g[0] + x[1] * x_g[1] + x[2] * x_g[2]
        ang = math.atan2(sn, cs)
        if sn < 1e-12:
            ax = ((x[0] * x[1], -(x[0] * x[0] + x[2] * x[2]), x[1] * x[2]) if cs < 0.0
                  else (0.0, 0.0, 0.0))
            sn = math.sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]) or 1.0
        k = ang / sn
        acc = tuple(wn2 * k * ax[i] - c2 * w[i] for i in range(3))
        na = math.sqrt(acc[0] ** 2 + acc[1] ** 2 + acc[2] ** 2)
        if na > sh.acc_max:
            acc = tuple(a * sh.acc_max / na for a in acc)
        w = tuple(w[i] + h * acc[i] for i in range(3))
        nw = math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
        if nw > sh.rate_max:
            w = tuple(v * sh.rate_max / nw for v in w)
            nw = sh.rate_max
        if nw > 0.0:
            cr, sr = math.cos(nw * h), math.sin(nw * h) / nw
            wx = (w[1] * x[2] - w[2] * x[1], w[2] * x[0] - w[0] * x[2],
                  w[0] * x[1] - w[1] * x[0])
            x = tuple(cr * x[i] + sr * wx[i] for i in range(3))
            n = 1.0 / math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
            x = (x[0] * n, x[1] * n, x[2] * n)
            d = w[0] * x[0] + w[1] * x[1] + w[2] * x[2]
            w = (w[0] - d * x[0], w[1] - d * x[1], w[2] - d * x[2])
    sh.x, sh.w = x, w
    return x, w


def test_update_is_bitwise_the_vector_form():
    """The component-wise update (the closed loop's hot path) gives the floats of the
    vector form, through rate and acceleration limits, reversed and repeated commands."""
    import random
    rng = random.Random(7)
    args = (2.5, 0.9, math.radians(20.0), math.radians(60.0), DT)
    fast, ref = ReferenceShaper(*args), ReferenceShaper(*args)
    cmds = [direction_l(rng.uniform(-1.6, 1.6), rng.uniform(-3.2, 3.2)) for _ in range(300)]
    cmds[50:53] = [tuple(-c for c in cmds[49])] * 3        # reversed, then held
    cmds[120:125] = [cmds[119]] * 5                        # settled: tiny rates
    for x_g in cmds:
        a, b = fast.update(x_g), _update_vector_form(ref, x_g)
        assert [v.hex() for v in (*a[0], *a[1])] == [v.hex() for v in (*b[0], *b[1])]
        assert fast.x == ref.x and fast.w == ref.w


def _rot(axis, ang):
    """Rotation matrix about a unit axis (Rodrigues), as three row tuples."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    m = np.eye(3) + math.sin(ang) * kx + (1 - math.cos(ang)) * kx @ kx
    return tuple(tuple(float(v) for v in row) for row in m)


def test_turn_onto_is_the_smallest_rotation_taking_a_onto_b():
    """``R a = b``, ``R`` orthonormal with determinant 1, the axis ``a x b`` fixed (the
    smallest rotation); ``None`` within 90 deg of the reversal."""
    from rlvstab.control.closed_loop_law import turn_onto
    rng = np.random.default_rng(3)
    for _ in range(50):
        a = rng.normal(size=3)
        a /= np.linalg.norm(a)
        b = a + rng.normal(scale=0.6, size=3)
        b /= np.linalg.norm(b)
        r = turn_onto(tuple(a), tuple(b))
        if float(a @ b) <= 0.0:
            assert r is None
            continue
        m = np.array(r)
        assert np.allclose(m @ a, b, atol=1e-12)
        assert np.allclose(m @ m.T, np.eye(3), atol=1e-12)
        assert np.isclose(np.linalg.det(m), 1.0)
        ax = np.cross(a, b)
        assert np.allclose(m @ ax, ax, atol=1e-12)
    assert turn_onto((0.0, 0.0, 1.0), (0.0, 0.0, 1.0)) == ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0),
                                                           (0.0, 0.0, 1.0))


def test_update_in_without_a_frame_is_update_to_the_bit():
    rng = np.random.default_rng(5)
    cmds = [tuple(direction_l(0.3 + 0.4 * math.sin(0.2 * k) + 0.01 * rng.normal(),
                              0.2 * math.cos(0.1 * k))) for k in range(80)]
    a = ReferenceShaper(3.0, 1.0, math.radians(20.0), math.radians(20.0), DT)
    b = ReferenceShaper(3.0, 1.0, math.radians(20.0), math.radians(20.0), DT)
    for c in cmds:
        assert a.update(c) == b.update_in(c, None)


def test_a_fixed_frame_shapes_as_the_pad_frame_does():
    """The reference model is invariant under a rotation: in a fixed frame the output is
    the pad frame's (to rounding), as long as no command is exactly reversed."""
    frame = _rot((0.3, -0.5, 0.8), 0.7)
    cmds = [tuple(direction_l(0.4 + 0.6 * math.sin(0.15 * k), 0.3 * math.sin(0.07 * k)))
            for k in range(100)]
    a = ReferenceShaper(3.0, 1.0, math.radians(20.0), math.radians(20.0), DT)
    b = ReferenceShaper(3.0, 1.0, math.radians(20.0), math.radians(20.0), DT)
    for c in cmds:
        xa, wa = a.update(c)
        xb, wb = b.update_in(c, frame)
        assert np.allclose(xa, xb, atol=1e-12) and np.allclose(wa, wb, atol=1e-12)


def test_a_command_fixed_in_a_turning_frame_passes_the_frames_turn_without_lag():
    """The contract of the recovery's air-flow frame: a command fixed relative to a frame
    turning at 10 deg/s (the flow in a gust) is followed without lag once settled, where
    the pad-frame shaper lags it by about ``2 zeta / wn`` x the rate (0.67 s x 10 deg/s);
    across the switch into the frame the output is continuous (turns at most the rate
    bound per period)."""
    wn, rate = 3.0, math.radians(10.0)
    c_rel = np.array(direction_l(1.2, 0.1))
    axis = (0.2, 1.0, 0.1)
    pad = ReferenceShaper(wn, 1.0, math.radians(20.0), math.radians(20.0), DT)
    air = ReferenceShaper(wn, 1.0, math.radians(20.0), math.radians(20.0), DT)
    prev = None
    for k in range(120):
        frame = _rot(axis, rate * DT * k)
        cmd = tuple(np.array(frame) @ c_rel)
        xp, _ = pad.update(cmd)
        xa, _ = air.update_in(cmd, frame if k >= 20 else None)
        if prev is not None:
            assert _angle(xa, prev) <= math.radians(20.0) * DT + 1e-9
        prev = xa
    assert _angle(xa, cmd) < 1e-6
    assert _angle(xp, cmd) > 0.8 * 2.0 / wn * rate
