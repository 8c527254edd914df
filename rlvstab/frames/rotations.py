"""Elementary rotations and quaternions, Eq. (9) (paper Sec. II.A).

* Passive (coordinate) elementary rotations, e.g.
  ``R3(a) = [[c, s, 0], [-s, c, 0], [0, 0, 1]]``.
* Quaternions are scalar-last ``[q1, q2, q3, q4]`` (``q4`` scalar), Eq. (9); the DCM of a
  quaternion is Shuster's attitude matrix, for which Eq. (9) is exactly the kinematics
  ``dC_b_i/dt = -[w_b x] C_b_i``; ``C_b_i`` maps ECI coordinates to body coordinates,
  ``v_b = C_b_i @ v_i``.

numpy versions for analysis, ``*_scalar`` versions on plain floats for the hot path.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "rot1", "rot2", "rot3", "skew", "quat_to_dcm", "quat_to_dcm_scalar", "dcm_to_quat",
    "quat_multiply", "quat_conjugate", "quat_normalise", "quat_derivative",
    "quat_derivative_scalar", "quat_rotate_i_to_b_scalar", "quat_rotate_b_to_i_scalar",
    "mat_vec_scalar", "mat_t_vec_scalar"
]


# ------------------------------------------------------------------ plain-float products
def mat_vec_scalar(m, v) -> tuple:
    """``M v`` for a 3x3 matrix given as three rows of floats (the hot path's frame
    changes)."""
    return (m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2])


def mat_t_vec_scalar(m, v) -> tuple:
    """``M^T v`` for a 3x3 matrix given as three rows of floats."""
    return (m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
            m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
            m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2])


# ------------------------------------------------------------------ elementary rotations
def rot1(a: float) -> np.ndarray:
    """Passive rotation about axis 1 by angle ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def rot2(a: float) -> np.ndarray:
    """Passive rotation about axis 2 by angle ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def rot3(a: float) -> np.ndarray:
    """Passive rotation about axis 3 by angle ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def skew(v) -> np.ndarray:
    """Cross-product matrix ``[v x]`` such that ``skew(v) @ u == cross(v, u)``."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


# ---------------------------------------------------------------------- quaternions
def quat_to_dcm(q) -> np.ndarray:
    """DCM ``C_b_i`` of a scalar-last unit quaternion ``q_b_i`` (Shuster attitude matrix).

    ``C = (q4^2 - e.e) I + 2 e e^T - 2 q4 [e x]`` with ``e = q[:3]``; consistent with the
    kinematics of Eq. (9).  Broadcasts over leading axes (``(..., 4) -> (..., 3, 3)``).
    The input is not normalised.
    """
    q = np.asarray(q, dtype=float)
    q1, q2, q3, q4 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        np.stack([q1 * q1 - q2 * q2 - q3 * q3 + q4 * q4, 2 * (q1 * q2 + q3 * q4),
                  2 * (q1 * q3 - q2 * q4)], -1),
        np.stack([2 * (q1 * q2 - q3 * q4), -q1 * q1 + q2 * q2 - q3 * q3 + q4 * q4,
                  2 * (q2 * q3 + q1 * q4)], -1),
        np.stack([2 * (q1 * q3 + q2 * q4), 2 * (q2 * q3 - q1 * q4),
                  -q1 * q1 - q2 * q2 + q3 * q3 + q4 * q4], -1),
    ], -2)


def quat_to_dcm_scalar(q1: float, q2: float, q3: float, q4: float) -> tuple:
    """Plain-float :func:`quat_to_dcm`: the nine elements of ``C_b_i``, row by row.

    Returns
    -------
    tuple of float
        ``(c00, c01, c02, c10, c11, c12, c20, c21, c22)``.
    """
    return (q1 * q1 - q2 * q2 - q3 * q3 + q4 * q4, 2.0 * (q1 * q2 + q3 * q4),
            2.0 * (q1 * q3 - q2 * q4),
            2.0 * (q1 * q2 - q3 * q4), -q1 * q1 + q2 * q2 - q3 * q3 + q4 * q4,
            2.0 * (q2 * q3 + q1 * q4),
            2.0 * (q1 * q3 + q2 * q4), 2.0 * (q2 * q3 - q1 * q4),
            -q1 * q1 - q2 * q2 + q3 * q3 + q4 * q4)


def dcm_to_quat(C) -> np.ndarray:
    """Scalar-last quaternion of a DCM (Shepperd's method, robust for any rotation).

    Picks the largest of ``q4^2, q1^2, q2^2, q3^2`` (from the trace and diagonal) to
    divide by, so no branch loses precision.  Returns the representative with ``q4 >= 0``.
    Broadcasts over leading axes (``(..., 3, 3) -> (..., 4)``).
    """
    C = np.asarray(C, dtype=float)
    c00, c11, c22 = C[..., 0, 0], C[..., 1, 1], C[..., 2, 2]
    tr = c00 + c11 + c22
    d12, d20, d01 = C[..., 1, 2] - C[..., 2, 1], C[..., 2, 0] - C[..., 0, 2], \
        C[..., 0, 1] - C[..., 1, 0]
    s01, s02, s12 = C[..., 0, 1] + C[..., 1, 0], C[..., 0, 2] + C[..., 2, 0], \
        C[..., 1, 2] + C[..., 2, 1]
    cand = np.stack([1 + 2 * c00 - tr, 1 + 2 * c11 - tr, 1 + 2 * c22 - tr, 1 + tr], -1)
    k = np.argmax(cand, axis=-1)
    big = 0.5 * np.sqrt(np.maximum(np.take_along_axis(cand, k[..., None], -1)[..., 0], 0.0))
    f = 0.25 / big
    q_k0 = np.stack([big, s01 * f, s02 * f, d12 * f], -1)
    q_k1 = np.stack([s01 * f, big, s12 * f, d20 * f], -1)
    q_k2 = np.stack([s02 * f, s12 * f, big, d01 * f], -1)
    q_k3 = np.stack([d12 * f, d20 * f, d01 * f, big], -1)
    kk = k[..., None]
    q = np.where(kk == 0, q_k0, np.where(kk == 1, q_k1, np.where(kk == 2, q_k2, q_k3)))
    q = np.where(q[..., 3:4] < 0.0, -q, q)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_multiply(q, p) -> np.ndarray:
    """Quaternion product ``q (x) p`` such that ``quat_to_dcm(q (x) p) = C(q) @ C(p)``.

    So for ``q = q_c_b`` and ``p = q_b_a`` the product is ``q_c_a`` (successive frame
    rotations compose like the DCMs).  ``q (x) p = [q4 p_v + p4 q_v - q_v x p_v,
    q4 p4 - q_v . p_v]``.  Broadcasts over leading axes.
    """
    q = np.asarray(q, dtype=float)
    p = np.asarray(p, dtype=float)
    qv, q4 = q[..., :3], q[..., 3:4]
    pv, p4 = p[..., :3], p[..., 3:4]
    vec = q4 * pv + p4 * qv - np.cross(qv, pv)
    sc = q4 * p4 - np.sum(qv * pv, axis=-1, keepdims=True)
    return np.concatenate([vec, sc], axis=-1)


def quat_conjugate(q) -> np.ndarray:
    """Conjugate (inverse of a unit quaternion): ``C(q*) = C(q)^T``."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([-q[..., :3], q[..., 3:]], axis=-1)


def quat_normalise(q) -> np.ndarray:
    """Unit quaternion in the direction of ``q`` (broadcasts over leading axes)."""
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_derivative(q, w_b) -> np.ndarray:
    """Quaternion kinematics, Eq. (9): ``dq/dt = 1/2 Xi(q) w_b``.

    ``Xi(q) = [[q4, -q3, q2], [q3, q4, -q1], [-q2, q1, q4], [-q1, -q2, -q3]]``.

    Parameters
    ----------
    q : array_like, shape (4,)
        ``q_b_i``, scalar last.
    w_b : array_like, shape (3,)
        Body angular velocity relative to ECI, in body axes, rad/s.

    Returns
    -------
    numpy.ndarray
        ``dq/dt``, shape (4,).
    """
    q1, q2, q3, q4 = (float(v) for v in q)
    return np.array(quat_derivative_scalar(q1, q2, q3, q4, float(w_b[0]), float(w_b[1]),
                                           float(w_b[2])))


def quat_derivative_scalar(q1: float, q2: float, q3: float, q4: float,
                           wx: float, wy: float, wz: float
                           ) -> tuple[float, float, float, float]:
    """Scalar version of :func:`quat_derivative` (Eq. 9), returns ``(dq1, .., dq4)``."""
    return (0.5 * (q4 * wx - q3 * wy + q2 * wz),
            0.5 * (q3 * wx + q4 * wy - q1 * wz),
            0.5 * (-q2 * wx + q1 * wy + q4 * wz),
            0.5 * (-q1 * wx - q2 * wy - q3 * wz))


def quat_rotate_i_to_b_scalar(q1: float, q2: float, q3: float, q4: float,
                              x: float, y: float, z: float) -> tuple[float, float, float]:
    """``C_b_i(q) @ [x, y, z]`` with floats (unit ``q`` assumed)."""
    return ((q1 * q1 - q2 * q2 - q3 * q3 + q4 * q4) * x + 2 * (q1 * q2 + q3 * q4) * y
            + 2 * (q1 * q3 - q2 * q4) * z,
            2 * (q1 * q2 - q3 * q4) * x + (-q1 * q1 + q2 * q2 - q3 * q3 + q4 * q4) * y
            + 2 * (q2 * q3 + q1 * q4) * z,
            2 * (q1 * q3 + q2 * q4) * x + 2 * (q2 * q3 - q1 * q4) * y
            + (-q1 * q1 - q2 * q2 + q3 * q3 + q4 * q4) * z)


def quat_rotate_b_to_i_scalar(q1: float, q2: float, q3: float, q4: float,
                              x: float, y: float, z: float) -> tuple[float, float, float]:
    """``C_b_i(q)^T @ [x, y, z]`` with floats (unit ``q`` assumed)."""
    return quat_rotate_i_to_b_scalar(-q1, -q2, -q3, q4, x, y, z)
