"""Pointing cone of retro-propulsive flight: the thrust within a half-angle of ``-v_air``.

A booster recovering base first can only push against the air flow; the guidance keeps
its thrust command inside the cone of half-angle ``kappa`` about ``-v_air``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["project_into_cone", "angle_off_axis"]


def angle_off_axis(a, axis) -> float:
    """Angle between a vector and an axis, rad (0 for a zero vector)."""
    a = np.asarray(a, dtype=float)
    axis = np.asarray(axis, dtype=float)
    na, nx = float(np.linalg.norm(a)), float(np.linalg.norm(axis))
    if na == 0.0 or nx == 0.0:
        return 0.0
    return math.acos(max(-1.0, min(1.0, float(a @ axis) / (na * nx))))


def project_into_cone(a, axis, half_angle_rad: float):
    """Closest vector to ``a`` inside the cone of ``half_angle_rad`` about ``axis``.

    Euclidean projection onto the (convex, for a half-angle below 90 deg) cone: ``a``
    itself when inside; its component along the nearest edge direction when the angle
    beyond the edge is below 90 deg; the apex (zero) otherwise.

    Parameters
    ----------
    a : array_like, shape (3,)
        Vector to project (e.g. a commanded thrust acceleration).
    axis : array_like, shape (3,)
        Cone axis (need not be unit; e.g. ``-v_air``).
    half_angle_rad : float
        Half-angle, in (0, pi/2).

    Returns
    -------
    numpy.ndarray
        The projected vector.
    """
    a = np.asarray(a, dtype=float)
    e = np.asarray(axis, dtype=float)
    ne = float(np.linalg.norm(e))
    na = float(np.linalg.norm(a))
    if ne == 0.0 or na == 0.0:
        return a.copy()
    e = e / ne
    along = float(a @ e)
    perp = a - along * e
    n_perp = float(np.linalg.norm(perp))
    if n_perp <= along * math.tan(half_angle_rad):
        return a.copy()
    if n_perp == 0.0:  # exactly opposite the axis
        return np.zeros(3)
    edge = math.cos(half_angle_rad) * e + math.sin(half_angle_rad) * perp / n_perp
    length = float(a @ edge)
    return length * edge if length > 0.0 else np.zeros(3)
