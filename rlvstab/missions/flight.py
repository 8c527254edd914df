"""Perfect-attitude launch-and-recovery flight (Sec. III, Sec. V.A).

:func:`fly` flies a mission with :class:`~rlvstab.missions.guidance.MissionGuidance` and
:class:`~rlvstab.missions.attitude.PerfectAttitude` through the one flight loop,
:func:`rlvstab.missions.loop.fly_mission`: a fixed RK4 step with every input held over a
step, guidance at its own rate (10 Hz by default, as the paper), a finer step in a
configurable window before ``t_f`` and touchdown located inside a step by cubic Hermite
interpolation of the pad-frame height.  The setup, record and phases live in
:mod:`rlvstab.missions.setup`, the guidance helpers in :mod:`rlvstab.missions.guidance`.
"""

from __future__ import annotations

from rlvstab.missions.attitude import PerfectAttitude
from rlvstab.missions.guidance import MissionGuidance
from rlvstab.missions.loop import fly_mission
from rlvstab.missions.setup import FlightRecord, FlightSetup

__all__ = ["fly"]


def fly(setup: FlightSetup, state0, t0: float, *, burn_recovery=True, burn_boostback=True,
        flip_end_theta=float("nan"), stop_at_impact=True, t_stop=None) -> FlightRecord:
    """Fly from ``(t0, state0)`` until touchdown, ground impact or time-out.

    Parameters
    ----------
    setup : FlightSetup
        Models and mission.
    state0 : tuple of float
        ``(x, y, z, vx, vy, vz, m_prop)`` in ECEF (Earth-relative velocity), m, m/s, kg.
    t0 : float
        Start time, s (0 at lift-off).
    burn_recovery : bool
        False for the un-propelled (ballistic) impact-site computation.
    burn_boostback : bool
        False to skip the RTLS boostback burn (attitude sequence unchanged).
    flip_end_theta : float
        Pitch at the end of the (last) flip-over, rad.
    stop_at_impact : bool
        Stop when the ground is reached.
    t_stop : float, optional
        Stop at this time (a step ends exactly on it).

    Returns
    -------
    FlightRecord
    """
    seq = MissionGuidance(setup, burn_recovery, burn_boostback, flip_end_theta, t0)
    record, _ = fly_mission(setup, seq, PerfectAttitude(setup),
                            tuple(float(v) for v in state0), t0,
                            stop_at_impact=stop_at_impact, t_stop=t_stop)
    return record
