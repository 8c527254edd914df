"""Control allocation, Eqs. (51), (54)-(55) and the six modes of Table 3.

Eq. (51) relates the specific control moment to the effector deflections of one channel::

    m_ctr = -(mu_c beta_TVC + mu_f beta_fin + mu_t beta_thr).

Eqs. (54)-(55): the whole moment is first given to a primary effector,
``beta_1 = -m_ctr / mu_1``; if ``|beta_1|`` exceeds its authority it is clipped to
``beta_1_max sgn(beta_1)`` and the secondary takes exactly the remainder,
``beta_2 = -(m_ctr + mu_1 beta_1) / mu_2``, so that ``-(mu_1 beta_1 + mu_2 beta_2) = m_ctr``
identically.  Eq. (55) does not limit the secondary; an optional ``secondary_max`` clips it
(the actuator would anyway) and the moment left over is returned as ``unallocated``.  A
primary with ``|mu_1| < mu_eps`` (no authority, e.g. TVC with the engine off) is skipped and
the whole moment goes to the secondary.

Modes (Table 3) and their selection (:func:`select_mode`)
---------------------------------------------------------
====  =================  ==================  ==================================================
code  name               primary / secondary  active
====  =================  ==================  ==================================================
0     ``TVC``            TVC / -             lift-off to engine cut-off (MECO, 110 s)
1     ``OPEN_LOOP``      - / -               MECO to payload separation (112 s), zero commands
2     ``FINS_THRUSTERS``  fins (35 deg) / thr  separation until |mu_f| drops below ``mu_f_low``
3     ``THRUSTERS``      thrusters / -        until |mu_f| recovers above ``mu_f_recover``
4     ``FINS_TVC``       fins (35 deg) / TVC  then to t_f while thrust < high-thrust threshold
                                              and the fins have the authority
5     ``TVC_FINS``       TVC (3 deg) / fins   then to t_f while thrust >= high-thrust threshold
                                              or the TVC has it (near touchdown)
6     ``BOOSTBACK``      TVC (15 deg) / thr   RTLS only (extension of Table 3): from the start
                                              of the fast flip to the end of the boostback burn
====  =================  ==================  ==================================================

The sequence is one-way (0 -> 1 -> 2 -> 3 -> {4, 5}, with 1 -> 6 -> 2 for an RTLS); only
4 <-> 5 alternate.  Mode 6 is not in the paper: Table 3 has no effector for the boostback,
whose fast flip (10 deg/s) and 600 kN burn at Q < 1 kPa are beyond the fins and, by two
orders of magnitude, the cold-gas thrusters (``docs/closed-loop-design.md``); the engine's
TVC is the primary (its gimbal limit), the thrusters take the rest.  With the engine off
through the flip (the paper's sequence) only the thrusters act there and the stage
weathervanes; the closed-loop RTLS therefore starts the burn with the flip
(``[boostback] closed_loop_flip_rate_deg_s``), so the TVC has the authority over the whole
mode (``docs/closed-loop-design.md``, "RTLS: the boostback flip on the burn's TVC").
Hysteresis:
the drop of |mu_f| is detected below ``mu_f_low_per_s2`` and its recovery only above
``mu_f_recover_per_s2`` (> low), so noise around one threshold cannot chatter between 2/3
and 4; within the final stage the high-thrust mode is entered at ``thrust >=
high_thrust_n`` or when the fins' moment at their primary limit falls below the TVC's at
its mode-5 limit, ``|mu_f| fin_primary_max < |mu_c| tvc_primary_high_thrust`` (the dynamic
pressure vanishing near touchdown at a landing thrust below ``high_thrust_n``: an
extension of Table 3, whose fins would otherwise saturate from limit to limit in the last
seconds), and left at ``thrust < high_thrust_n - thrust_hysteresis_n`` with the fins'
moment back above ``authority_hysteresis`` times the TVC's.  The time
thresholds are the mission events (MECO and separation), passed in by the caller.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields
from enum import IntEnum
from typing import Any, Mapping

import numpy as np

from rlvstab.errors import ConfigError

__all__ = ["Mode", "AllocationConfig", "Allocation", "allocate_primary_secondary",
           "allocate", "allocate_array", "select_mode", "mode_sequence", "control_moment",
           "MODE_EFFECTORS", "ChannelCommands", "allocate_channels"]


class Mode(IntEnum):
    """Allocation modes of Table 3 (the integer is stored in trajectories)."""

    TVC = 0
    OPEN_LOOP = 1
    FINS_THRUSTERS = 2
    THRUSTERS = 3
    FINS_TVC = 4
    TVC_FINS = 5
    BOOSTBACK = 6


#: The modes by their integer (:func:`select_mode`'s previous mode).
_MODE_OF = {int(m): m for m in Mode}

#: (primary, secondary) effector per mode; ``None`` = none.
MODE_EFFECTORS = {
    Mode.TVC: ("tvc", None),
    Mode.OPEN_LOOP: (None, None),
    Mode.FINS_THRUSTERS: ("fin", "thr"),
    Mode.THRUSTERS: ("thr", None),
    Mode.FINS_TVC: ("fin", "tvc"),
    Mode.TVC_FINS: ("tvc", "fin"),
    Mode.BOOSTBACK: ("tvc", "thr"),
}


@dataclass(frozen=True)
class AllocationConfig:
    """Thresholds and authorities of the allocation (vehicle TOML ``[control_allocation]``).

    Parameters
    ----------
    mu_f_low_per_s2 : float
        |mu_f| below which fins are considered ineffective (mode 2 -> 3), 1/s^2.  Default
        0.05: about where the fins' 35-deg moment ``|mu_f| * 0.61`` falls below the cold-gas
        thrusters' full moment ``mu_t`` of the reference first stage (``mu_t ~ 0.033``).
    mu_f_recover_per_s2 : float
        |mu_f| above which fins are effective again (mode 3 -> 4/5), 1/s^2; must be >=
        ``mu_f_low_per_s2`` (hysteresis).  Default 0.1.
    high_thrust_n : float
        Thrust at or above which the recovery uses TVC as primary (mode 5), N.  Default
        200 kN: below the landing-burn thrust near touchdown, where Q -> 0 leaves the fins
        without authority, and above the re-ignition thrust of the reference DRL.
    thrust_hysteresis_n : float
        Mode 5 is left below ``high_thrust_n - thrust_hysteresis_n``, N.  Default 20 kN.
    tvc_max_rad : float
        TVC authority when primary in modes 0 (Table 3: no limit given; default 15 deg, the
        gimbal limit) and as secondary in mode 4, rad.
    tvc_primary_high_thrust_rad : float
        TVC authority as primary in mode 5 (Table 3: 3 deg), rad.
    tvc_primary_low_thrust_rad : float
        TVC authority as primary in mode 5 below ``high_thrust_n``, rad: mode 5 entered on
        the fins' lost authority near touchdown (an extension of Table 3, whose 3 deg is
        the high-thrust authority).  There the fins' moment at their limit is below the
        TVC's at 3 deg, so the remainder Eq. (55) gives them drives them to their limits
        without a moment.  Default 3 deg (as at high thrust); the reference vehicle file
        sets its gimbal's 15 deg (``docs/closed-loop-design.md``, "The landing's TVC").
    fin_primary_max_rad : float
        Fin authority as primary in modes 2 and 4 (Table 3: 35 deg), rad.
    fin_max_rad : float
        Fin limit as secondary (mode 5), rad (default 35 deg).
    thruster_max : float
        Normalised thruster authority (Eq. 34: 1).
    clip_secondary : bool
        Clip the secondary to its limit (default False: Eq. (55) as printed).
    mu_eps : float
        Effectiveness below which an effector is treated as having no authority, 1/s^2.
    authority_hysteresis : float
        Mode 5 entered on the TVC's authority is left when the fins' moment at their
        primary limit exceeds this multiple of the TVC's at its mode-5 limit (>= 1).
        Default 1.5.
    """

    mu_f_low_per_s2: float = 0.05
    mu_f_recover_per_s2: float = 0.1
    high_thrust_n: float = 200.0e3
    thrust_hysteresis_n: float = 20.0e3
    tvc_max_rad: float = math.radians(15.0)
    tvc_primary_high_thrust_rad: float = math.radians(3.0)
    tvc_primary_low_thrust_rad: float = math.radians(3.0)
    fin_primary_max_rad: float = math.radians(35.0)
    fin_max_rad: float = math.radians(35.0)
    thruster_max: float = 1.0
    clip_secondary: bool = False
    mu_eps: float = 1e-9
    authority_hysteresis: float = 1.5

    def __post_init__(self):
        key = "control_allocation."
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "clip_secondary":
                continue
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v)
                                           and v >= 0):
                raise ConfigError(f"value {v!r} is not a finite number >= 0; allowed: a "
                                  "finite number >= 0", key=key + f.name, value=v)
        if self.mu_f_recover_per_s2 < self.mu_f_low_per_s2:
            raise ConfigError(
                f"value {self.mu_f_recover_per_s2!r} is below mu_f_low_per_s2 = "
                f"{self.mu_f_low_per_s2!r}; allowed: >= mu_f_low_per_s2 (hysteresis)",
                key=key + "mu_f_recover_per_s2", value=self.mu_f_recover_per_s2)
        if self.thrust_hysteresis_n > self.high_thrust_n:
            raise ConfigError(
                f"value {self.thrust_hysteresis_n!r} exceeds high_thrust_n = "
                f"{self.high_thrust_n!r}; allowed: <= high_thrust_n (hysteresis)",
                key=key + "thrust_hysteresis_n", value=self.thrust_hysteresis_n)

    @classmethod
    def from_mapping(cls, section: Mapping[str, Any] | None,
                     source: str | None = None) -> "AllocationConfig":
        """Build from a mapping of field names to values in SI (radians).

        The vehicle file's ``[control_allocation]`` table (``*_deg`` keys) is read and
        converted once, when the vehicle is loaded, by :mod:`rlvstab.config.allocation`;
        ``vehicle.options["control_allocation"]`` holds that SI mapping.

        Parameters
        ----------
        section : Mapping or None
            ``{field name: value}`` (``None`` or empty: defaults).
        source : str, optional
            File path for error messages.

        Returns
        -------
        AllocationConfig

        Raises
        ------
        ConfigError
            Unknown key, negative or non-finite value, inconsistent thresholds.
        """
        names = [f.name for f in fields(cls)]
        section = dict(section or {})
        for key, val in section.items():
            if key not in names:
                raise ConfigError(f"unknown key {key!r} in [control_allocation]; allowed: "
                                  f"{', '.join(names)} (SI, radians)", source=source,
                                  key=f"control_allocation.{key}", value=val)
        try:
            return cls(**section)
        except ConfigError as e:
            message = str(e).removeprefix(f"{e.key}: ")
            raise ConfigError(message, source=source, key=e.key, value=e.value) from None

    @classmethod
    def from_vehicle(cls, vehicle: Any) -> "AllocationConfig":
        """Configuration of a loaded vehicle: its ``[control_allocation]`` section (in
        ``vehicle.options``, SI, only the keys the file gives), with the physical limits
        not given there taken from the vehicle (``engine.tvc_max_rad`` ->
        ``tvc_max_rad``, ``fins.max_deflection_rad`` -> ``fin_max_rad`` and
        ``fin_primary_max_rad`` (the vehicle file is the one source of the fin limit),
        ``thrusters.max_command`` -> ``thruster_max``).

        Parameters
        ----------
        vehicle : object
            A :class:`rlvstab.config.schema.Vehicle` (or any object with those attributes;
            missing ones are ignored).

        Returns
        -------
        AllocationConfig
        """
        options = getattr(vehicle, "options", {}) or {}
        section = dict(options.get("control_allocation", {}) or {})
        cfg = cls.from_mapping(section, source=getattr(vehicle, "source", None))
        given = set(section)
        kw = {}
        tvc = getattr(getattr(vehicle, "engine", None), "tvc_max_rad", None)
        if tvc is not None and "tvc_max_rad" not in given:
            kw["tvc_max_rad"] = float(tvc)
        fin = getattr(getattr(vehicle, "fins", None), "max_deflection_rad", None)
        if fin is not None:
            if "fin_max_rad" not in given:
                kw["fin_max_rad"] = float(fin)
            if "fin_primary_max_rad" not in given:
                kw["fin_primary_max_rad"] = float(fin)
        thr = getattr(getattr(vehicle, "thrusters", None), "max_command", None)
        if thr is not None and "thruster_max" not in given:
            kw["thruster_max"] = float(thr)
        return dataclasses.replace(cfg, **kw) if kw else cfg

    def primary_max(self, mode: Mode, low_thrust: bool = False) -> float:
        """Authority of the primary effector in ``mode`` (mode 5 below ``high_thrust_n``
        with ``low_thrust``: ``tvc_primary_low_thrust_rad``)."""
        if low_thrust and mode == Mode.TVC_FINS:
            return self.tvc_primary_low_thrust_rad
        return {Mode.TVC: self.tvc_max_rad, Mode.FINS_THRUSTERS: self.fin_primary_max_rad,
                Mode.THRUSTERS: self.thruster_max, Mode.FINS_TVC: self.fin_primary_max_rad,
                Mode.TVC_FINS: self.tvc_primary_high_thrust_rad,
                Mode.BOOSTBACK: self.tvc_max_rad}.get(Mode(mode), 0.0)

    def secondary_max(self, mode: Mode) -> float:
        """Limit of the secondary effector in ``mode`` (used only with clip_secondary)."""
        return {Mode.FINS_THRUSTERS: self.thruster_max, Mode.FINS_TVC: self.tvc_max_rad,
                Mode.TVC_FINS: self.fin_max_rad,
                Mode.BOOSTBACK: self.thruster_max}.get(Mode(mode), 0.0)


@dataclass(frozen=True)
class Allocation:
    """Effector commands of one channel (Eq. 51 inverse).

    Parameters
    ----------
    beta_tvc_rad, beta_fin_rad : float
        TVC and fin deflections, rad.
    beta_thr : float
        Normalised thruster command in [-1, 1].
    unallocated : float
        ``m_ctr + mu_c beta_tvc + mu_f beta_fin + mu_t beta_thr``: moment not produced, 1/s^2.
    """

    beta_tvc_rad: float
    beta_fin_rad: float
    beta_thr: float
    unallocated: float


def control_moment(mu_c, mu_f, mu_t, beta_tvc_rad, beta_fin_rad, beta_thr):
    """Specific control moment of Eq. (51): ``-(mu_c b_TVC + mu_f b_fin + mu_t b_thr)``."""
    return -(mu_c * beta_tvc_rad + mu_f * beta_fin_rad + mu_t * beta_thr)


def allocate_primary_secondary(m_ctr: float, mu_1: float, max_1: float, mu_2: float | None,
                               max_2: float | None = None,
                               mu_eps: float = 1e-9) -> tuple[float, float]:
    """Eqs. (54)-(55) for one primary/secondary pair (scalar, fast).

    Parameters
    ----------
    m_ctr : float
        Commanded specific moment, 1/s^2.
    mu_1, max_1 : float
        Primary effectiveness (1/s^2 per unit deflection) and authority.
    mu_2 : float or None
        Secondary effectiveness (``None``: no secondary).
    max_2 : float or None
        Secondary limit (``None``: not clipped, as Eq. 55).
    mu_eps : float
        Effectiveness below which an effector has no authority.

    Returns
    -------
    (float, float)
        ``(beta_1, beta_2)``.
    """
    if abs(mu_1) < mu_eps:
        b1 = 0.0
    else:
        b1 = -m_ctr / mu_1
        if abs(b1) > max_1:
            b1 = math.copysign(max_1, b1)
    b2 = 0.0
    if mu_2 is not None and abs(mu_2) >= mu_eps:
        rest = m_ctr + mu_1 * b1
        if rest != 0.0:
            b2 = -rest / mu_2
            if max_2 is not None and abs(b2) > max_2:
                b2 = math.copysign(max_2, b2)
    return b1, b2


def allocate(m_ctr: float, mode: int, mu_c: float, mu_f: float, mu_t: float,
             config: AllocationConfig = AllocationConfig(),
             low_thrust: bool = False) -> Allocation:
    """Allocate one channel's moment in a Table-3 mode (scalar hot path).

    Parameters
    ----------
    m_ctr : float
        Commanded specific moment (PD output), 1/s^2.
    mode : int
        :class:`Mode`.
    mu_c, mu_f, mu_t : float
        Effectiveness of TVC (Eq. 24), fins (Eq. 32, the channel's plane) and thrusters
        (Eq. 36), 1/s^2.
    config : AllocationConfig
        Authorities.
    low_thrust : bool
        The thrust is below ``config.high_thrust_n`` (mode 5's TVC authority is then
        ``tvc_primary_low_thrust_rad``).

    Returns
    -------
    Allocation
    """
    mode = Mode(mode)
    prim, sec = MODE_EFFECTORS[mode]
    out = {"tvc": 0.0, "fin": 0.0, "thr": 0.0}
    if prim is not None:
        mus = {"tvc": mu_c, "fin": mu_f, "thr": mu_t}
        b1, b2 = allocate_primary_secondary(
            m_ctr, mus[prim], config.primary_max(mode, low_thrust),
            None if sec is None else mus[sec],
            config.secondary_max(mode) if config.clip_secondary else None, config.mu_eps)
        out[prim] = b1
        if sec is not None:
            out[sec] = b2
    rest = m_ctr + mu_c * out["tvc"] + mu_f * out["fin"] + mu_t * out["thr"]
    return Allocation(out["tvc"], out["fin"], out["thr"], rest)


def allocate_array(m_ctr, mode, mu_c, mu_f, mu_t,
                   config: AllocationConfig = AllocationConfig(), thrust_n=None) -> dict:
    """Vectorised :func:`allocate` over histories (for analysis and plots); ``thrust_n``
    (optional, N) selects mode 5's low-thrust TVC authority below ``high_thrust_n``.

    Returns
    -------
    dict
        Arrays ``beta_tvc_rad, beta_fin_rad, beta_thr, unallocated``.
    """
    m_ctr, mode, mu_c, mu_f, mu_t = np.broadcast_arrays(
        np.asarray(m_ctr, float), np.asarray(mode, int), np.asarray(mu_c, float),
        np.asarray(mu_f, float), np.asarray(mu_t, float))
    res = {k: np.zeros(m_ctr.shape) for k in ("tvc", "fin", "thr")}
    mus = {"tvc": mu_c, "fin": mu_f, "thr": mu_t}
    eps = config.mu_eps
    for md in Mode:
        sel = mode == md
        if not np.any(sel):
            continue
        prim, sec = MODE_EFFECTORS[md]
        if prim is None:
            continue
        m, mu1 = m_ctr[sel], mus[prim][sel]
        ok1 = np.abs(mu1) >= eps
        b1 = np.where(ok1, -m / np.where(ok1, mu1, 1.0), 0.0)
        mx = config.primary_max(md)
        if thrust_n is not None and md == Mode.TVC_FINS:
            low = np.broadcast_to(np.asarray(thrust_n, float), m_ctr.shape)[sel] < \
                config.high_thrust_n
            mx = np.where(low, config.primary_max(md, True), mx)
        b1 = np.clip(b1, -mx, mx)
        res[prim][sel] = b1
        if sec is not None:
            mu2 = mus[sec][sel]
            ok2 = np.abs(mu2) >= eps
            b2 = np.where(ok2, -(m + mu1 * b1) / np.where(ok2, mu2, 1.0), 0.0)
            if config.clip_secondary:
                m2 = config.secondary_max(md)
                b2 = np.clip(b2, -m2, m2)
            res[sec][sel] = b2
    rest = m_ctr + mu_c * res["tvc"] + mu_f * res["fin"] + mu_t * res["thr"]
    return {"beta_tvc_rad": res["tvc"], "beta_fin_rad": res["fin"], "beta_thr": res["thr"],
            "unallocated": rest}


def select_mode(previous: int | None, t_s: float, mu_f: float, thrust_n: float,
                t_meco_s: float, t_separation_s: float,
                config: AllocationConfig = AllocationConfig(),
                boostback_s: tuple | None = None, mu_c: float = 0.0) -> Mode:
    """Next allocation mode (Table 3) from the previous one (state machine, scalar).

    Parameters
    ----------
    previous : int or None
        Mode at the previous control step (``None`` at lift-off).
    t_s : float
        Time, s.
    mu_f : float
        Fin effectiveness of the channel (pitch), 1/s^2 (its magnitude is used).
    thrust_n : float
        Current (commanded) thrust, N.
    t_meco_s, t_separation_s : float
        Engine cut-off and payload separation times, s (mission events).
    config : AllocationConfig
        Thresholds.
    boostback_s : (float, float), optional
        RTLS: start of the fast flip and end of the boostback burn, s; mode 6 in between.
    mu_c : float
        TVC effectiveness (Eq. 24) at the current thrust, 1/s^2: the fins hand over to the
        TVC in the final stage when their moment falls below its (module docstring).
        0 (default): on the thrust alone, as Table 3.

    Returns
    -------
    Mode
    """
    if t_s < t_meco_s:
        return Mode.TVC
    if t_s < t_separation_s:
        return Mode.OPEN_LOOP
    if boostback_s is not None and boostback_s[0] <= t_s < boostback_s[1]:
        return Mode.BOOSTBACK
    # the member by a dict look-up (a KeyError for a value that is no mode), not Mode()'s
    # call: this runs at every control step of a closed-loop flight
    prev = Mode.OPEN_LOOP if previous is None else _MODE_OF[previous]
    a = abs(mu_f)
    if prev <= Mode.OPEN_LOOP or prev == Mode.BOOSTBACK:
        prev = Mode.FINS_THRUSTERS
    if prev == Mode.FINS_THRUSTERS:
        if a >= config.mu_f_low_per_s2:
            return Mode.FINS_THRUSTERS
        prev = Mode.THRUSTERS
    if prev == Mode.THRUSTERS:
        if a < config.mu_f_recover_per_s2:
            return Mode.THRUSTERS
        return Mode.TVC_FINS if thrust_n >= config.high_thrust_n else Mode.FINS_TVC
    # the fins stay primary while they have the authority: near touchdown the dynamic
    # pressure vanishes and the TVC (at its mode-5 limit) takes over
    fin_auth = a * config.fin_primary_max_rad
    tvc_auth = abs(mu_c) * config.tvc_primary_high_thrust_rad
    if prev == Mode.TVC_FINS:
        if thrust_n < config.high_thrust_n - config.thrust_hysteresis_n \
                and fin_auth >= config.authority_hysteresis * tvc_auth:
            return Mode.FINS_TVC
        return Mode.TVC_FINS
    if thrust_n >= config.high_thrust_n or (tvc_auth > 0.0 and fin_auth < tvc_auth):
        return Mode.TVC_FINS
    return Mode.FINS_TVC


def mode_sequence(t_s, mu_f, thrust_n, t_meco_s: float, t_separation_s: float,
                  config: AllocationConfig = AllocationConfig(),
                  boostback_s: tuple | None = None, mu_c=0.0) -> np.ndarray:
    """Modes along a history (runs :func:`select_mode` step by step; ``boostback_s`` and
    ``mu_c``, a scalar or one value per time, as there).

    Returns
    -------
    numpy.ndarray of int
    """
    t = np.asarray(t_s, float)
    mf = np.broadcast_to(np.asarray(mu_f, float), t.shape)
    th = np.broadcast_to(np.asarray(thrust_n, float), t.shape)
    mc = np.broadcast_to(np.asarray(mu_c, float), t.shape)
    out = np.empty(t.shape, int)
    prev = None
    for i in range(t.size):
        prev = select_mode(prev, float(t[i]), float(mf[i]), float(th[i]), t_meco_s,
                           t_separation_s, config, boostback_s, mu_c=float(mc[i]))
        out[i] = int(prev)
    return out


@dataclass(frozen=True)
class ChannelCommands:
    """Every effector's command for one control step (pitch + yaw + roll damping).

    Parameters
    ----------
    mode : int
        :class:`Mode` used.
    beta_tvc_y_rad, beta_tvc_z_rad : float
        TVC deflections (Eq. 21).
    beta_fin_1_rad, beta_fin_2_rad : float
        Pitch fins (equal, Sec. IV).
    beta_fin_3_rad, beta_fin_4_rad : float
        Yaw fins with the roll-damping differential of Eq. (53).
    beta_thr_y, beta_thr_z : float
        Normalised thruster commands (Eq. 34).
    unallocated_pitch, unallocated_yaw : float
        Moment not produced per channel, 1/s^2.
    """

    mode: int
    beta_tvc_y_rad: float
    beta_tvc_z_rad: float
    beta_fin_1_rad: float
    beta_fin_2_rad: float
    beta_fin_3_rad: float
    beta_fin_4_rad: float
    beta_thr_y: float
    beta_thr_z: float
    unallocated_pitch: float
    unallocated_yaw: float


def allocate_channels(m_pitch: float, m_yaw: float, phi_dot_radps: float, mode: int,
                      mu_c: float, mu_f_pitch: float, mu_f_yaw: float, mu_t: float,
                      config: AllocationConfig = AllocationConfig(),
                      k_phi_s: float = 0.1) -> ChannelCommands:
    """Allocate both channels in ``mode`` and add the roll damping of Eq. (53) (scalar).

    The pitch channel uses ``mu_f_pitch`` (Eq. 32 with Eq. 28, sign reversal after the
    flip-over), the yaw channel ``mu_f_yaw`` (Eq. 29, no reversal, Sec. IV.A).  The roll
    differential ``k_phi phi_dot`` is added on top of the allocated yaw-fin deflection and is
    not counted in the moment balance (it acts on roll only).  In the open-loop mode (1) all
    commands are zero, the roll damping included.

    Returns
    -------
    ChannelCommands
    """
    p = allocate(m_pitch, mode, mu_c, mu_f_pitch, mu_t, config)
    y = allocate(m_yaw, mode, mu_c, mu_f_yaw, mu_t, config)
    d = 0.0 if Mode(mode) == Mode.OPEN_LOOP else k_phi_s * phi_dot_radps
    return ChannelCommands(int(mode), p.beta_tvc_rad, y.beta_tvc_rad, p.beta_fin_rad,
                           p.beta_fin_rad, y.beta_fin_rad + d, y.beta_fin_rad - d, p.beta_thr,
                           y.beta_thr, p.unallocated, y.unallocated)
