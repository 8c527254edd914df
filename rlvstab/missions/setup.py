"""What a flight is flown with and what it records: setup, phases, record, held wind.

:class:`FlightSetup` holds the resolved models and frames of one flight (built by
:func:`rlvstab.missions.runner.build_setup`), :class:`FlightRecord` the raw step-by-step
record the flight loop returns, :func:`update_wind` the wind held between guidance
updates (Eq. 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rlvstab.dynamics.translational import Environment, altitude_fast
from rlvstab.frames import wind_ecef_scalar

__all__ = [
    "BOOSTBACK",
    "COAST",
    "EXO",
    "LAUNCH",
    "PHASES",
    "RECOVERY",
    "TERMINAL",
    "FlightRecord",
    "FlightSetup",
    "update_wind",
]

#: Phase names; the trajectory column ``phase`` holds the index.
PHASES = ("launch", "coast", "exo", "boostback", "recovery", "terminal")
LAUNCH, COAST, EXO, BOOSTBACK, RECOVERY, TERMINAL = range(6)


@dataclass
class FlightSetup:
    """Resolved models and numbers for one flight (built by :mod:`rlvstab.missions.runner`).

    Attributes
    ----------
    env : Environment
        Translational-dynamics constants and the fast atmosphere.
    full_coefficients, stage_coefficients : callable
        ``(alpha_eff, mach) -> (cd, cl, xcp)`` for the full vehicle and the first stage.
    gravity_residual : callable or None
        ``(x, y, z) -> (gx, gy, gz)``: EGM2008 minus J2, held between updates.
    wind : object
        Has ``wind_ne(t_s, altitude_m, airspeed_mps) -> (north, east)``.
    wind_n_e, wind_e_e : tuple of float
        ECEF vectors multiplying the North and East wind components (Eq. 6).
    engine : rlvstab.config.schema.Engine
        Engine data (throttle range for :func:`rlvstab.vehicle.propulsion.clamp_thrust`).
    C_l_e, C_r_e : tuple of tuple of float
        Launch- and recovery-pad DCMs (rows, plain floats: the step loop multiplies their
        elements, and numpy scalars there would turn the whole state into numpy scalars);
        ``np.asarray`` gives the matrix.
    r_launch_e, r_pad_e : tuple of float
        Launch- and recovery-pad origins (ECEF, m).
    memo : object, optional
        Memo of expensive planning results owned by the caller (``get(kind, key_parts,
        compute)``, e.g. :class:`rlvstab.studies.store.Store`): the convex law's first plan.
    nominal_reignition : tuple, optional
        ``(t_s, x, y, z, vx, vy, vz, m_prop_kg)`` (ECEF) where the nominal un-propelled
        stage crosses the ignition altitude (the convex law's nominal start).
    """

    env: Environment
    full_coefficients: object
    stage_coefficients: object
    gravity_residual: object
    gravity_update_s: float
    wind: object
    wind_n_e: tuple
    wind_e_e: tuple
    C_l_e: tuple
    r_launch_e: tuple
    C_r_e: tuple
    r_pad_e: tuple
    m_dry_kg: float
    m_payload_kg: float
    thrust_min_n: float
    thrust_max_n: float
    mission: object
    engine: object = None
    memo: object = None
    nominal_reignition: tuple | None = None


@dataclass
class FlightRecord:
    """Raw step-by-step record of a flight (post-processed into a Trajectory)."""

    t: np.ndarray
    state: np.ndarray       # (N, 7): x, y, z, vx, vy, vz (ECEF), propellant
    thrust_n: np.ndarray
    theta_rad: np.ndarray
    psi_rad: np.ndarray
    phase: np.ndarray
    stage_only: np.ndarray  # 1 after separation (first-stage aerodynamics, no payload)
    wind_ne: np.ndarray     # (N, 2)
    events: dict
    outcome: str            # 'touchdown', 'impact', 'timeout'
    depleted: bool


def update_wind(setup: FlightSetup, t_s, state_e, wind_e):
    """Wind at a guidance update (held until the next one), Eq. (6).

    Parameters
    ----------
    setup : FlightSetup
        Wind model and the ECEF vectors of the North and East components.
    t_s : float
        Time, s.
    state_e : sequence of float
        ECEF position and Earth-relative velocity (first six entries), m, m/s.
    wind_e : tuple of float
        Wind held so far (ECEF), for the airspeed that schedules the Dryden filters.

    Returns
    -------
    tuple
        ``((w_north, w_east), w_e)``: the components and the ECEF wind vector, m/s.
    """
    s = state_e
    h = altitude_fast(s[0], s[1], s[2], setup.env.a_m, setup.env.b_m)
    vair = math.sqrt((s[3] - wind_e[0]) ** 2 + (s[4] - wind_e[1]) ** 2
                     + (s[5] - wind_e[2]) ** 2)
    wne = setup.wind.wind_ne(t_s, h, vair)
    return wne, wind_ecef_scalar(wne[0], wne[1], (setup.wind_n_e, setup.wind_e_e))


def wind_history_ecef(setup: FlightSetup, wind_ne) -> np.ndarray:
    """ECEF wind along a record, Eq. (6) ``w_N n_e + w_E e_e`` on arrays, m/s.

    Parameters
    ----------
    setup : FlightSetup
        Holds the basis ``(n_e, e_e)`` of :func:`rlvstab.frames.wind_basis_ecef`.
    wind_ne : array_like, shape (N, 2)
        North and East wind components, m/s.
    """
    w = np.asarray(wind_ne, dtype=float)
    return w[:, :1] * np.asarray(setup.wind_n_e) + w[:, 1:2] * np.asarray(setup.wind_e_e)
