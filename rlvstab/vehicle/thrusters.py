"""Cold-gas thrusters: force, moment and effectiveness, Eqs. (34)-(36).

A pitch pair and a yaw pair at x_thr on opposite sides of the body, each firing radially
outwards.  The command's sign picks the side: a positive pitch command (force +k_b) fires
the thruster on the -z side, a negative one the thruster on the +z side (yaw: positive
command, force -j_b, fires the +y thruster).  The thruster's radial offset is parallel to
its force, so it adds no moment: (x_thr,side - x_cg) x F = (x_thr - x_cg) e_x x F exactly
(:func:`thruster_positions_b`).  Plain floats in and out.
"""

from __future__ import annotations

from rlvstab.vehicle.axis import Vec3

__all__ = ["thruster_force_body", "thruster_positions_b", "thruster_moment_body", "mu_t"]


def thruster_force_body(command_y: float, command_z: float, thrust_n: float) -> Vec3:
    """Cold-gas thruster force in the body frame, Eq. (34): T_thr (b_y k_b - b_z j_b).

    Parameters
    ----------
    command_y, command_z : float
        Normalised pitch and yaw commands beta_thr,y and beta_thr,z (not clipped here).
    thrust_n : float
        Maximum thruster force T_thr bar, N.

    Returns
    -------
    tuple of 3 floats
        (0, -T b_z, T b_y), N.
    """
    return (0.0, -thrust_n * command_z, thrust_n * command_y)


def thruster_positions_b(command_y: float, command_z: float, x_thr_m: float,
                         body_radius_m: float) -> tuple[Vec3, Vec3]:
    """Positions of the firing pitch and yaw thrusters (Eq. 35), chosen by the command signs.

    A thruster fires radially outwards, so the one that pushes the body along +k_b
    (positive pitch command) is on the -z side, and the one pushing along -j_b (positive
    yaw command) is on the +y side; negative commands fire the opposite thrusters.

    Parameters
    ----------
    command_y, command_z : float
        Normalised pitch and yaw commands.
    x_thr_m : float
        Thruster station, m.
    body_radius_m : float
        Radial position of the thrusters, m.

    Returns
    -------
    (x_thr_y, x_thr_z) : tuple of two 3-tuples
        Body-frame positions (from the base, on the axis origin) of the pitch and yaw
        thrusters that fire; a zero command returns the axis point.
    """
    sy = (command_y > 0.0) - (command_y < 0.0)
    sz = (command_z > 0.0) - (command_z < 0.0)
    return (x_thr_m, 0.0, -sy * body_radius_m), (x_thr_m, sz * body_radius_m, 0.0)


def thruster_moment_body(command_y: float, command_z: float, thrust_n: float, x_thr_m: float,
                         x_cg_m: float) -> Vec3:
    """Cold-gas thruster moment about the CG, Eq. (35).

    T_thr ([x_thr,y - x_CG] x b_y k_b - [x_thr,z - x_CG] x b_z j_b).  Each firing thruster's
    radial offset is parallel to its own force (:func:`thruster_positions_b`), so the
    moment equals the axis form (0, -d T b_y, -d T b_z) with d = x_thr - x_CG.

    Parameters
    ----------
    command_y, command_z : float
        Normalised pitch and yaw commands (not clipped here).
    thrust_n : float
        Maximum thruster force, N.
    x_thr_m, x_cg_m : float
        Thruster and CG stations, m.

    Returns
    -------
    tuple of 3 floats
        Moment, N m.
    """
    d = x_thr_m - x_cg_m
    return (0.0, -d * thrust_n * command_y, -d * thrust_n * command_z)


def mu_t(x_thr_m: float, x_cg_m: float, thrust_n: float, j_lateral_kgm2: float) -> float:
    """Thruster effectiveness, Eq. (36): mu_t = (x_thr - x_CG) T_thr / J_N, 1/s^2.

    The one owner (``rlvstab.analysis.effectiveness.mu_t`` is this function); plain floats
    or numpy arrays (element-wise).

    Parameters
    ----------
    x_thr_m, x_cg_m : float or ndarray
        Thruster and CG stations, m.
    thrust_n : float or ndarray
        Maximum thruster force, N.
    j_lateral_kgm2 : float or ndarray
        Lateral moment of inertia, kg m^2.

    Returns
    -------
    float or ndarray
        1/s^2 per unit command.
    """
    return (x_thr_m - x_cg_m) * thrust_n / j_lateral_kgm2
