"""Attitude law of the closed-loop 6-DOF simulation: PD on the body-axis pointing error with
the reference-rate filter of Fig. 7, roll damping (Eq. 53) and the allocation of Eqs.
(51), (54)-(55) in the modes of Table 3.

Errors (Sec. IV, "angular errors are measured based on the orientation of the body-fixed
frame with respect to the LP frame")
----------------------------------------------------------------------------------------
The guidance gives ``theta_ref, psi_ref`` relative to the launch pad L, i.e. a reference
direction of the body axis ``x_ref_l = [cos(th) cos(ps), cos(th) sin(ps), sin(th)]``.  The
actual attitude is ``C_b_l`` (from ``q_b_i``, Eq. 1 and the pad DCM).  The pitch and yaw
errors are the components about ``j_B`` and ``k_B`` of the rotation that takes ``x_b``
onto ``x_ref`` (axis ``x_b x x_ref``, angle ``atan2(|x_b x x_ref|, x_b . x_ref)``)::

    x_ref_b = C_b_l x_ref_l = (a, b, c),   e = angle * (0, -c, b) / sqrt(b^2 + c^2).

For a pure pitch offset at roll pi (the convention of the mission) ``e_pitch = theta_ref -
theta`` exactly and the body rate ``q`` is ``theta_dot``, so the loop is the one of Eq.
(50)-(52).  Unlike Euler-angle differences this is free of the gimbal lock of ``C_b_l`` at
``theta = 90 deg`` (lift-off and touchdown attitudes, where ``psi`` and ``phi`` are
degenerate): a yaw reference change at a vertical attitude is a rotation about ``x_b``
that moves nothing and gives no error.  The roll angle is not controlled (only its rate is
damped, Eq. 53), as in the paper.

Reference rate (Fig. 7)
-----------------------
``rate_ref = s / (sigma_d s + 1) theta_ref`` is realised on the reference *direction*:
``x_f' = (x_ref - x_f) / sigma_d``, ``x_ref_dot ~ (x_ref - x_f) / sigma_d``, and the reference
angular velocity is ``w_ref = x_ref x x_ref_dot`` (in L), projected on ``j_B``, ``k_B``.  For
small motions about a pitch plane this is exactly the filtered ``theta_ref`` derivative of
:mod:`rlvstab.control.pd` (same exact discretisation of the filter over a sample); working
on the vector avoids the spurious jumps of ``(theta, psi)`` when the guidance's angle
representation changes branch (``theta`` through 90 deg with a non-zero ``psi``).

Law of each channel (specific moment, 1/s^2)::

    m_pitch = k_p e_pitch + k_d (q_ref - q),    m_yaw = k_p e_yaw + k_d (r_ref - r)

with the body rates ``(p, q, r)`` relative to the pad frame (``w_b - C_b_i Omega``).
"""

from __future__ import annotations

import math

from rlvstab.control.pd import FirstOrderReference
from rlvstab.frames.rotations import mat_t_vec_scalar, mat_vec_scalar
from rlvstab.control.allocation import (
    MODE_EFFECTORS,
    AllocationConfig,
    Mode,
    allocate_primary_secondary,
)

__all__ = ["pointing_error", "ReferenceFilter", "ReferenceShaper", "ChannelAllocator",
           "allocate_channel", "turn_onto"]


def pointing_error(x_b_l, y_b_l, z_b_l, x_ref_l):
    """Pitch and yaw errors (rad) about ``j_B`` and ``k_B`` taking ``x_b`` onto ``x_ref``.

    Parameters
    ----------
    x_b_l, y_b_l, z_b_l : sequence of 3 floats
        Body axes expressed in the pad frame (rows of ``C_b_l``).
    x_ref_l : sequence of 3 floats
        Reference direction of the body axis in the pad frame (unit).

    Returns
    -------
    (float, float)
        ``(e_pitch, e_yaw)``; their norm is the pointing error angle in ``[0, pi]``.  At an
        exactly reversed reference (angle pi, axis undefined) the error is put in pitch.
    """
    a = x_b_l[0] * x_ref_l[0] + x_b_l[1] * x_ref_l[1] + x_b_l[2] * x_ref_l[2]
    b = y_b_l[0] * x_ref_l[0] + y_b_l[1] * x_ref_l[1] + y_b_l[2] * x_ref_l[2]
    c = z_b_l[0] * x_ref_l[0] + z_b_l[1] * x_ref_l[1] + z_b_l[2] * x_ref_l[2]
    s = math.sqrt(b * b + c * c)
    ang = math.atan2(s, a)
    if s < 1e-12:
        return (ang, 0.0)
    k = ang / s
    return (-c * k, b * k)


def direction_l(theta_rad: float, psi_rad: float):
    """Body-axis direction in L for pad-relative pitch/yaw (first row of ``C_b_l``)."""
    ct = math.cos(theta_rad)
    return (ct * math.cos(psi_rad), ct * math.sin(psi_rad), math.sin(theta_rad))


class ReferenceFilter(FirstOrderReference):
    """First-order filter ``x_f' = (x_ref - x_f) / sigma_d`` on the reference direction.

    The discretisation and state of :class:`rlvstab.control.pd.FirstOrderReference`
    applied to a unit direction in the launch-pad frame.

    Parameters
    ----------
    sigma_d_s : float
        Filter time constant, s (Fig. 7: 0.2 s).
    dt_s : float
        Sample period, s.
    """

    __slots__ = ()

    def rate(self, x_ref_l):
        """Reference angular velocity ``w_ref = x_ref x (x_ref - x_f) / sigma_d`` (in L)."""
        if self._x is None:
            self._x = tuple(x_ref_l)
        xf = self._x
        k = 1.0 / self.sigma_d_s
        dx = ((x_ref_l[0] - xf[0]) * k, (x_ref_l[1] - xf[1]) * k, (x_ref_l[2] - xf[2]) * k)
        return (x_ref_l[1] * dx[2] - x_ref_l[2] * dx[1],
                x_ref_l[2] * dx[0] - x_ref_l[0] * dx[2],
                x_ref_l[0] * dx[1] - x_ref_l[1] * dx[0])

    def advance(self, x_ref_l) -> None:
        """Advance the state by one sample with the reference held."""
        if self._x is None:
            self._x = tuple(x_ref_l)
        a = self._a
        xf = self._x
        self._x = (xf[0] + a * (x_ref_l[0] - xf[0]), xf[1] + a * (x_ref_l[1] - xf[1]),
                   xf[2] + a * (x_ref_l[2] - xf[2]))


class ReferenceShaper:
    """Second-order reference model on the commanded body-axis direction (smooth references).

    The guidance updates its command at 10 Hz and re-plans at its own cadence; a step of
    the commanded direction fed to the PD law as it is gives a proportional kick ``k_p e``
    and, through the reference-rate filter of Fig. 7, a derivative kick ``k_d e /
    sigma_d``.  The shaper turns the guidance direction ``x_g`` into a direction ``x_s``
    that is continuous with a continuous angular rate ``w_s`` (``w_s . x_s = 0``)::

        w_s' = wn^2 e - 2 zeta wn w_s,   |w_s'| <= acc_max,  |w_s| <= rate_max,
        x_s' = w_s x x_s,   e = angle(x_s, x_g) (x_s x x_g) / |x_s x x_g|,

    (the rotation vector taking ``x_s`` onto ``x_g``), integrated with ``n_sub``
    semi-implicit Euler sub-steps per control sample, the direction advanced by the exact
    rotation of each sub-step.  With ``zeta = 1`` a step settles without overshoot in
    about ``6 / wn`` and a ramp of the command is followed with the lag ``2 zeta / wn``.
    At an exactly reversed command the rotation is taken in the pad's x-z plane.

    Parameters
    ----------
    wn_radps : float
        Natural frequency of the reference model, rad/s.
    zeta : float
        Damping ratio.
    rate_max_radps, acc_max_radps2 : float
        Limits of the reference's angular rate and acceleration.
    dt_s : float
        Control period, s.
    n_sub : int
        Sub-steps per period.
    """

    __slots__ = ("wn", "zeta", "rate_max", "acc_max", "h", "n_sub", "x", "w", "frame")

    def __init__(self, wn_radps: float, zeta: float, rate_max_radps: float,
                 acc_max_radps2: float, dt_s: float, n_sub: int = 4):
        if not (wn_radps > 0 and zeta > 0 and rate_max_radps > 0 and acc_max_radps2 > 0
                and dt_s > 0 and n_sub >= 1):
            raise ValueError("reference shaper parameters must be > 0")
        self.wn, self.zeta = float(wn_radps), float(zeta)
        self.rate_max, self.acc_max = float(rate_max_radps), float(acc_max_radps2)
        self.n_sub = int(n_sub)
        self.h = float(dt_s) / self.n_sub
        self.x = None
        self.w = (0.0, 0.0, 0.0)
        self.frame = None

    def reset(self, x_l=None, w_l=(0.0, 0.0, 0.0)) -> None:
        """Start at direction ``x_l`` (None: at the next command) with rate ``w_l``."""
        self.x = None if x_l is None else tuple(x_l)
        self.w = tuple(w_l)
        self.frame = None

    def update_in(self, x_g, frame=None):
        """:meth:`update` with the reference model's state carried by a moving frame.

        ``frame`` is a rotation (three rows of three floats, the frame's axes' components
        in the pad frame as columns) or ``None`` (the pad frame): the command is taken
        into the frame, shaped there and returned in the pad frame, so what is smoothed
        is the command *relative to the frame*: the state moves with the frame, whose
        own turns pass to the output as they are.  Where the frame starts or ends (a
        frame after ``None`` or ``None`` after a frame) the state (direction and rate) is
        carried over unchanged in the pad frame, so the output is continuous across the
        switch.  With ``frame`` ``None`` throughout this is :meth:`update`.

        Returns
        -------
        (tuple, tuple)
            ``(x_s, w_s)`` in the pad frame.
        """
        old = self.frame
        if (old is None) != (frame is None) and self.x is not None:
            x, w = self.x, self.w
            if old is not None:
                x, w = mat_vec_scalar(old, x), mat_vec_scalar(old, w)
            if frame is not None:
                x, w = mat_t_vec_scalar(frame, x), mat_t_vec_scalar(frame, w)
            self.x, self.w = x, w
        self.frame = frame
        if frame is None:
            return self.update(x_g)
        x_s, w_s = self.update(mat_t_vec_scalar(frame, x_g))
        return mat_vec_scalar(frame, x_s), mat_vec_scalar(frame, w_s)


    def update(self, x_g):
        """Advance one control period towards ``x_g``; returns ``(x_s, w_s)`` (pad frame)."""
        if self.x is None:
            self.x = tuple(x_g)
            return self.x, self.w
        # the components written out (no generators): the same operations in the same
        # order as the vector form of the docstring, a third of the time (the closed
        # loop's hot path)
        x0, x1, x2 = self.x
        w0, w1, w2 = self.w
        g0, g1, g2 = x_g
        wn2, c2 = self.wn * self.wn, 2.0 * self.zeta * self.wn
        h, acc_max, rate_max = self.h, self.acc_max, self.rate_max
        sqrt, atan2 = math.sqrt, math.atan2
        for _ in range(self.n_sub):
            a0, a1, a2 = x1 * g2 - x2 * g1, x2 * g0 - x0 * g2, x0 * g1 - x1 * g0
            sn = sqrt(a0 * a0 + a1 * a1 + a2 * a2)
            cs = x0 * g0 + x1 * g1 + x2 * g2
            ang = atan2(sn, cs)
            if sn < 1e-12:
                # reversed: about x x (-x_z, 0, x_x), a turn in the pad's x-z plane
                if cs < 0.0:
                    a0, a1, a2 = x0 * x1, -(x0 * x0 + x2 * x2), x1 * x2
                else:
                    a0, a1, a2 = 0.0, 0.0, 0.0
                sn = sqrt(a0 * a0 + a1 * a1 + a2 * a2) or 1.0
            k = ang / sn
            e0, e1, e2 = wn2 * k * a0 - c2 * w0, wn2 * k * a1 - c2 * w1, wn2 * k * a2 - c2 * w2
            na = sqrt(e0 ** 2 + e1 ** 2 + e2 ** 2)
            if na > acc_max:
                e0, e1, e2 = e0 * acc_max / na, e1 * acc_max / na, e2 * acc_max / na
            w0, w1, w2 = w0 + h * e0, w1 + h * e1, w2 + h * e2
            nw = sqrt(w0 ** 2 + w1 ** 2 + w2 ** 2)
            if nw > rate_max:
                w0, w1, w2 = w0 * rate_max / nw, w1 * rate_max / nw, w2 * rate_max / nw
                nw = rate_max
            if nw > 0.0:
                # exact rotation of x about w / |w| by |w| h (Rodrigues, w normal to x)
                cr, sr = math.cos(nw * h), math.sin(nw * h) / nw
                v0, v1, v2 = w1 * x2 - w2 * x1, w2 * x0 - w0 * x2, w0 * x1 - w1 * x0
                x0, x1, x2 = cr * x0 + sr * v0, cr * x1 + sr * v1, cr * x2 + sr * v2
                n = 1.0 / sqrt(x0 * x0 + x1 * x1 + x2 * x2)
                x0, x1, x2 = x0 * n, x1 * n, x2 * n
                d = w0 * x0 + w1 * x1 + w2 * x2
                w0, w1, w2 = w0 - d * x0, w1 - d * x1, w2 - d * x2
        self.x, self.w = (x0, x1, x2), (w0, w1, w2)
        return self.x, self.w


def turn_onto(a, b):
    """The smallest rotation taking unit vector ``a`` onto unit vector ``b`` (Rodrigues:
    ``I + [v]x + [v]x^2 / (1 + c)``, ``v = a x b``, ``c = a . b``), as three rows; ``None``
    when ``b`` is within 90 deg of ``-a`` (``c <= 0``: the rotation is then ill-conditioned
    near the reversal and not wanted here).

    Returns
    -------
    tuple or None
    """
    c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    if c <= 0.0:
        return None
    v0, v1, v2 = a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]
    k = 1.0 / (1.0 + c)
    return ((1.0 - k * (v1 * v1 + v2 * v2), -v2 + k * v0 * v1, v1 + k * v0 * v2),
            (v2 + k * v0 * v1, 1.0 - k * (v0 * v0 + v2 * v2), -v0 + k * v1 * v2),
            (-v1 + k * v0 * v2, v0 + k * v1 * v2, 1.0 - k * (v0 * v0 + v1 * v1)))


_SLOT = {"tvc": 0, "fin": 1, "thr": 2}


class ChannelAllocator:
    """Eqs. (54)-(55) in a Table-3 mode for one channel, with the per-mode effectors and
    authorities of ``config`` resolved once (the closed loop's hot path).

    ``allocator(m_ctr, mode, mu_c, mu_f, mu_t, low_thrust=False) -> (beta_tvc_rad,
    beta_fin_rad, beta_thr)``, the same result as
    :func:`rlvstab.control.allocation.allocate` (``low_thrust``: the thrust is below
    ``high_thrust_n``, mode 5's TVC authority is then ``tvc_primary_low_thrust_rad``).
    """

    def __init__(self, config: AllocationConfig):
        self.mu_eps = config.mu_eps
        self._modes = {}
        self._low_thrust_max = config.primary_max(Mode.TVC_FINS, True)
        self._tvc_fins = int(Mode.TVC_FINS)
        for mode, (prim, sec) in MODE_EFFECTORS.items():
            if prim is None:
                self._modes[int(mode)] = None
                continue
            self._modes[int(mode)] = (
                _SLOT[prim], config.primary_max(mode), None if sec is None else _SLOT[sec],
                config.secondary_max(mode) if config.clip_secondary else None)

    def __call__(self, m_ctr: float, mode: int, mu_c: float, mu_f: float, mu_t: float,
                 low_thrust: bool = False):
        spec = self._modes[int(mode)]
        if spec is None:
            return 0.0, 0.0, 0.0
        i1, max_1, i2, max_2 = spec
        if low_thrust and mode == self._tvc_fins:
            max_1 = self._low_thrust_max
        mus = (mu_c, mu_f, mu_t)
        b1, b2 = allocate_primary_secondary(m_ctr, mus[i1], max_1,
                                            None if i2 is None else mus[i2], max_2,
                                            self.mu_eps)
        out = [0.0, 0.0, 0.0]
        out[i1] = b1
        if i2 is not None:
            out[i2] = b2
        return out[0], out[1], out[2]


def allocate_channel(m_ctr: float, mode: int, mu_c: float, mu_f: float, mu_t: float,
                     config: AllocationConfig):
    """Eqs. (54)-(55) in a Table-3 mode for one channel (scalar): :class:`ChannelAllocator`.

    Returns
    -------
    (float, float, float)
        ``(beta_tvc_rad, beta_fin_rad, beta_thr)``.
    """
    return ChannelAllocator(config)(m_ctr, mode, mu_c, mu_f, mu_t)


class TrimLimits:
    """Statically trimmable angle-of-attack ranges of a configuration (reference shaping).

    Pitch-plane moment balance of Eq. (56) about the CG, per unit dynamic pressure, with the
    fins at any deflection within ``+-fin_max`` (Eqs. 27-28, exact ``sin`` law) and an extra
    authority ``M_extra`` independent of Q (thrusters, Eq. 35; TVC at the current thrust,
    Eq. 23)::

        trimmable(alpha)  <=>  req(alpha, M) <= margin * M_extra / Q,
        req = distance of -m_aero(alpha, M) from [margin * min m_fin, margin * max m_fin],

    with ``m_aero = (x_CP - x_CG) S_ref C_N`` and ``m_fin = -2 (x_fin - x_CG) S_fin
    C_fin_max sin(beta - alpha) cos(beta)`` (m^3).  For the reconstructed first stage the
    trimmable set is ``[0, alpha_nose]`` (nose-first) and ``[alpha_base, pi]`` (base-first);
    in between the body moment exceeds the control moment and drives the stage towards its
    natural trim (``x_CP = x_CG``) base-first.  The two boundaries are tabulated against
    Mach and ``x = margin M_extra / Q`` (log-spaced) once, and interpolated at run time.

    Parameters
    ----------
    table : AeroTable
        Aerodynamic table of the configuration.
    vehicle : Vehicle
        Fin data and reference area.
    x_cg_m : float
        CG station used for the table, m.
    fin_max_rad : float
        Fin authority (Table 3 primary: 35 deg).
    margin : float
        Fraction of the control authority allowed for trim (the rest is left for
        stabilisation), in (0, 1].
    """

    def __init__(self, table, vehicle, x_cg_m: float, fin_max_rad: float = math.radians(35.0),
                 margin: float = 0.8):
        import numpy as np
        self.margin = float(margin)
        alpha = np.radians(np.arange(0.0, 180.01, 0.5))
        mach = np.asarray(table.mach, float)
        A, M = np.meshgrid(alpha, mach)
        cd, cl, xcp = table.coefficients_array(A, M)
        cn = cl * np.cos(A) + cd * np.sin(A)
        m_a = (xcp - x_cg_m) * vehicle.aero.s_ref_m2 * cn
        f = vehicle.fins
        d = f.x_fin_m - x_cg_m
        b = np.linspace(-fin_max_rad, fin_max_rad, 57)
        mf = (-d * 2.0 * f.area_m2 * f.c_fin_max
              * np.sin(b[None, None, :] - A[..., None]) * np.cos(b[None, None, :]))
        lo, hi = margin * mf.min(-1), margin * mf.max(-1)
        need = -m_a
        req = np.maximum(0.0, np.maximum(lo - need, need - hi))
        self.log_x = np.linspace(-3.0, 5.0, 81)
        xs = 10.0 ** self.log_x
        nose = np.empty((mach.size, xs.size))
        base = np.empty((mach.size, xs.size))
        for k, x in enumerate(xs):
            bad = req > x
            for j in range(mach.size):
                idx = np.flatnonzero(bad[j])
                if idx.size == 0:
                    nose[j, k], base[j, k] = math.pi, 0.0
                else:
                    nose[j, k] = alpha[max(idx[0] - 1, 0)]
                    base[j, k] = alpha[min(idx[-1] + 1, alpha.size - 1)]
        self.mach = [float(v) for v in mach]
        self._nose = nose.tolist()
        self._base = base.tolist()
        self._lx = [float(v) for v in self.log_x]

    def limits(self, mach: float, q_pa: float, m_extra_nm: float):
        """``(alpha_nose_max, alpha_base_min)`` in rad at a flight condition (scalar)."""
        import bisect
        if q_pa <= 0.0:
            return math.pi, 0.0
        x = self.margin * max(m_extra_nm, 1e-12) / q_pa
        lx = math.log10(x)
        ls = self._lx
        if lx >= ls[-1]:
            return math.pi, 0.0
        lx = max(lx, ls[0])
        k = min(bisect.bisect_right(ls, lx) - 1, len(ls) - 2)
        wk = (lx - ls[k]) / (ls[k + 1] - ls[k])
        ms = self.mach
        mach = min(max(mach, ms[0]), ms[-1])
        j = min(bisect.bisect_right(ms, mach) - 1, len(ms) - 2)
        wj = (mach - ms[j]) / (ms[j + 1] - ms[j])
        out = []
        for tab in (self._nose, self._base):
            a = tab[j][k] + wk * (tab[j][k + 1] - tab[j][k])
            b = tab[j + 1][k] + wk * (tab[j + 1][k + 1] - tab[j + 1][k])
            out.append(a + wj * (b - a))
        return out[0], out[1]


def turn_towards(x, target, max_angle):
    """Rotate unit vector ``x`` towards ``target`` by at most ``max_angle`` (great circle)."""
    d = x[0] * target[0] + x[1] * target[1] + x[2] * target[2]
    d = max(-1.0, min(1.0, d))
    ang = math.acos(d)
    if ang <= max_angle or ang < 1e-12:
        return tuple(target)
    ox, oy, oz = target[0] - d * x[0], target[1] - d * x[1], target[2] - d * x[2]
    n = math.sqrt(ox * ox + oy * oy + oz * oz)
    if n < 1e-12:  # exactly opposite: turn in the pad's x-z plane
        ox, oy, oz = -x[2], 0.0, x[0]
        n = math.sqrt(ox * ox + oz * oz) or 1.0
    ox, oy, oz = ox / n, oy / n, oz / n
    c, s = math.cos(max_angle), math.sin(max_angle)
    return (c * x[0] + s * ox, c * x[1] + s * oy, c * x[2] + s * oz)


class AlphaLimiter:
    """Projects the guidance's pointing reference onto the trimmable set (reference shaping).

    After separation the reference direction ``x_ref`` is kept within ``alpha_nose`` of the
    air-relative velocity (nose-first side) or within ``pi - alpha_base`` of its opposite
    (base-first side), the limits of :class:`TrimLimits` at the current Mach, Q and extra
    authority.  The side changes only from nose-first to base-first (the aerodynamic moment
    helps that flip), as soon as the requested ``alpha_eff`` leaves the nose-first cone (or
    the actual one exceeds 90 deg): the flip-over is then flown as a quick, aerodynamically
    assisted weathervane to the base-first cone instead of a slow ramp through angles of
    attack that cannot be trimmed.  A base-first to nose-first flip at non-negligible Q is
    against the aerodynamics and beyond the effectors, so the stage stays base-first.
    Base-first, a request outside the cone is replaced by the zero-lift attitude (base
    exactly into the air flow, ``zero_lift=True``, default) rather than the cone's edge: the
    drag-aware CTV predicts its zero-effort trajectory with that attitude, whereas flying
    at the edge (alpha ~ 120-135 deg) adds a lift the guidance does not model (tens of km of
    range in the DRL descent).
    """

    def __init__(self, limits: TrimLimits, zero_lift: bool = True):
        self.limits = limits
        self.zero_lift = bool(zero_lift)
        self.base_side = False
        self.active = False

    def shape(self, x_ref, u_air, mach, q_pa, m_extra_nm, alpha_eff_actual):
        """Shaped reference and ``cos(delta)``.

        Parameters
        ----------
        x_ref : tuple
            Requested body-axis direction (L frame, unit).
        u_air : tuple
            Unit air-relative velocity (L frame).
        mach, q_pa, m_extra_nm : float
            Flight condition and Q-independent control moment, N m.
        alpha_eff_actual : float
            Current effective angle of attack, rad.

        Returns
        -------
        (tuple, float)
        """
        a_n, a_b = self.limits.limits(mach, q_pa, m_extra_nm)
        c = max(-1.0, min(1.0, x_ref[0] * u_air[0] + x_ref[1] * u_air[1] + x_ref[2] * u_air[2]))
        a_req = math.acos(c)
        if not self.base_side and (a_req > a_n or alpha_eff_actual > 0.5 * math.pi):
            self.base_side = True
        if self.base_side:
            lim = math.pi - a_b
            w = (-u_air[0], -u_air[1], -u_air[2])
            if math.pi - a_req <= lim:
                out = tuple(x_ref)
            elif self.zero_lift:
                out = w
            else:
                out = turn_towards(w, x_ref, lim)
        else:
            out = turn_towards(u_air, x_ref, a_n) if a_req > a_n else tuple(x_ref)
        cd = out[0] * x_ref[0] + out[1] * x_ref[1] + out[2] * x_ref[2]
        self.active = cd < 1.0 - 1e-12
        return out, cd


def aero_propulsive_reference(a_req, u_air, thrust_min_n, thrust_max_n, mass_kg, q_pa,
                              s_ref_m2, c_n_alpha_abs, max_tilt_rad, k0_mps2=0.7):
    """Base-first attitude and thrust that realise a guidance acceleration (recovery burn).

    The CTV guidance (Eq. 47) asks for a thrust acceleration ``a_req`` assuming the thrust
    direction is free and nothing else changes.  Flying base-first (``x_b`` near ``w =
    -u_air``) and tilting the body by a small angle ``eps`` towards a unit direction ``e``
    normal to ``w`` gives a lateral acceleration

        a_lat = (T sin(eps) - Q S_ref C_N(pi - eps)) / m  ~  k eps,
        k = (T - Q S_ref |C_N_alpha|) / m,

    because the body's normal force opposes the cross-flow, i.e. acts along ``-e``: at high
    dynamic pressure (``Q S |C_N_alpha| > T``) the aerodynamic force dominates and the
    lateral response to a tilt is *reversed* (tilt away from the target to move towards
    it).  The reference therefore tilts by ``eps = |a_perp| / |k|`` along ``sgn(k) e_req``
    (regularised near ``k = 0``, clamped to ``max_tilt_rad``, the trim cone), and the
    thrust is the braking component
    ``m a_req . w / cos(eps)`` within the engine's range, or zero when the guidance asks
    for no braking (``a_req . w <= 0``).

    Parameters
    ----------
    a_req : tuple
        Requested thrust acceleration (pad frame L), m/s^2.
    u_air : tuple
        Unit air-relative velocity (L).
    thrust_min_n, thrust_max_n : float
        Engine range, N.
    mass_kg, q_pa, s_ref_m2 : float
        Mass, dynamic pressure and reference area.
    c_n_alpha_abs : float
        ``|dC_N/dalpha|`` near base-first, 1/rad.
    max_tilt_rad : float
        Largest tilt from base-first allowed (trim cone).
    k0_mps2 : float
        Regularisation of the inverse, m/s^2 per rad: ``eps = a_perp k / (k^2 + k0^2)``
        (equal to ``a_perp / k`` for ``|k| >> k0``, bounded by ``a_perp / (2 k0)`` and
        continuous where the lateral response changes sign).

    Returns
    -------
    (tuple, float)
        Reference body-axis direction (L) and thrust, N.
    """
    w = (-u_air[0], -u_air[1], -u_air[2])
    a_par = a_req[0] * w[0] + a_req[1] * w[1] + a_req[2] * w[2]
    perp = (a_req[0] - a_par * w[0], a_req[1] - a_par * w[1], a_req[2] - a_par * w[2])
    a_perp = math.sqrt(perp[0] ** 2 + perp[1] ** 2 + perp[2] ** 2)
    if a_par <= 0.0:
        thrust = 0.0
    else:
        thrust = min(max(mass_kg * a_par, thrust_min_n), thrust_max_n)
    k = (thrust - q_pa * s_ref_m2 * c_n_alpha_abs) / mass_kg
    if a_perp < 1e-9:
        return w, thrust
    # regularised inverse eps = a_perp k / (k^2 + k0^2): smooth through k = 0 (no lateral
    # authority, where a_perp / |k| would jump between the two edges of the cone)
    eps_s = a_perp * k / (k * k + k0_mps2 * k0_mps2)
    eps = min(abs(eps_s), max_tilt_rad)
    if eps < 1e-12:
        return w, thrust
    sg = 1.0 if eps_s > 0.0 else -1.0
    e = (sg * perp[0] / a_perp, sg * perp[1] / a_perp, sg * perp[2] / a_perp)
    c, s = math.cos(eps), math.sin(eps)
    x = (c * w[0] + s * e[0], c * w[1] + s * e[1], c * w[2] + s * e[2])
    if thrust > 0.0:
        thrust = min(max(thrust / max(c, 0.1), thrust_min_n), thrust_max_n)
    return x, thrust
