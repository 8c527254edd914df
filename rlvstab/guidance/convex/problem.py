"""Powered-descent problem data and the parametrised second-order cone programme.

Fuel-optimal descent to the recovery pad (pad frame: ``x, y`` horizontal, ``z`` up, origin
on the deck), posed by lossless convexification (Açıkmeşe & Ploen 2007; Blackmore,
Açıkmeşe & Scharf 2010) with the states ``r, v`` and the log-mass ``z = ln m``, the
thrust acceleration ``u = T / m`` and its slack ``sigma >= |u|``:

    dr/dt = v,   dv/dt = u + g + D(r, v, z, u/|u|),   dz/dt = -sigma / (Isp g0)

    |u| <= sigma
    T_min e^{-zr} [1 - dz + dz^2 / 2] <= sigma <= T_max e^{-zr} [1 - dz],  dz = z - zr

the Taylor forms of ``T_min e^{-z} <= sigma <= T_max e^{-z}`` (the upper one conservative)
about the log-mass ``zr(t)`` of the reference trajectory (Açıkmeşe & Ploen expand about the
lightest reachable mass ``ln(m0 - T_max t / (Isp g0))``; with this booster's thrust-to-
weight ratio of ~7 that mass falls below the dry mass within the burn, so the expansion is
taken about the iterate, exact at convergence), and ``ln(max(m0 - T_max t / (Isp g0),
m_dry)) <= z <= ln(m0 - T_min t / (Isp g0))``.  The
aerodynamic drag of the stage flown base-first, ``D = -(rho S C_D / 2 m) |v| v`` (or the
table's drag and lift with the body axis along the thrust, affine in ``u`` per node after
linearisation: ``scvx.linearise``), is linearised about a reference trajectory
(successive convexification, Mao, Szmuk & Açıkmeşe 2016) with a virtual control that
keeps every subproblem feasible and a
quadratic trust-region penalty (the penalised trust region of Malyuta et al., IEEE
Control Systems 2022).  Further constraints: the thrust within ``kappa`` of ``-v``
(base first: the engine faces the flow) while the speed is above a threshold, a glide
slope over the pad, a tilt limit from the vertical in the last nodes, an optional
dynamic-pressure ceiling (linearised), a landing-approach limit on the descent rate, a
thrust margin left to the follower, and the terminal state ``r = 0``, ``v = (0, 0,
-touchdown_speed_mps)`` with a vertical thrust.  Rate bounds make the plan flyable: the
thrust direction turns at most ``omega h_k`` between nodes, linear like the pointing
cone about the reference's unit directions ``d_k``,

    d_k . u_{k+1} + b_k >= cos(omega h_k) sigma_{k+1},
    d_{k+1} . u_k + b'_k >= cos(omega h_k) sigma_k,

with penalised buffers ``b, b' >= 0`` (virtual buffers, Malyuta et al. 2022: a subproblem
about a poor reference stays feasible; they vanish at convergence), and the thrust
changes at most ``Tdot h_k``, ``|m_{k+1} sigma_{k+1} - m_k sigma_k| <= Tdot h_k`` with the
reference's masses.  A re-plan's first node may be tied to the command in force
(direction within a small angle, thrust within a range; the pointing cone then does not
apply at that node).  A quadratic smoothing term ``w_smooth sum |u_{k+1} - u_k|^2 / h_k``
resolves the thrust direction where the fuel cost leaves it free (at the engine floor a
plan without it zigzags within the cone from node to node).  A terminal approach corridor
(optional, ``DescentSpec.corridor_height_m``) makes the plan end in the vertical descent
of landing boosters: at the nodes whose reference height is below ``h_c``, ``|r_xy| <= r_c
+ z tan(theta) + s_k`` (and optionally ``|v_xy| <= v_c + s'_k``), second-order cones with
penalised slacks ``s, s' >= 0`` (a state already outside the corridor keeps the
subproblem feasible; they vanish once the plan reaches it).  Without it the fuel-optimal
plans left the horizontal traverse to the last seconds (closed loop, severe gusts: 45-55 m
off at 50 m height, 7-10 m/s across), where the follower's terminal flare no longer lets
the stage tilt to finish it.

The cone programme is assembled directly as Clarabel's sparse matrices (``min x'Px/2 +
q'x`` subject to ``A x + s = b``, ``s`` in a product of the zero, non-negative and
second-order cones): the index layout is fixed per node count, the values are recomputed
from the reference at each solve in a few vectorised array operations.  Through cvxpy
the same programme (kept in ``tests/unit/test_convex_socp.py`` as an independent
transcription) cost about 13 ms of compilation and parameter checks on top of the
solver's 25 ms; assembled here it costs under 1 ms.  Variables are scaled (length
``L``, speed ``V``, time ``L / V``); the nodes may be spaced unevenly in time
(``node_fractions``: finer near touchdown).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import clarabel
import numpy as np
from scipy import sparse

from rlvstab.errors import ConfigError

__all__ = ["DescentSpec", "DescentSOCP", "touchdown_grid", "OPTIMAL", "OPTIMAL_INACCURATE"]

G0_MPS2 = 9.80665
#: Status strings of a solved subproblem (cvxpy's names, kept for the callers).
OPTIMAL, OPTIMAL_INACCURATE = "optimal", "optimal_inaccurate"


@dataclass(frozen=True)
class DescentSpec:
    """Vehicle and constraint data of the descent problem (SI units, radians).

    Attributes
    ----------
    isp_s : float
        Specific impulse, s.
    thrust_min_n, thrust_max_n : float
        Engine throttle range while the engine burns, N.
    dry_mass_kg : float
        Mass with empty tanks, kg (a lower bound on the final mass).
    s_ref_m2 : float
        Aerodynamic reference area, m^2.
    pointing_half_angle_rad : float
        ``kappa``: the thrust stays within this angle of ``-v`` while ``|v|`` exceeds
        ``pointing_speed_mps``, in (0, pi/2).
    pointing_speed_mps : float
        Speed above which the pointing cone applies, m/s.
    glide_slope_rad : float
        Minimum elevation of the stage seen from the pad, in [0, pi/2).
    tilt_max_rad : float
        Maximum angle of the thrust from the pad vertical over the last
        ``terminal_tilt_nodes`` nodes.
    terminal_tilt_nodes : int
        Number of final nodes with the tilt limit.
    q_max_pa : float
        Dynamic-pressure ceiling, Pa (``inf``: none).
    thrust_plan_fraction : float
        The plan uses at most this fraction of ``thrust_max_n``, in (0, 1]: the rest is
        the follower's authority to correct deviations from the plan (a plan that needs
        full thrust in its final burn leaves none).
    touchdown_speed_mps : float
        Planned descent rate at touchdown, m/s (the terminal state is ``r = 0``, ``v = (0,
        0, -touchdown_speed_mps)``): a stage whose engine floor exceeds its weight cannot
        hover, and a plan ending at rest stops it just above the deck, from where the
        floor lifts it again.
    approach_time_s, approach_speed_mps : float
        Landing-approach limit on the descent rate, ``-v_z <= approach_speed_mps + z /
        approach_time_s`` (``approach_time_s = inf``: none): the final braking starts
        high enough to be followed, instead of a full-thrust burn in the last seconds.
    turn_rate_max_radps : float
        Largest turn rate of the thrust direction, rad/s (what the attitude loop can
        follow): between nodes the plan's direction turns by at most ``turn_rate_max_radps
        h`` (linearised about the reference's direction), and the follower's command turns
        at most this fast (``inf``: no bound).
    thrust_rate_max_nps : float
        Largest rate of change of the thrust magnitude, N/s: between nodes ``|sigma[k+1] -
        sigma[k]| <= thrust_rate_max_nps h / m_ref``, and the follower's command changes
        at most this fast (``inf``: no bound).
    corridor_height_m : float
        Terminal approach corridor (the vertical descent of landing boosters): at the
        nodes after the first whose reference height is below this, m, the horizontal
        offset is ``|r_xy| <= corridor_radius_m + z tan(corridor_half_angle_rad)`` and
        the horizontal speed ``|v_xy| <= corridor_speed_mps``, each with a penalised
        slack (a state already outside the corridor keeps the subproblem feasible; the
        slacks vanish once the plan reaches it).  0: no corridor.
    corridor_radius_m, corridor_half_angle_rad, corridor_speed_mps : float
        See ``corridor_height_m`` (``corridor_speed_mps = inf``: no speed bound).
    """

    isp_s: float
    thrust_min_n: float
    thrust_max_n: float
    dry_mass_kg: float
    s_ref_m2: float
    pointing_half_angle_rad: float = math.radians(20.0)
    pointing_speed_mps: float = 30.0
    glide_slope_rad: float = math.radians(30.0)
    tilt_max_rad: float = math.radians(10.0)
    terminal_tilt_nodes: int = 3
    q_max_pa: float = math.inf
    thrust_plan_fraction: float = 0.8
    approach_time_s: float = 4.0
    approach_speed_mps: float = 3.0
    touchdown_speed_mps: float = 0.0
    turn_rate_max_radps: float = math.radians(10.0)
    thrust_rate_max_nps: float = 400.0e3
    corridor_height_m: float = 0.0
    corridor_radius_m: float = 1.0
    corridor_half_angle_rad: float = math.radians(5.0)
    corridor_speed_mps: float = math.inf

    def __post_init__(self):
        checks = (
            ("isp_s", self.isp_s > 0.0, "a positive number of seconds"),
            ("thrust_min_n", self.thrust_min_n > 0.0, "a positive force below thrust_max_n"),
            ("thrust_max_n", self.thrust_max_n > self.thrust_min_n,
             "a force above thrust_min_n"),
            ("dry_mass_kg", self.dry_mass_kg > 0.0, "a positive mass"),
            ("s_ref_m2", self.s_ref_m2 >= 0.0, "an area >= 0"),
            ("pointing_half_angle_rad", 0.0 < self.pointing_half_angle_rad < 0.5 * math.pi,
             "an angle in (0, 90) deg"),
            ("pointing_speed_mps", self.pointing_speed_mps >= 0.0, "a speed >= 0"),
            ("glide_slope_rad", 0.0 <= self.glide_slope_rad < 0.5 * math.pi,
             "an angle in [0, 90) deg"),
            ("tilt_max_rad", 0.0 < self.tilt_max_rad <= 0.5 * math.pi,
             "an angle in (0, 90] deg"),
            ("terminal_tilt_nodes", self.terminal_tilt_nodes >= 1, "an integer >= 1"),
            ("q_max_pa", self.q_max_pa > 0.0, "a pressure > 0 (inf: no ceiling)"),
            ("thrust_plan_fraction", 0.0 < self.thrust_plan_fraction <= 1.0
             and self.thrust_plan_fraction * self.thrust_max_n > self.thrust_min_n,
             "a fraction in (0, 1] leaving the planned maximum above thrust_min_n"),
            ("approach_time_s", self.approach_time_s > 0.0, "a time > 0 s (inf: none)"),
            ("approach_speed_mps", self.approach_speed_mps >= 0.0, "a speed >= 0"),
            ("touchdown_speed_mps", 0.0 <= self.touchdown_speed_mps
             <= self.approach_speed_mps, "a speed in [0, approach_speed_mps]"),
            ("turn_rate_max_radps", self.turn_rate_max_radps > 0.0,
             "a rate > 0 (inf: no bound)"),
            ("thrust_rate_max_nps", self.thrust_rate_max_nps > 0.0,
             "a rate > 0 (inf: no bound)"),
            ("corridor_height_m", self.corridor_height_m >= 0.0, "a height >= 0 (0: none)"),
            ("corridor_radius_m", self.corridor_radius_m >= 0.0, "a distance >= 0"),
            ("corridor_half_angle_rad", 0.0 <= self.corridor_half_angle_rad
             < 0.5 * math.pi, "an angle in [0, 90) deg"),
            ("corridor_speed_mps", self.corridor_speed_mps >= 0.0,
             "a speed >= 0 (inf: no bound)"),
        )
        for key, ok, allowed in checks:
            value = getattr(self, key)
            if not ok or (isinstance(value, float) and math.isnan(value)):
                raise ConfigError(f"must be {allowed}", key=key, value=value)

    @property
    def alpha_spm(self) -> float:
        """Mass-flow coefficient ``1 / (Isp g0)``, s/m (Eq. 26)."""
        return 1.0 / (self.isp_s * G0_MPS2)


def touchdown_grid(n_nodes: int, fine_fraction: float = 0.0, fine_share: float = 0.0):
    """Node times as fractions of the time of flight, finer near touchdown.

    Parameters
    ----------
    n_nodes : int
        Number of nodes.
    fine_fraction : float
        Share of the time of flight (the last part) given ``fine_share`` of the intervals;
        0: uniform nodes.
    fine_share : float
        Share of the intervals in that last part, in [0, 1).

    Returns
    -------
    numpy.ndarray, shape (n_nodes,)
        Increasing from 0 to 1.
    """
    n_int = int(n_nodes) - 1
    if fine_fraction <= 0.0 or fine_share <= 0.0:
        return np.linspace(0.0, 1.0, int(n_nodes))
    n_fine = max(1, min(n_int - 1, int(round(fine_share * n_int))))
    coarse = np.linspace(0.0, 1.0 - fine_fraction, n_int - n_fine + 1)
    fine = np.linspace(1.0 - fine_fraction, 1.0, n_fine + 1)[1:]
    return np.concatenate([coarse, fine])


class _Rows:
    """Triplets ``(row, col, value)`` and right-hand sides of a block of constraint rows.

    ``shapes``: the entries' broadcast shapes of an earlier assembly of the same layout
    (:class:`_Layout`); then only the values are broadcast (the indices are the layout's).
    """

    def __init__(self, shapes=None):
        self.rows, self.cols, self.vals, self.b = [], [], [], []
        self.count = 0
        self.shapes = []
        self._known = None if shapes is None else iter(shapes)

    def add(self, n_rows: int, entries, b) -> None:
        """Rows ``count .. count + n_rows``; ``entries`` of ``(local_row, col, value)``."""
        for r, c, v in entries:
            if self._known is None:
                r, c, v = np.broadcast_arrays(np.asarray(r), np.asarray(c),
                                              np.asarray(v, float))
                self.rows.append(r.ravel() + self.count)
                self.cols.append(c.ravel())
                self.shapes.append(r.shape)
            else:
                v = _filled(v, next(self._known))
            self.vals.append(v.ravel())
        self.b.append(_filled(b, (n_rows,)))
        self.count += n_rows


def _filled(x, shape) -> np.ndarray:
    """``x`` (float) broadcast to ``shape`` as a new array (a copy of the values: as
    ``numpy.broadcast_to(x, shape).ravel()``, without its per-call cost)."""
    x = np.asarray(x, float)
    if x.shape == shape:
        return x
    out = np.empty(shape)
    out[...] = x
    return out


class _Layout:
    """The sparsity of the constraint matrix for one set of optional blocks, and the map
    from the triplets' values to the CSC data scipy would build from them.

    ``scipy.sparse.csc_matrix((vals, (rows, cols)))`` buckets the triplets by column in
    their order, sorts each column's rows (:meth:`~scipy.sparse.csc_matrix.sort_indices`)
    and sums duplicates left to right; the permutation depends on the indices only, so it
    is found once (sorting the triplets' positions as the data) and each later assembly
    takes ``vals[perm]`` and adds the duplicates in the same order: the same matrix to the
    bit, without the conversion.  :meth:`DescentSOCP.assemble` checks that against scipy
    on the layout's first use and keeps scipy's conversion if they differ.
    """

    def __init__(self, shapes, rows, cols, shape):
        self.shapes = shapes
        self.shape = shape
        nnz, n_col = len(rows), shape[1]
        order = np.argsort(cols, kind="stable")
        counts = np.bincount(cols, minlength=n_col)
        indptr = np.zeros(n_col + 1, dtype=np.int64)
        np.cumsum(counts, out=indptr[1:])
        trace = sparse.csc_matrix((order.astype(float), rows[order], indptr), shape=shape)
        trace.sort_indices()
        self.perm = trace.data.astype(np.int64)
        idx = trace.indices
        col = np.repeat(np.arange(n_col), counts)
        new = np.ones(nnz, dtype=bool)
        new[1:] = (idx[1:] != idx[:-1]) | (col[1:] != col[:-1])
        self.first = np.flatnonzero(new)
        length = np.diff(np.append(self.first, nnz))
        # pass p adds the p-th duplicate of every group that has one
        self.passes = [(np.flatnonzero(length > p), p) for p in range(1, int(length.max()))]
        self.indices = idx[self.first]
        self.indptr = np.zeros(n_col + 1, dtype=idx.dtype)
        np.cumsum(np.bincount(col[self.first], minlength=n_col), out=self.indptr[1:])
        self.exact = True
        self.scratch = None

    def matrix(self, vals, scratch: bool = False) -> sparse.csc_matrix:
        """The CSC matrix of the triplets' values ``vals`` (in the layout's order);
        ``scratch``: the layout's own matrix, its values overwritten (for a solver that
        copies its data: no new matrix per solve)."""
        d = vals[self.perm]
        data = d[self.first]
        for groups, p in self.passes:
            data[groups] += d[self.first[groups] + p]
        if scratch and self.scratch is not None:
            self.scratch.data[:] = data
            return self.scratch
        out = sparse.csc_matrix((data, self.indices.copy(), self.indptr.copy()),
                                shape=self.shape)
        if scratch:
            self.scratch = _CscLists.keep_indices(out)
        return out


class _CscLists:
    """A CSC matrix as Clarabel's Python binding reads it, its arrays as Python lists.

    The binding takes ``data``, ``indices``, ``indptr``, ``shape`` and
    ``has_canonical_format`` from the object it is given and converts each array to a
    Rust vector element by element, which from a list is cheaper than from a numpy array:
    measured on the closed-loop DRL's 52 subproblems (832 variables, 1 455 rows, 4 710
    non-zeros), the solver's set-up 3.4 ms -> 2.3-2.6 ms (2.75 ms with the ``tolist``
    copies), the same values to the bit.
    """

    __slots__ = ("data", "indices", "indptr", "shape", "has_canonical_format")

    def __init__(self, m: sparse.csc_matrix):
        """``m``: the CSC matrix handed over (its values copied, its index lists copied
        or taken from :meth:`keep_indices`)."""
        self.data = m.data.tolist()
        # a layout's scratch matrix keeps its index lists (its indices never change)
        known = getattr(m, "_index_lists", None)
        self.indices, self.indptr = (m.indices.tolist(), m.indptr.tolist()) \
            if known is None else known
        self.shape = m.shape
        self.has_canonical_format = bool(m.has_canonical_format)

    @staticmethod
    def keep_indices(m: sparse.csc_matrix) -> sparse.csc_matrix:
        """Mark ``m`` to keep its index lists for the next hand-overs.

        Parameters
        ----------
        m : scipy.sparse.csc_matrix
            A layout's scratch matrix (only its values are ever overwritten).

        Returns
        -------
        scipy.sparse.csc_matrix
            ``m`` itself.
        """
        m._index_lists = (m.indices.tolist(), m.indptr.tolist())
        return m


class DescentSOCP:
    """The convex subproblem of one successive-convexification iteration (Clarabel).

    Built once for ``n_nodes`` (index layout and settings); :meth:`solve` assembles the
    matrices from the initial state, time of flight, gravity, the reference trajectory's
    aerodynamic linearisation and the pointing axes, and solves.  Scaled units: length
    ``length_m``, speed ``speed_mps``.

    Parameters
    ----------
    spec : DescentSpec
    n_nodes : int
        Number of nodes (>= 5).
    length_m, speed_mps : float
        Scales of position and velocity.
    w_fuel, w_virtual, w_trust : float
        Weights of the final log-mass (``w_fuel = 100``: one unit per per cent of mass),
        the virtual-control 1-norm (and the turn-rate buffers') and the trust-region
        penalty.
    node_fractions : array_like, optional
        Node times as fractions of the time of flight (increasing, 0 to 1; default
        uniform; :func:`touchdown_grid`).
    w_smooth : float
        Weight of the smoothing ``sum_k |u_{k+1} - u_k|^2 / h_k`` (scaled units): on the
        DRL's first plan (N = 40) it costs 1-2 % of the recovery propellant.
    solver_tolerance : float
        Clarabel's duality-gap (absolute and relative) and feasibility tolerances of a
        subproblem in scaled units (Clarabel's default 1e-8).  The successive
        convexification stops on its own criteria (virtual control, trust region), far
        above 1e-6: tighter subproblems only cost interior-point iterations.
    """

    def __init__(self, spec: DescentSpec, n_nodes: int = 40, length_m: float = 1000.0,
                 speed_mps: float = 100.0, w_fuel: float = 100.0, w_virtual: float = 1.0e4,
                 w_trust: float = 1.0, node_fractions=None, w_smooth: float = 1.0,
                 solver_tolerance: float = 1.0e-8):
        if int(n_nodes) < 5:
            raise ConfigError("must be an integer >= 5", key="n_nodes", value=n_nodes)
        self.spec = spec
        self.n = n = int(n_nodes)
        self.L, self.V = float(length_m), float(speed_mps)
        self.A = self.V * self.V / self.L          # acceleration scale
        self.w_fuel, self.w_vc, self.w_tr = float(w_fuel), float(w_virtual), float(w_trust)
        self.w_smooth = float(w_smooth)
        grid = np.linspace(0.0, 1.0, n) if node_fractions is None \
            else np.asarray(node_fractions, dtype=float)
        if grid.shape != (n,) or grid[0] != 0.0 or grid[-1] != 1.0 \
                or not np.all(np.diff(grid) > 0.0):
            raise ConfigError("must increase from 0 to 1 with one value per node",
                              key="node_fractions", value=node_fractions)
        self.grid = grid
        # variable layout: r, v (n x 3), z (n), u (n x 3), sigma (n), nu, |nu| ((n-1) x 3)
        k = np.arange(n)
        self.ir = (3 * k[:, None] + np.arange(3)).astype(np.int64)
        self.iv = self.ir + 3 * n
        self.iz = 6 * n + k
        self.iu = self.ir + 7 * n
        self.i_s = 10 * n + k
        self.inu = 11 * n + self.ir[:-1]
        self.it = self.inu + 3 * (n - 1)
        # buffers of the linearised turn-rate rows (virtual buffers, Malyuta et al. 2022):
        # ib[0, k] of d_k . u_{k+1}, ib[1, k] of d_{k+1} . u_k
        self.ib = (11 * n + 6 * (n - 1) + np.arange(2 * (n - 1))).reshape(2, n - 1)
        self.n_var = 11 * n + 8 * (n - 1)
        # slacks of the terminal corridor (position, speed) per node, only with a corridor
        self.ic = None
        if spec.corridor_height_m > 0.0:
            self.ic = (self.n_var + np.arange(2 * n)).reshape(2, n)
            self.n_var += 2 * n
        if not 0.0 < solver_tolerance < 1.0e-2:
            raise ConfigError("must be in (0, 0.01)", key="solver_tolerance",
                              value=solver_tolerance)
        self.settings = clarabel.DefaultSettings()
        self.settings.verbose = False
        tol = float(solver_tolerance)
        self.settings.tol_gap_abs = self.settings.tol_gap_rel = self.settings.tol_feas = tol
        self._layouts: dict = {}
        self._p_layouts: dict = {}

    def share_layouts(self, layouts: dict) -> None:
        """Keep the matrices' index layouts in ``layouts`` instead of this subproblem's own.

        A layout (:class:`_Layout`, and the objective's) is built on the first assembly of
        a set of optional blocks, about 2 ms each (14 in a closed-loop DRL); subproblems
        equal in :meth:`layout_key` that share ``layouts`` build each of them once.

        Parameters
        ----------
        layouts : dict
            Kept by the caller (e.g. in a memo shared by flights) for subproblems equal in
            :meth:`layout_key`; filled on use.  Call before the first solve.
        """
        self._layouts = layouts.setdefault("A", {})
        self._p_layouts = layouts.setdefault("P", {})

    def layout_key(self) -> tuple:
        """What the matrices' index layouts depend on.

        Returns
        -------
        tuple
            The spec (its optional blocks), the node count, the scales and the objective's
            weights, and the node fractions (which do not enter a layout but are kept, to
            be safe): subproblems equal in it may :meth:`share_layouts`.
        """
        return (self.spec, self.n, self.L, self.V, self.w_fuel, self.w_vc, self.w_tr,
                self.w_smooth, tuple(self.grid.tolist()))

    # ---- assembly ---------------------------------------------------------------------
    def _equalities(self, eq: _Rows, x0: dict, h, c) -> None:
        """Boundary conditions and the trapezoidal dynamics (rows of the zero cone)."""
        n, ir, iv, iz, iu, i_s = self.n, self.ir, self.iv, self.iz, self.iu, self.i_s
        e3 = np.arange(3)
        eq.add(3, [(e3, ir[0], 1.0)], x0["r0"])
        eq.add(3, [(e3, iv[0], 1.0)], x0["v0"])
        eq.add(1, [(0, iz[0], 1.0)], x0["z0"])
        eq.add(3, [(e3, ir[n - 1], 1.0)], 0.0)
        eq.add(3, [(e3, iv[n - 1], 1.0)], [0.0, 0.0, -self.spec.touchdown_speed_mps / self.V])
        eq.add(2, [(e3[:2], iu[n - 1, :2], 1.0)], 0.0)
        m = n - 1
        rows = 3 * np.arange(m)[:, None] + e3          # (m, 3): interval k, component i
        hh = h[:, None]
        eq.add(3 * m, [(rows, ir[1:], 1.0), (rows, ir[:-1], -1.0),
                       (rows, iv[:-1], -0.5 * hh), (rows, iv[1:], -0.5 * hh)], 0.0)
        # v[k+1] - v[k] - h/2 (u[k] + u[k+1] + D[k] + D[k+1]) - nu[k] = h g, with the affine
        # aerodynamics D[k] = dc[k] + DV[k] v[k] + dz[k] z[k] + dh[k] r_z[k] + LU[k] u[k]
        r3 = rows[:, :, None]                              # (m, 3, 1) row of component i
        w = -0.5 * h[:, None, None]
        ent = [(rows, iv[1:], 1.0), (rows, iv[:-1], -1.0), (rows, self.inu, -1.0),
               (rows, iu[:-1], -0.5 * hh), (rows, iu[1:], -0.5 * hh)]
        for sl, sh in ((slice(0, m), 0), (slice(1, n), 1)):
            ent += [(r3, iv[sl][:, None, :], w * c["dv"][sl]),
                    (r3, iu[sl][:, None, :], w * c["lu"][sl]),
                    (rows, iz[sl][:, None], -0.5 * hh * c["dz"][sl]),
                    (rows, ir[sl][:, 2:3], -0.5 * hh * c["dh"][sl])]
        b = hh * c["g"] + 0.5 * hh * (c["dc"][:-1] + c["dc"][1:])
        eq.add(3 * m, ent, b.ravel())
        hz = 0.5 * c["alpha"] * h
        eq.add(m, [(np.arange(m), iz[1:], 1.0), (np.arange(m), iz[:-1], -1.0),
                   (np.arange(m), i_s[:-1], hz), (np.arange(m), i_s[1:], hz)], 0.0)

    def _inequalities(self, ineq: _Rows, c) -> None:
        """Mass bounds, the upper thrust bound, pointing, |nu|, tilt, approach, Q."""
        spec, n = self.spec, self.n
        k = np.arange(n)
        iz, iu, i_s, ir, iv = self.iz, self.iu, self.i_s, self.ir, self.iv
        ineq.add(n, [(k, iz, -1.0)], -c["zmin"])
        ineq.add(n, [(k, iz, 1.0)], c["zmax"])
        ineq.add(n, [(k, i_s, 1.0), (k, iz, c["mu2"])], c["mu2"] * (1.0 + c["zref"]))
        ineq.add(n, [(k[:, None], iu, -c["axis"]), (k, i_s, c["cos_k"])], 0.0)
        m3 = 3 * (n - 1)
        j = np.arange(m3)
        ineq.add(m3, [(j, self.inu.ravel(), 1.0), (j, self.it.ravel(), -1.0)], 0.0)
        ineq.add(m3, [(j, self.inu.ravel(), -1.0), (j, self.it.ravel(), -1.0)], 0.0)
        kt = np.arange(n - spec.terminal_tilt_nodes, n)
        jt = np.arange(len(kt))
        ineq.add(len(kt), [(jt, iu[kt, 2], -1.0), (jt, i_s[kt], math.cos(spec.tilt_max_rad))],
                 0.0)
        if math.isfinite(spec.approach_time_s):
            c_app = (self.L / self.V) / spec.approach_time_s
            ineq.add(n, [(k, iv[:, 2], -1.0), (k, ir[:, 2], -c_app)],
                     spec.approach_speed_mps / self.V)
        if math.isfinite(spec.q_max_pa):
            ineq.add(n, [(k[:, None], iv, c["q_v"]), (k, ir[:, 2], c["q_h"])], c["q_rhs"])
        if not math.tan(spec.glide_slope_rad) > 0.0:
            ineq.add(n, [(k, ir[:, 2], -1.0)], 0.0)
        m = n - 1
        j = np.arange(m)
        ib = self.ib
        ineq.add(2 * m, [(np.arange(2 * m), ib.ravel(), -1.0)], 0.0)
        if c["rate_dir"] is not None:
            # turn rate: d_k . u_{k+1} + b0_k >= cos(w h_k) sigma_{k+1}, d_{k+1} . u_k + b1_k
            # >= cos(w h_k) sigma_k (d: the reference's unit directions, exact once u is
            # along d; b >= 0 penalised buffers keep a subproblem about a poor reference
            # feasible and vanish at convergence)
            d, cr = c["rate_dir"], c["cos_rate"]
            ineq.add(m, [(j[:, None], iu[1:], -d[:-1]), (j, i_s[1:], cr), (j, ib[0], -1.0)],
                     0.0)
            ineq.add(m, [(j[:, None], iu[:-1], -d[1:]), (j, i_s[:-1], cr), (j, ib[1], -1.0)],
                     0.0)
        if c["dsig"] is not None:
            # thrust rate: |m_{k+1} sigma_{k+1} - m_k sigma_k| <= Tdot_max h_k, the masses
            # the reference's (exact at convergence), rows divided by m_0
            mr = c["m_rel"]
            ineq.add(m, [(j, i_s[1:], mr[1:]), (j, i_s[:-1], -mr[:-1])], c["dsig"])
            ineq.add(m, [(j, i_s[1:], -mr[1:]), (j, i_s[:-1], mr[:-1])], c["dsig"])
        if self.ic is not None:
            ineq.add(2 * n, [(np.arange(2 * n), self.ic.ravel(), -1.0)], 0.0)
        st = c["start"]
        if st is not None:
            # the first node starts at the command in force (or along the body axis)
            ineq.add(1, [(np.zeros(3, int), iu[0], -st["direction"]),
                         (0, i_s[0], st["cos"])], 0.0)
            if st["sigma"] is not None:
                lo, hi = st["sigma"]
                ineq.add(1, [(0, i_s[0], 1.0)], hi)
                ineq.add(1, [(0, i_s[0], -1.0)], -lo)

    def _cones(self, soc: _Rows, c) -> list:
        """Second-order cones: ``|u| <= sigma``, the glide slope, the lower thrust bound."""
        n = self.n
        k = np.arange(n)[:, None]
        soc.add(4 * n, [(4 * k, self.i_s[:, None], -1.0),
                        (4 * k + np.arange(1, 4), self.iu, -1.0)], 0.0)
        dims = [4] * n
        tan_gs = math.tan(self.spec.glide_slope_rad)
        if tan_gs > 0.0:
            soc.add(3 * n, [(3 * k, self.ir[:, 2:3], -1.0),
                            (3 * k + np.arange(1, 3), self.ir[:, :2], -tan_gs)], 0.0)
            dims += [3] * n
        # mu1 (1 - dz + dz^2 / 2) <= sigma, dz = z - zref: dz^2 <= 2 w with w = sigma / mu1
        # - 1 + dz, i.e. |(dz, w/2 - 1)| <= w/2 + 1 (all rows scaled by mu1)
        mu1, zref = c["mu1"][:, None], c["zref"][:, None]
        b = mu1 * np.hstack([0.5 * (1.0 - zref), -zref, -0.5 * (3.0 + zref)])
        soc.add(3 * n, [(3 * k + np.array([0, 2]), self.i_s[:, None], -0.5),
                        (3 * k + np.arange(3), self.iz[:, None],
                         np.array([-0.5, -1.0, -0.5]) * mu1)], b.ravel())
        dims += [3] * n
        cor = c["corridor"]
        if cor is not None:
            # terminal corridor, |r_xy| <= b_k + a_k z + s_k (slope and intercept of the
            # reference's height: module docstring), and |v_xy| <= v_c + s'_k below h_c
            kc, a, b = cor["nodes"], cor["slope"], cor["radius"]
            m = len(kc)
            k3 = 3 * np.arange(m)[:, None]
            soc.add(3 * m, [(k3, self.ir[kc, 2:3], -a[:, None]),
                            (k3, self.ic[0, kc][:, None], -1.0),
                            (k3 + np.arange(1, 3), self.ir[kc, :2], -1.0)],
                    np.column_stack([b, np.zeros((m, 2))]).ravel())
            dims += [3] * m
            kv = cor["speed_nodes"]
            if len(kv):
                mv = len(kv)
                kv3 = 3 * np.arange(mv)[:, None]
                soc.add(3 * mv, [(kv3, self.ic[1, kv][:, None], -1.0),
                                 (kv3 + np.arange(1, 3), self.iv[kv, :2], -1.0)],
                        np.column_stack([np.full(mv, self.spec.corridor_speed_mps / self.V),
                                         np.zeros((mv, 2))]).ravel())
                dims += [3] * mv
        return dims

    def _objective(self, c, scratch: bool = False):
        """``P`` (upper triangle) and ``q``: fuel, |nu|, the buffers, the trust region and
        the smoothing of the thrust acceleration."""
        n, w_tr = self.n, self.w_tr
        pd = np.zeros(self.n_var)
        q = np.zeros(self.n_var)
        wu2 = c["wu"] ** 2
        for idx, ref, wt in ((self.ir, c["rbar"], 1.0), (self.iv, c["vbar"], 1.0),
                             (self.iz, c["zref"], 1.0), (self.iu, c["ubar"], wu2)):
            pd[idx] = 2.0 * w_tr * wt
            q[idx] = -2.0 * w_tr * wt * ref
        q[self.iz[n - 1]] -= self.w_fuel
        q[self.it] = self.w_vc
        q[self.ib] = self.w_vc
        if self.ic is not None:
            q[self.ic] = self.w_vc
        w = diag = None
        if self.w_smooth > 0.0:
            # w_smooth sum_k |u_{k+1} - u_k|^2 / h_k (~ the integral of |du/dt|^2, scaled
            # units): resolves the thrust direction where the fuel cost does not (at the
            # engine floor the direction is nearly free and a plan without it zigzags
            # within the cone from node to node), and rounds the bang-bang arcs
            w = np.repeat(2.0 * self.w_smooth / c["h"], 3)
            a, b = self.iu[:-1].ravel(), self.iu[1:].ravel()
            diag = np.zeros(self.n_var)
            np.add.at(diag, a, w)
            np.add.at(diag, b, w)
        return self._hessian(pd, diag, w, scratch), q

    def _hessian(self, pd, diag, w, scratch: bool = False) -> sparse.csc_matrix:
        """Upper triangle of ``P``: ``diag(pd)`` plus, with the smoothing, ``diag(diag)``
        and ``-w`` at ``(u_k, u_{k+1})``.

        The values scipy's sum of the three sparse terms gives (``pd + diag`` on the
        diagonal, its zeros dropped; ``-w`` off it), written into the CSC index layout of
        the first such sum (checked against it then, :attr:`_p_layouts`).
        """
        dsum = pd if diag is None else pd + diag
        key = (diag is None, np.flatnonzero(dsum).tobytes())
        lay = self._p_layouts.get(key)
        if lay is not None and lay[0] is not None:
            is_diag, cols, off_k = lay[:3]
            data = np.empty(len(cols))
            data[is_diag] = dsum[cols[is_diag]]
            if w is not None:
                data[~is_diag] = -w[off_k]
            if scratch and lay[5]:
                lay[5][0].data[:] = data
                return lay[5][0]
            out = sparse.csc_matrix((data, lay[3].copy(), lay[4].copy()),
                                    shape=(self.n_var, self.n_var))
            if scratch:
                lay[5].append(_CscLists.keep_indices(out))
            return out
        P = sparse.diags(pd, format="csc")
        if diag is not None:
            a, b = self.iu[:-1].ravel(), self.iu[1:].ravel()
            P = P + sparse.diags(diag, format="csc") \
                + sparse.csc_matrix((-w, (a, b)), shape=P.shape)
        P = sparse.triu(P, format="csc")
        if lay is None:
            cols = np.repeat(np.arange(self.n_var), np.diff(P.indptr))
            is_diag = P.indices == cols
            k_of = np.full(self.n_var, -1)
            k_of[self.iu[1:].ravel()] = np.arange(3 * (self.n - 1))
            lay = (is_diag, cols, k_of[cols[~is_diag]], P.indices.copy(), P.indptr.copy(),
                   [])
            self._p_layouts[key] = lay
            fast = self._hessian(pd, diag, w)
            if not (np.array_equal(fast.indptr, P.indptr)
                    and np.array_equal(fast.indices, P.indices)
                    and np.array_equal(fast.data.view(np.int64), P.data.view(np.int64))):
                self._p_layouts[key] = (None,)
        return P

    def _corridor(self, z_ref_m) -> dict:
        """Nodes of the terminal corridor: those after the first (the current state, free)
        whose reference height ``z_ref_m`` is below ``corridor_height_m``; their bound on
        ``|r_xy|`` is ``r_c + z tan(theta)`` (scaled) and, with a finite
        ``corridor_speed_mps``, on ``|v_xy|`` that speed.

        The node set changes with the reference (a node crossing ``h_c`` between SCvx
        iterations gains or loses its bound).  Measured against a bound continuous in
        ``z`` (continued above ``h_c`` along the glide slope, ``f(h_c) + (z - h_c) /
        tan(gamma)``, every node) on the closed-loop flights (200 m, 1 m, 10 deg; no wind
        and severe seeds 1-20, one gain schedule): DRL 18 against 17 of 21 land, RTLS 9
        against 8 of 21 (``docs/convex-guidance.md``, "Terminal corridor").
        """
        spec = self.spec
        nodes = 1 + np.flatnonzero(np.asarray(z_ref_m, dtype=float)[1:]
                                   < spec.corridor_height_m)
        m = len(nodes)
        return {"nodes": nodes,
                "slope": np.full(m, math.tan(spec.corridor_half_angle_rad)),
                "radius": np.full(m, spec.corridor_radius_m / self.L),
                "speed_nodes": nodes if math.isfinite(spec.corridor_speed_mps)
                else np.zeros(0, dtype=np.int64)}

    # ---- one solve --------------------------------------------------------------------
    def coefficients(self, *, r0_m, v0_mps, m0_kg, t_flight_s, g_mps2, ref, lin,
                     start=None) -> dict:
        """Scaled data of the subproblem (node times, bounds, linearisation), SI inputs.

        ``start`` (optional): ``{"direction": unit vector, "angle_rad": float,
        "thrust_n": (lo, hi) or None}``, the first node's thrust within ``angle_rad`` of
        ``direction`` (the pointing cone is then not imposed at that node: the command in
        force obeys the follower's cone about the air velocity) and its magnitude in
        ``thrust_n``.
        """
        spec, L, V, A = self.spec, self.L, self.V, self.A
        t = float(t_flight_s) * self.grid
        h_s = np.diff(t)
        rate_dir = cos_rate = dsig = None
        u_ref = ref.get("u")
        if u_ref is not None and math.isfinite(spec.turn_rate_max_radps):
            nrm = np.linalg.norm(u_ref, axis=1)
            if np.all(nrm > 0.0):
                rate_dir = u_ref / nrm[:, None]
                cos_rate = np.cos(np.minimum(spec.turn_rate_max_radps * h_s, 0.5 * math.pi))
        if math.isfinite(spec.thrust_rate_max_nps):
            dsig = spec.thrust_rate_max_nps * h_s / m0_kg / A
        cos_k = np.array(lin["cos_k"], dtype=float)
        st = None
        if start is not None:
            d0 = np.asarray(start["direction"], dtype=float)
            thr = start.get("thrust_n")
            st = {"direction": d0 / np.linalg.norm(d0),
                  "cos": math.cos(float(start["angle_rad"])),
                  "sigma": None if thr is None else
                  (float(thr[0]) / m0_kg / A, float(thr[1]) / m0_kg / A)}
            cos_k[0] = -1.0
        al = spec.alpha_spm
        t_hi = spec.thrust_plan_fraction * spec.thrust_max_n
        # the log-mass variable is centred on the initial one, y = z - ln m0 (conditioning)
        zc = math.log(m0_kg)
        zref = np.log(ref["m"])
        wu = float(lin.get("trust_u", 0.0))
        n = self.n
        corridor = None
        if self.ic is not None:
            corridor = self._corridor(np.asarray(ref["r"], dtype=float)[:, 2])
        return {
            "corridor": corridor,
            "t": t, "h": np.diff(t) / (L / V), "alpha": al * A * (L / V), "z_centre": zc,
            "x0": {"r0": np.asarray(r0_m, float) / L, "v0": np.asarray(v0_mps, float) / V,
                   "z0": 0.0},
            "g": np.asarray(g_mps2, float) / A, "zref": zref - zc,
            "zmin": np.log(np.maximum(m0_kg - al * t_hi * t, spec.dry_mass_kg)) - zc,
            "zmax": np.log(np.maximum(m0_kg - al * spec.thrust_min_n * t,
                                      spec.dry_mass_kg)) - zc,
            "mu1": spec.thrust_min_n * np.exp(-zref) / A,
            "mu2": t_hi * np.exp(-zref) / A,
            "dc": (lin["d_const"] + lin["d_z"] * zc) / A, "dz": lin["d_z"] / A,
            "dh": lin["d_h"] * L / A,
            "dv": lin["d_v"] * V / A,
            "lu": lin["l_u"] if "l_u" in lin else np.zeros((n, 3, 3)),
            "axis": lin["axis"], "cos_k": cos_k,
            "rate_dir": rate_dir, "cos_rate": cos_rate, "dsig": dsig, "start": st,
            "m_rel": np.asarray(ref["m"], dtype=float) / m0_kg,
            "rbar": ref["r"] / L, "vbar": ref["v"] / V,
            "q_v": lin["q_v"] * V, "q_h": lin["q_h"] * L, "q_rhs": lin["q_rhs"],
            "wu": wu, "ubar": ref["u"] / A if wu > 0.0 else np.zeros((n, 3)),
        }

    def assemble(self, c: dict, scratch: bool = False) -> tuple:
        """``(P, q, A, b, cones)`` of Clarabel for the coefficients ``c``.

        The index layout of ``A`` is built once per set of optional blocks (turn and
        thrust rates, the first node's start, the corridor's nodes) and reused
        (:class:`_Layout`).
        ``scratch``: ``P`` and ``A`` are the layouts' own matrices, overwritten by the next
        assembly (:meth:`solve`: Clarabel copies them).
        """
        st = c["start"]
        cor = c["corridor"]
        key = (c["rate_dir"] is not None, c["dsig"] is not None, st is not None,
               st is not None and st["sigma"] is not None,
               None if cor is None else (cor["nodes"].tobytes(), cor["speed_nodes"].tobytes()))
        lay = self._layouts.get(key)
        known = lay.shapes if lay is not None and lay.exact else (None, None, None)
        eq, ineq, soc = (_Rows(sh) for sh in known)
        self._equalities(eq, c["x0"], c["h"], c)
        self._inequalities(ineq, c)
        dims = self._cones(soc, c)
        vals, b = [], []
        for blk in (eq, ineq, soc):
            vals += blk.vals
            b += blk.b
        offset = eq.count + ineq.count + soc.count
        vals = np.concatenate(vals)
        if lay is not None and lay.exact:
            A = lay.matrix(vals, scratch)
        else:
            rows, cols, off = [], [], 0
            for blk in (eq, ineq, soc):
                rows += [r + off for r in blk.rows]
                cols += blk.cols
                off += blk.count
            rows, cols = np.concatenate(rows), np.concatenate(cols)
            A = sparse.csc_matrix((vals, (rows, cols)), shape=(offset, self.n_var))
            if lay is None:
                lay = _Layout((eq.shapes, ineq.shapes, soc.shapes), rows, cols, A.shape)
                fast = lay.matrix(vals)
                lay.exact = bool(np.array_equal(fast.indptr, A.indptr)
                                 and np.array_equal(fast.indices, A.indices)
                                 and np.array_equal(fast.data.view(np.int64),
                                                    A.data.view(np.int64)))
                self._layouts[key] = lay
        cones = [clarabel.ZeroConeT(eq.count), clarabel.NonnegativeConeT(ineq.count)]
        cones += [clarabel.SecondOrderConeT(d) for d in dims]
        P, q = self._objective(c, scratch)
        return P, q, A, np.concatenate(b), cones

    def solve(self, *, r0_m, v0_mps, m0_kg, t_flight_s, g_mps2, ref, lin, start=None) -> dict:
        """Solve the subproblem about a reference trajectory.

        Parameters
        ----------
        r0_m, v0_mps : array_like, shape (3,)
            Initial position and velocity in the pad frame.
        m0_kg : float
            Initial mass.
        t_flight_s : float
            Time of flight.
        g_mps2 : array_like, shape (3,)
            Gravity in the pad frame (uniform).
        ref : dict
            Reference trajectory ``{"r", "v", "m"}`` and ``"u"`` (SI, shape (n, 3)).
        lin : dict
            Drag and lift linearisation and pointing data (SI), from
            :func:`rlvstab.guidance.convex.scvx.linearise`.
        start : dict, optional
            Where the first node's thrust starts (:meth:`coefficients`).

        Returns
        -------
        dict
            ``status`` (:data:`OPTIMAL`, :data:`OPTIMAL_INACCURATE` or the solver's
            status) and, when solved, the SI arrays ``t, r, v, m, u, sigma, nu``, the
            solver time and its interior-point iterations.
        """
        c = self.coefficients(r0_m=r0_m, v0_mps=v0_mps, m0_kg=m0_kg,
                              t_flight_s=t_flight_s, g_mps2=g_mps2, ref=ref, lin=lin,
                              start=start)
        P, q, A, b, cones = self.assemble(c, scratch=True)
        try:
            sol = clarabel.DefaultSolver(_CscLists(P), q.tolist(), _CscLists(A), b.tolist(),
                                         cones, self.settings).solve()
        except Exception as exc:  # noqa: BLE001 - a failed solve is a status, not a crash
            return {"status": f"solver error: {exc}"}
        name = str(sol.status).rsplit(".", 1)[-1]
        status = {"Solved": OPTIMAL, "AlmostSolved": OPTIMAL_INACCURATE}.get(name, name)
        out = {"status": status, "solve_time_s": float(sol.solve_time),
               "solver_iterations": int(sol.iterations)}
        if status not in (OPTIMAL, OPTIMAL_INACCURATE):
            return out
        x = np.asarray(sol.x)
        L, V, A_ = self.L, self.V, self.A
        z = x[self.iz] + c["z_centre"]
        out.update(t=c["t"], r=x[self.ir] * L, v=x[self.iv] * V, m=np.exp(z),
                   u=x[self.iu] * A_, sigma=x[self.i_s] * A_, nu=x[self.inu] * V, z=z,
                   buffer=x[self.ib] * A_)
        if self.ic is not None:
            out.update(corridor_nodes=c["corridor"]["nodes"],
                       corridor_slack=np.stack([x[self.ic[0]] * L, x[self.ic[1]] * V]))
        return out
