"""Main-engine propellant consumption and throttle range (paper Sec. II.D, Eq. 26).

Pure functions on plain floats (scalars also work element-wise on numpy arrays where noted).
"""

from __future__ import annotations

from rlvstab.units import G0_MPS2

__all__ = ["mass_flow_kg_s", "clamp_thrust", "G0_MPS2"]


def mass_flow_kg_s(thrust_n, isp_s):
    """Propellant mass flow of the rocket equation, Eq. (26).

    dm/dt = -T / (I_sp g0); this returns the (positive) flow T / (I_sp g0), so that the
    propellant mass obeys ``dm_prop/dt = -mass_flow_kg_s(T, isp)``.

    Parameters
    ----------
    thrust_n : float or ndarray
        Thrust magnitude T_ref, N (>= 0).
    isp_s : float
        Specific impulse, s.

    Returns
    -------
    float or ndarray
        Mass flow, kg/s; with g0 = :data:`rlvstab.units.G0_MPS2` = 9.80665 m/s^2.
    """
    return thrust_n / (isp_s * G0_MPS2)


def clamp_thrust(thrust_n: float, engine, engine_on: bool = True) -> float:
    """Recovery-engine thrust actually delivered for a commanded thrust (Sec. II.D).

    The one owner of the throttle-range clamp: every loop that limits a thrust command to
    the engine's range calls this function.

    A lit deep-throttling engine cannot go below its floor nor above its maximum, so a
    command is clamped to [``engine.thrust_min_n``, ``engine.thrust_max_n``]; an engine that
    is off (``engine_on=False``) or commanded to zero or less delivers 0.  The ascent thrust
    profile is not subject to this range (it is a mission data file).

    Parameters
    ----------
    thrust_n : float
        Commanded thrust, N.
    engine : rlvstab.config.schema.Engine
        Engine data (throttle range).
    engine_on : bool
        Whether the engine is lit.

    Returns
    -------
    float
        Delivered thrust, N: 0, or a value in [thrust_min_n, thrust_max_n].
    """
    if not engine_on or thrust_n <= 0.0:
        return 0.0
    if thrust_n < engine.thrust_min_n:
        return float(engine.thrust_min_n)
    if thrust_n > engine.thrust_max_n:
        return float(engine.thrust_max_n)
    return float(thrust_n)
