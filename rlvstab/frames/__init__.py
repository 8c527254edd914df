"""Reference frames and rotations (paper Sec. II.A, Eqs. 1-4, 6, 9).

Conventions (see ``notes/CONTRACT.md``):

* ``C_b_i`` maps ECI coordinates to body coordinates, ``v_b = C_b_i @ v_i`` (the paper's
  :math:`C_{q_B^I}`); in general ``C_x_y`` maps frame-``y`` coordinates to frame ``x``.
* Quaternions are scalar-last ``[q1, q2, q3, q4]`` (``q4`` scalar), Eq. (9); the DCM of a
  quaternion is Shuster's attitude matrix, for which Eq. (9) is exactly the kinematics
  ``dC_b_i/dt = -[w_b x] C_b_i``.
* ECI is aligned with ECEF at ``t = 0`` (``C_e_i(0) = I``), Eq. (1).
* Pad frame L (or R): origin at the pad, ``k`` up along the ellipsoid normal, ``i``
  horizontal at azimuth ``chi`` from North, ``j = k x i`` (``chi = 0``: North, West, Up).
* Body attitude relative to the pad: ``C_b_l = R1(phi) @ R2(-theta) @ R3(psi)``.

Passive (coordinate) elementary rotations are used throughout, e.g.
``R3(a) = [[c, s, 0], [-s, c, 0], [0, 0, 1]]``.

Functions come in two flavours: numpy versions (broadcasting over leading axes where it
is natural) for analysis, and ``*_scalar`` versions taking and returning plain Python
floats (``math`` only) for the simulation hot path.

The package is split by frame family: :mod:`~rlvstab.frames.rotations` (elementary
rotations, quaternions, Eq. 9), :mod:`~rlvstab.frames.earth` (WGS-84, geodetic, ECI/ECEF,
Eq. 1), :mod:`~rlvstab.frames.pad` (pad frames L/R and Euler angles, Eqs. 2-3) and
:mod:`~rlvstab.frames.wind` (velocity frame, Eq. 4, and the wind in ECEF, Eq. 6).  Every
public name is re-exported here (``from rlvstab.frames import C_l_e``).  The aerodynamic
angles (Eqs. 12, 14) live in :mod:`rlvstab.vehicle.angles`.
"""

from rlvstab.frames.earth import (
    OMEGA_EARTH_RADPS,
    WGS84_A_M,
    WGS84_B_M,
    WGS84_E2,
    WGS84_EP2,
    WGS84_F,
    C_e_i,
    ecef_to_eci,
    ecef_to_eci_scalar,
    ecef_to_eci_state,
    ecef_to_geodetic,
    ecef_to_geodetic_scalar,
    eci_to_ecef,
    eci_to_ecef_scalar,
    eci_to_ecef_state,
    geodetic_altitude_scalar,
    geodetic_to_ecef,
    geodetic_to_ecef_scalar,
)
from rlvstab.frames.pad import (
    C_b_l,
    C_l_e,
    C_ned_e,
    euler_from_C_b_l,
    pad_euler_from_quat,
    pad_state,
    pad_state_from_ecef,
    quat_b_i_from_pad_euler,
)
from rlvstab.frames.rotations import (
    dcm_to_quat,
    quat_conjugate,
    quat_derivative,
    quat_derivative_scalar,
    quat_multiply,
    quat_normalise,
    quat_rotate_b_to_i_scalar,
    quat_rotate_i_to_b_scalar,
    quat_to_dcm,
    quat_to_dcm_scalar,
    rot1,
    rot2,
    rot3,
    skew,
)
from rlvstab.frames.wind import (
    C_v_b,
    wind_basis_ecef,
    wind_ecef,
    wind_ecef_scalar,
)

__all__ = [
    "WGS84_A_M", "WGS84_F", "WGS84_B_M", "WGS84_E2", "WGS84_EP2", "OMEGA_EARTH_RADPS",
    "geodetic_to_ecef", "geodetic_to_ecef_scalar", "ecef_to_geodetic",
    "ecef_to_geodetic_scalar", "geodetic_altitude_scalar", "C_e_i", "eci_to_ecef",
    "ecef_to_eci", "eci_to_ecef_state", "ecef_to_eci_state", "eci_to_ecef_scalar",
    "ecef_to_eci_scalar", "C_l_e", "C_ned_e", "pad_state", "pad_state_from_ecef", "C_b_l",
    "euler_from_C_b_l", "quat_b_i_from_pad_euler", "pad_euler_from_quat", "rot1", "rot2",
    "rot3", "skew", "quat_to_dcm", "quat_to_dcm_scalar", "dcm_to_quat", "quat_multiply",
    "quat_conjugate", "quat_normalise", "quat_derivative", "quat_derivative_scalar",
    "quat_rotate_i_to_b_scalar", "quat_rotate_b_to_i_scalar", "C_v_b", "wind_basis_ecef",
    "wind_ecef", "wind_ecef_scalar"
]
