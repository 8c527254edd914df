"""Mission definitions (DRL, RTLS) loaded from TOML data files.

Every number of the mission lives in ``rlvstab/data/missions/<name>.toml``; SI inside,
degrees only in keys with the unit ``deg``.  ``load_mission(name_or_path)`` validates each
value with the one TOML validator (:mod:`rlvstab.config.fields`, table :data:`MISSION_SPEC`:
ranges and defaults written once, degrees converted at load) and raises
:class:`~rlvstab.errors.ConfigError` naming the file, key, value and what is allowed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType

import numpy as np

from rlvstab.config.fields import Field, bad_value, check_keys, load_toml, read_section, table
from rlvstab.config.follower import check_fade
from rlvstab.errors import ConfigError
from rlvstab.guidance.ascent import AscentProfile
from rlvstab.units import DEG

__all__ = ["MissionConfig", "Boostback", "Recovery", "ConvexSettings", "Pad", "load_mission",
           "MISSIONS", "load_ascent_profile", "MISSION_SPEC", "GUIDANCE_LAWS",
           "pad_at_impact_site"]

#: Names of the embedded missions.
MISSIONS = ("drl", "rtls")

#: Recovery guidance laws of ``[recovery] guidance`` (alias: ``terminal_law``).
GUIDANCE_LAWS = ("convex", "ctv", "ctv-drag")
#: The law of a mission file that names none.
DEFAULT_GUIDANCE = "ctv"


@dataclass(frozen=True)
class Boostback:
    """RTLS boostback: fast flip-over, open-loop burn, slow flip-over (Sec. III.A)."""

    flip_rate_radps: float
    theta_rad: float
    psi_rad: float
    thrust_n: float
    duration_s: float
    #: Closed loop: the burn starts with the fast flip, flown at this rate on the engine's
    #: TVC (``[boostback] closed_loop_flip_rate_deg_s``), rad/s; NaN (absent): the flip at
    #: ``flip_rate_radps`` with the engine off, the burn after it (perfect attitude always).
    closed_loop_flip_rate_radps: float = float("nan")

    def burn_in_flip(self, closed_loop: bool) -> bool:
        """Whether the burn starts with the flip (closed loop with the key given)."""
        return bool(closed_loop) and math.isfinite(self.closed_loop_flip_rate_radps)

    def flip_rate(self, closed_loop: bool) -> float:
        """The fast flip's rate of the attitude mode, rad/s."""
        return (self.closed_loop_flip_rate_radps if self.burn_in_flip(closed_loop)
                else self.flip_rate_radps)


@dataclass(frozen=True)
class ConvexSettings:
    """Settings of the convex powered-descent law (``[recovery.convex]``, SI, radians).

    The descent-problem fields (:class:`rlvstab.guidance.convex.DescentSpec`) are given to
    the law as ``spec_overrides`` (:meth:`spec_overrides`); the rest are the law's own.

    Attributes
    ----------
    cone_rad : float
        ``kappa``: the thrust within this angle of ``-v`` above ``pointing_speed_mps``.
    pointing_speed_mps : float
        Speed above which the cone applies, m/s.
    glide_slope_rad, tilt_max_rad : float
        Minimum elevation seen from the pad; thrust tilt from the vertical at the end.
    q_max_pa : float
        Dynamic-pressure ceiling of the plan, Pa (``inf``: none).
    thrust_plan_fraction : float
        Fraction of the maximum thrust the plan may use (the rest is the follower's).
    approach_time_s, approach_speed_mps : float
        Landing-approach descent-rate limit ``-v_z <= speed + z / time``.
    touchdown_speed_mps : float
        Planned descent rate at touchdown, m/s.
    n_nodes : int
        Nodes of the convex subproblem.
    solver_tolerance : float
        Clarabel's duality-gap and feasibility tolerances of a subproblem (scaled units).
    t_flight_min_s, t_flight_max_s : float
        Bounds of the time-of-flight search at re-ignition, s.
    lift : bool
        Plan with the stage's lift and off-axis drag (``False``: base-first drag only).
    turn_rate_rad_s : float
        Largest turn rate of the thrust direction, rad/s: the plans' bound between nodes
        and the follower's command's (what the attitude loop can follow).
    thrust_rate_nps : float
        Largest rate of change of the thrust, N/s (plans and command).
    flare_height_m, flare_tilt_rad, flare_turn_rate_rad_s : float
        The follower's terminal flare in the closed loop: below ``flare_height_m`` above
        the pad its command's tilt from the pad vertical is capped by a bound closing
        linearly from the terminal cap (25 deg) to ``flare_tilt_rad`` on the deck, and
        its turn-rate bound closes linearly from ``turn_rate_rad_s`` to
        ``flare_turn_rate_rad_s`` (``inf``: not)
        (:class:`~rlvstab.guidance.convex.follower.FollowerSettings`); 0 m: off.
    flare_turn_rate_height_m : float or None
        The height below which the flare's turn-rate bound closes (``None``: the flare
        height, as the tilt cap): a lower height leaves the command its turn rate
        through a gust's reversal in the last 20-50 m and still closes the bound on the
        deck (``docs/convex-guidance.md``, "The flare's turn rate").
    wind_feedforward_height_m : float
        The follower's wind feed-forward in the closed loop: below this height the
        aerodynamic force of the wind (the plans assume still air) is a disturbance the
        command compensates (full below half the height, ramped in above); 0 m: off
        (:class:`~rlvstab.guidance.convex.follower.FollowerSettings`).
    cone_margin_rad : float or None
        Closed loop: the follower keeps its command this far inside the cone about
        ``-v_air`` (``None``: the follower's default, 3 deg, as under perfect attitude).
    terminal_gain_floor_s : float or None
        Closed loop: the floor of the time to go in the follower's zero-effort gains, s
        (``None``: the follower's default, 2.5 s, as under perfect attitude).
    inversion_prior_plan : bool
        Closed loop: the follower's damped inversion of the aerodynamic response pulls its
        steps towards the plan's direction instead of towards no step
        (:class:`~rlvstab.guidance.convex.follower.FollowerSettings`; absent: false, as
        under perfect attitude).
    air_relative_q_low_pa, air_relative_q_high_pa : float
        Closed loop: the follower's air-relative turn of the plan's thrust is faded in
        linearly with the dynamic pressure from ``air_relative_q_low_pa`` (none of it) to
        ``air_relative_q_high_pa`` (all of it), Pa; ``air_relative_q_high_pa`` 0: the
        whole turn at every dynamic pressure, as under perfect attitude
        (:class:`~rlvstab.guidance.convex.follower.FollowerSettings`).
    ignition_hold_s : float
        The first plan's first node is along the body axis at ignition within the
        turn-rate bound over this time (one guidance period), s.
    start_max_iter : int
        SCvx iterations of the first plan's re-plan from a start other than the nominal
        one (more than a re-plan in flight: the start may be further from the reference).
    descent_base_first_q_pa : float
        Closed loop: before re-ignition (and after the boostback) the stage is held base
        first into the air flow once the dynamic pressure exceeds this, Pa
        (:class:`~rlvstab.missions.closed_loop_attitude.ClosedLoopAttitude`).
    shaper_air_frame_q_pa : float
        Closed loop: in the recovery, above this dynamic pressure the reference shaper
        smooths the follower's command *relative to the air flow* (its state carried by
        the rotation taking the pad vertical onto ``-v_air``,
        :meth:`~rlvstab.control.closed_loop_law.ReferenceShaper.update_in`), so the
        flow's turns in gusts reach the attitude reference without the shaper's lag;
        Pa, 0: off (``docs/convex-guidance.md``, "The reference in the air flow").
    shaper_air_frame_tau_s : float
        Time constant of the low-pass of the air-flow direction that carries that frame,
        s (0: the flow as it is).
    trim_feedforward_q_low_pa, trim_feedforward_q_high_pa : float
        Closed loop: in the recovery (fins/TVC modes 4 and 5) the attitude law adds the
        moment that trims the reference's angle to the air flow
        (:func:`~rlvstab.control.pd.trim_feedforward`, Eq. 50 with Eq. 33's
        ``mu_alpha'``), faded in linearly from ``trim_feedforward_q_low_pa`` to
        ``trim_feedforward_q_high_pa`` of dynamic pressure, Pa (high 0: off;
        ``docs/closed-loop-design.md``, "Trim feed-forward").
    corridor_height_m, corridor_radius_m, corridor_half_angle_rad, corridor_speed_mps : float
        The plan's terminal approach corridor: at its nodes below ``corridor_height_m``
        the horizontal offset is within ``corridor_radius_m + z tan(corridor_half_angle_rad)``
        and the horizontal speed within ``corridor_speed_mps`` (``inf``: no speed bound);
        0 m: no corridor (:class:`~rlvstab.guidance.convex.DescentSpec`).  Closed loop only
        (:class:`~rlvstab.missions.convex_law.ConvexLaw` drops it under perfect attitude).
    """

    cone_rad: float = 20.0 * DEG
    pointing_speed_mps: float = 30.0
    glide_slope_rad: float = 30.0 * DEG
    tilt_max_rad: float = 10.0 * DEG
    q_max_pa: float = math.inf
    thrust_plan_fraction: float = 0.8
    approach_time_s: float = 4.0
    approach_speed_mps: float = 3.0
    touchdown_speed_mps: float = 1.0
    n_nodes: int = 40
    solver_tolerance: float = 1.0e-8
    t_flight_min_s: float = 40.0
    t_flight_max_s: float = 120.0
    lift: bool = True
    turn_rate_rad_s: float = 10.0 * DEG
    thrust_rate_nps: float = 400.0e3
    flare_height_m: float = 0.0
    flare_tilt_rad: float = 3.0 * DEG
    flare_turn_rate_rad_s: float = math.inf
    flare_turn_rate_height_m: float | None = None
    wind_feedforward_height_m: float = 0.0
    terminal_gain_floor_s: float | None = None
    cone_margin_rad: float | None = None
    inversion_prior_plan: bool = False
    air_relative_q_low_pa: float = 0.0
    air_relative_q_high_pa: float = 0.0
    ignition_hold_s: float = 0.1
    start_max_iter: int = 8
    descent_base_first_q_pa: float = 300.0
    shaper_air_frame_q_pa: float = 0.0
    shaper_air_frame_tau_s: float = 0.0
    trim_feedforward_q_low_pa: float = 0.0
    trim_feedforward_q_high_pa: float = 0.0
    corridor_height_m: float = 0.0
    corridor_radius_m: float = 1.0
    corridor_half_angle_rad: float = 5.0 * DEG
    corridor_speed_mps: float = math.inf

    def follower_overrides(self) -> dict:
        """The :class:`~rlvstab.guidance.convex.follower.FollowerSettings` fields these
        settings set."""
        out = dict(flare_height_m=self.flare_height_m, flare_tilt_rad=self.flare_tilt_rad,
                   flare_turn_rate_radps=self.flare_turn_rate_rad_s,
                   wind_feedforward_height_m=self.wind_feedforward_height_m,
                   air_relative_q_low_pa=self.air_relative_q_low_pa,
                   air_relative_q_high_pa=self.air_relative_q_high_pa,
                   inversion_prior_plan=self.inversion_prior_plan)
        for key in ("terminal_gain_floor_s", "cone_margin_rad", "flare_turn_rate_height_m"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        return out

    def spec_overrides(self) -> dict:
        """The :class:`~rlvstab.guidance.convex.DescentSpec` fields these settings set."""
        return dict(pointing_half_angle_rad=self.cone_rad,
                    pointing_speed_mps=self.pointing_speed_mps,
                    glide_slope_rad=self.glide_slope_rad, tilt_max_rad=self.tilt_max_rad,
                    q_max_pa=self.q_max_pa, thrust_plan_fraction=self.thrust_plan_fraction,
                    approach_time_s=self.approach_time_s,
                    approach_speed_mps=self.approach_speed_mps,
                    touchdown_speed_mps=self.touchdown_speed_mps,
                    turn_rate_max_radps=self.turn_rate_rad_s,
                    thrust_rate_max_nps=self.thrust_rate_nps,
                    corridor_height_m=self.corridor_height_m,
                    corridor_radius_m=self.corridor_radius_m,
                    corridor_half_angle_rad=self.corridor_half_angle_rad,
                    corridor_speed_mps=self.corridor_speed_mps)

    @property
    def t_bounds_s(self) -> tuple:
        """``(t_flight_min_s, t_flight_max_s)``: the time-of-flight search range, s."""
        return (self.t_flight_min_s, self.t_flight_max_s)


#: Mission-file key (in ``[recovery.convex]``) of a ``DescentSpec`` field of another name.
CONVEX_KEYS = MappingProxyType({
    "pointing_half_angle_rad": "cone_deg", "glide_slope_rad": "glide_slope_deg",
    "tilt_max_rad": "tilt_max_deg", "q_max_pa": "q_max_kpa",
    "turn_rate_max_radps": "turn_rate_deg_s", "thrust_rate_max_nps": "thrust_rate_kn_s",
    "corridor_half_angle_rad": "corridor_half_angle_deg"})


@dataclass(frozen=True)
class Recovery:
    """Closed-loop recovery (Sec. III.B) and the recovery guidance law that flies it.

    ``guidance`` is one of :data:`GUIDANCE_LAWS`: ``'ctv'`` (Eqs. 47-49), ``'ctv-drag'``
    (Eq. 47 on a propagated ZEM/ZEV) or ``'convex'`` (powered-descent guidance with the
    settings ``convex``).  The CTV laws fly to ``t_final_s``; the convex law chooses its
    own touchdown time.
    """

    ignition_altitude_m: float
    t_final_s: float
    k_r: float
    k_v: float
    cutoff_before_tf_s: float
    guidance_rate_hz: float
    terminal_window_s: float
    terminal_step_s: float
    guidance: str
    retro_cone_rad: float
    convex: ConvexSettings = ConvexSettings()

    @property
    def terminal_law(self) -> str:
        """The former name of :attr:`guidance` (mission key ``terminal_law``)."""
        return self.guidance


@dataclass(frozen=True)
class Pad:
    """Recovery pad.

    ``mode`` is 'ballistic' (the computed un-propelled impact site, shifted by the
    optional offsets along and across the launch azimuth), 'reachable' (the impact site
    moved back along the ground track to the pad the convex law reaches with margin
    against the drag dispersion, :mod:`rlvstab.missions.pads`: a scan of the distances
    ``scan_from_m`` to ``scan_to_m`` by ``scan_step_m``, or the distance
    ``short_of_impact_m`` a scan found; the CTV laws fly to the impact site itself) or
    'fixed' (a given position).
    """

    mode: str
    latitude_rad: float = float("nan")
    longitude_rad: float = float("nan")
    altitude_m: float = 0.0
    offset_downrange_m: float = 0.0
    offset_crossrange_m: float = 0.0
    scan_from_m: float = 0.0
    scan_to_m: float = 16000.0
    scan_step_m: float = 2000.0
    drag_dispersion: float = 0.1
    short_of_impact_m: float = float("nan")   # NaN: scanned at plan time


@dataclass(frozen=True)
class MissionConfig:
    """A launch-and-recovery mission (all SI, radians)."""

    name: str
    kind: str
    source: str
    dt_s: float
    meco_s: float
    separation_s: float
    overrun_s: float
    ascent: AscentProfile
    flip_delay_s: float
    flip_rate_radps: float
    flip_end_theta_rad: float  # NaN: automatic (base-first at the ignition altitude)
    boostback: Boostback | None
    recovery: Recovery
    pad: Pad
    gravity_degree: int
    gravity_order: int
    gravity_update_s: float
    landing_vz_max_mps: float
    landing_vxy_max_mps: float
    landing_rxy_max_m: float
    landing_contact_m: float
    #: Where data files named by the mission came from when not beside it (one line each,
    #: e.g. the package's ascent profile used by a copied mission file).
    notes: tuple[str, ...] = ()
    #: Closed loop: after separation the stage is held nose first into the air flow while
    #: it ascends and the flip-over starts at the apogee, where Q is least
    #: (``[flip] closed_loop_hold_to_apogee``; missions without a boostback).
    flip_hold_to_apogee: bool = False

    def replace(self, **changes) -> "MissionConfig":
        """Copy with some fields changed (``dataclasses.replace``)."""
        import dataclasses
        return dataclasses.replace(self, **changes)


_POS = dict(lo=0.0, lo_open=True)
#: Allowed keys of each mission table, with type, range and default (as written in the file).
#: Ranges that depend on another key (separation after MECO, t_f after separation, gravity
#: order <= degree) are checked after reading.
MISSION_SPEC = MappingProxyType({
    "timing": (Field("dt_s", hi=1.0, unit="s", **_POS),
               Field("meco_s", hi=1000.0, unit="s", **_POS),
               Field("separation_s", hi=1000.0, unit="s", **_POS),
               Field("overrun_s", lo=0.0, hi=1000.0, unit="s", default=30.0)),
    "ascent": (Field("profile", kind="string"),),
    "flip": (Field("delay_s", lo=0.0, hi=1000.0, unit="s"),
             Field("rate_deg_s", hi=90.0, unit="deg/s", **_POS),
             Field("end_theta_deg", lo=0.0, hi=270.0, unit="deg (or \"auto\")",
                   default=float("nan")),
             Field("closed_loop_hold_to_apogee", kind="bool", default=False)),
    "boostback": (Field("flip_rate_deg_s", hi=90.0, unit="deg/s", **_POS),
                  Field("theta_deg", lo=0.0, hi=360.0, unit="deg"),
                  Field("psi_deg", lo=-180.0, hi=180.0, unit="deg"),
                  Field("thrust_n", hi=1e8, unit="N", **_POS),
                  Field("duration_s", hi=1000.0, unit="s", **_POS),
                  Field("closed_loop_flip_rate_deg_s", hi=90.0, unit="deg/s",
                        default=float("nan"), **_POS)),
    "recovery": (Field("ignition_altitude_m", hi=200e3, unit="m", **_POS),
                 Field("t_final_s", hi=5000.0, unit="s", **_POS),
                 # CTV gains of Eq. (47); default: the energy-optimal pair (6, -2)
                 Field("k_r", hi=100.0, default=6.0, **_POS),
                 Field("k_v", lo=-100.0, hi=0.0, hi_open=True, default=-2.0),
                 Field("cutoff_before_tf_s", hi=60.0, unit="s", **_POS),
                 Field("guidance_rate_hz", hi=1000.0, unit="Hz", **_POS),
                 Field("terminal_window_s", lo=0.0, hi=100.0, unit="s", default=0.0),
                 Field("terminal_step_s", hi=1.0, unit="s (default: timing.dt_s)",
                       default=None, **_POS),
                 # the recovery law; terminal_law: its former name (same values)
                 Field("guidance", kind="choice", choices=GUIDANCE_LAWS, default=None),
                 Field("terminal_law", kind="choice", choices=GUIDANCE_LAWS, default=None),
                 Field("retro_cone_deg", lo=0.0, hi=180.0, unit="deg", default=0.0)),
    # settings of the convex law, a sub-table of [recovery]; defaults: ConvexSettings
    "recovery.convex": (
        Field("cone_deg", lo=0.0, hi=90.0, lo_open=True, hi_open=True, unit="deg",
              default=ConvexSettings.cone_rad),
        Field("pointing_speed_mps", lo=0.0, hi=1000.0, unit="m/s",
              default=ConvexSettings.pointing_speed_mps),
        Field("glide_slope_deg", lo=0.0, hi=90.0, hi_open=True, unit="deg",
              default=ConvexSettings.glide_slope_rad),
        Field("tilt_max_deg", lo=0.0, hi=90.0, lo_open=True, unit="deg",
              default=ConvexSettings.tilt_max_rad),
        Field("q_max_kpa", hi=1000.0, unit="kPa (absent: no ceiling)", default=None,
              **_POS),
        Field("thrust_plan_fraction", hi=1.0, default=ConvexSettings.thrust_plan_fraction,
              **_POS),
        Field("approach_time_s", hi=1000.0, unit="s", default=ConvexSettings.approach_time_s,
              **_POS),
        Field("approach_speed_mps", lo=0.0, hi=100.0, unit="m/s",
              default=ConvexSettings.approach_speed_mps),
        Field("touchdown_speed_mps", lo=0.0, hi=100.0, unit="m/s",
              default=ConvexSettings.touchdown_speed_mps),
        Field("n_nodes", kind="integer", lo=5, hi=400, default=ConvexSettings.n_nodes),
        Field("solver_tolerance", hi=1.0e-2, hi_open=True,
              default=ConvexSettings.solver_tolerance, **_POS),
        Field("t_flight_min_s", hi=1000.0, unit="s", default=ConvexSettings.t_flight_min_s,
              **_POS),
        Field("t_flight_max_s", hi=1000.0, unit="s", default=ConvexSettings.t_flight_max_s,
              **_POS),
        Field("lift", kind="bool", default=ConvexSettings.lift),
        Field("turn_rate_deg_s", hi=180.0, unit="deg/s",
              default=ConvexSettings.turn_rate_rad_s, **_POS),
        Field("thrust_rate_kn_s", hi=1e5, unit="kN/s",
              default=ConvexSettings.thrust_rate_nps / 1e3, **_POS),
        Field("flare_height_m", lo=0.0, hi=500.0, unit="m",
              default=ConvexSettings.flare_height_m),
        Field("flare_tilt_deg", lo=0.0, hi=25.0, unit="deg",
              default=ConvexSettings.flare_tilt_rad),
        Field("flare_turn_rate_deg_s", hi=180.0, unit="deg/s (absent: the turn rate)",
              default=None, **_POS),
        Field("flare_turn_rate_height_m", lo=0.0, hi=500.0,
              unit="m (absent: flare_height_m)", default=None),
        Field("wind_feedforward_height_m", lo=0.0, hi=5000.0, unit="m (0: off)",
              default=ConvexSettings.wind_feedforward_height_m),
        Field("terminal_gain_floor_s", hi=60.0, unit="s (absent: 2.5 s)", default=None,
              **_POS),
        Field("cone_margin_deg", lo=0.0, hi=90.0, hi_open=True, unit="deg (absent: 3 deg)",
              default=None),
        Field("inversion_prior_plan", kind="bool", default=ConvexSettings.inversion_prior_plan),
        Field("air_relative_q_min_kpa", lo=0.0, hi=1000.0, unit="kPa",
              default=ConvexSettings.air_relative_q_low_pa),
        Field("air_relative_q_full_kpa", lo=0.0, hi=1000.0, unit="kPa (0: no fade)",
              default=ConvexSettings.air_relative_q_high_pa),
        Field("ignition_hold_s", hi=10.0, unit="s", default=ConvexSettings.ignition_hold_s,
              **_POS),
        Field("start_max_iter", kind="integer", lo=1, hi=100,
              default=ConvexSettings.start_max_iter),
        Field("descent_base_first_q_kpa", lo=0.0, hi=1000.0, unit="kPa",
              default=ConvexSettings.descent_base_first_q_pa / 1e3),
        Field("shaper_air_frame_q_kpa", lo=0.0, hi=1000.0, unit="kPa (0: off)",
              default=ConvexSettings.shaper_air_frame_q_pa / 1e3),
        Field("shaper_air_frame_tau_s", lo=0.0, hi=60.0, unit="s (0: the flow as it is)",
              default=ConvexSettings.shaper_air_frame_tau_s),
        Field("trim_feedforward_q_min_kpa", lo=0.0, hi=1000.0, unit="kPa",
              default=ConvexSettings.trim_feedforward_q_low_pa / 1e3),
        Field("trim_feedforward_q_full_kpa", lo=0.0, hi=1000.0, unit="kPa (0: off)",
              default=ConvexSettings.trim_feedforward_q_high_pa / 1e3),
        Field("corridor_height_m", lo=0.0, hi=5000.0, unit="m (0: no corridor)",
              default=ConvexSettings.corridor_height_m),
        Field("corridor_radius_m", lo=0.0, hi=1000.0, unit="m",
              default=ConvexSettings.corridor_radius_m),
        Field("corridor_half_angle_deg", lo=0.0, hi=90.0, hi_open=True, unit="deg",
              default=ConvexSettings.corridor_half_angle_rad),
        Field("corridor_speed_mps", hi=1000.0, unit="m/s (absent: no speed bound)",
              default=None, **_POS)),
    "pad": (Field("mode", kind="choice", choices=("ballistic", "reachable", "fixed")),
            Field("latitude_deg", lo=-90.0, hi=90.0, unit="deg", default=None),
            Field("longitude_deg", lo=-180.0, hi=360.0, unit="deg", default=None),
            Field("altitude_m", lo=-500.0, hi=9000.0, unit="m", default=0.0),
            Field("offset_downrange_m", lo=-1e5, hi=1e5, unit="m", default=0.0),
            Field("offset_crossrange_m", lo=-1e5, hi=1e5, unit="m", default=0.0),
            # mode = "reachable": distances back along the ground track, drag dispersion
            Field("scan_from_m", lo=0.0, hi=1e5, unit="m", default=Pad.scan_from_m),
            Field("scan_to_m", lo=0.0, hi=1e5, unit="m", default=Pad.scan_to_m),
            Field("scan_step_m", lo=10.0, hi=1e5, unit="m", default=Pad.scan_step_m),
            Field("drag_dispersion", lo=0.0, hi=0.5, hi_open=True,
                  default=Pad.drag_dispersion),
            Field("short_of_impact_m", lo=0.0, hi=1e5, unit="m (absent: scanned)",
                  default=Pad.short_of_impact_m)),
    "gravity": (Field("degree", kind="integer", lo=0, hi=120),
                Field("order", kind="integer", lo=0, hi=120),
                Field("update_s", hi=100.0, unit="s", default=1.0, **_POS)),
    "landing": (Field("vz_max_mps", hi=100.0, unit="m/s", **_POS),
                Field("vxy_max_mps", hi=100.0, unit="m/s", **_POS),
                Field("rxy_max_m", hi=1e4, unit="m", **_POS),
                Field("contact_height_m", lo=0.0, hi=5.0, unit="m", default=0.1)),
})
_TOP = (Field("name", kind="string", default=None),
        Field("kind", kind="choice", choices=("drl", "rtls")))


def pad_at_impact_site(mission: "MissionConfig") -> bool:
    """Whether the mission's pad is the stage's un-propelled impact site (moved by the
    ballistic offsets): ``mode = "ballistic"``, or ``"reachable"`` with a CTV law (which
    flies to the impact site itself)."""
    mode = mission.pad.mode
    return mode == "ballistic" or (mode == "reachable" and mission.recovery.guidance != "convex")


def _check_order(src: str, key: str, value: float, bound: float, bound_key: str,
                 allowed: str) -> None:
    """Raise unless ``value > bound``: a range that depends on another key."""
    if not value > bound:
        raise bad_value(src, key, f"value {value:g} is not after {bound_key} = {bound:g}",
                        allowed, value)


def load_ascent_profile(path: Path) -> AscentProfile:
    """Read an ascent reference table (CSV: ``t_s, theta_deg, psi_deg, thrust_n``).

    Raises
    ------
    ConfigError
        Missing file or column, non-finite values, non-increasing time, negative thrust.
    """
    src = str(path)
    need = ["t_s", "theta_deg", "psi_deg", "thrust_n"]
    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline().strip().split(",")
            rows = [line.strip().split(",") for line in fh if line.strip()
                    and not line.startswith("#")]
    except FileNotFoundError:
        raise ConfigError("ascent profile file not found", source=src) from None
    if [h.strip() for h in header] != need:
        raise bad_value(src, "header", f"columns {', '.join(header)}", ", ".join(need),
                        header)
    try:
        arr = np.array([[float(c) for c in r] for r in rows], dtype=float)
    except ValueError as exc:
        raise bad_value(src, None, f"non-numeric value ({exc})", "numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 4 or arr.shape[0] < 2:
        raise bad_value(src, None, f"{len(rows)} rows, not all of 4 values",
                        "at least two complete rows of 4 values")
    if not np.all(np.isfinite(arr)):
        i, j = (int(x) for x in np.argwhere(~np.isfinite(arr))[0])
        raise bad_value(src, need[j], f"value {arr[i, j]!r} in data row {i + 1} is not "
                        "finite", "finite numbers", float(arr[i, j]))
    if np.any(np.diff(arr[:, 0]) <= 0):
        i = int(np.argmax(np.diff(arr[:, 0]) <= 0)) + 1
        raise bad_value(src, "t_s", f"value {arr[i, 0]:g} in data row {i + 1} does not "
                        "increase", "strictly increasing times", float(arr[i, 0]))
    if np.any(arr[:, 3] < 0):
        raise bad_value(src, "thrust_n", f"value {arr[:, 3].min():g} is negative", ">= 0 N",
                        float(arr[:, 3].min()))
    return AscentProfile(arr[:, 0], np.radians(arr[:, 1]), np.radians(arr[:, 2]), arr[:, 3],
                         source=src)


def _mission_path(name_or_path) -> Path:
    p = Path(str(name_or_path))
    if p.suffix == ".toml" or p.exists():
        return p
    if str(name_or_path) not in MISSIONS:
        raise ConfigError(f"unknown mission '{name_or_path}'; allowed: {', '.join(MISSIONS)} "
                          "or a mission TOML file", key="--mission", value=name_or_path)
    return Path(str(resources.files("rlvstab") / "data" / "missions" / f"{name_or_path}.toml"))


def load_mission(name_or_path="drl") -> MissionConfig:
    """Load and validate a mission definition.

    Parameters
    ----------
    name_or_path : str or path
        ``'drl'``, ``'rtls'`` or the path of a mission TOML file.

    Returns
    -------
    MissionConfig
    """
    path = _mission_path(name_or_path)
    src = str(path)
    doc = load_toml(path, "mission file")
    sections = [sec for sec in MISSION_SPEC if "." not in sec]
    check_keys(doc, [f.key for f in _TOP] + sections, src)
    top = read_section(doc, "", _TOP, src)
    kind = top["kind"]
    flip_doc = table(doc, "flip", src, needs="delay_s, rate_deg_s") or {}
    auto = flip_doc.get("end_theta_deg") == "auto"
    if auto:
        doc = dict(doc, flip={k: x for k, x in flip_doc.items() if k != "end_theta_deg"})
    v = {sec: read_section(doc, sec, MISSION_SPEC[sec], src, subtables=_SUBTABLES.get(sec, ()))
         for sec in sections if sec != "boostback" or "boostback" in doc or kind == "rtls"}
    tim, rec, pad_t, grav = v["timing"], v["recovery"], v["pad"], v["gravity"]
    rec = _recovery_law(rec, doc, src)
    sep = tim["separation_s"]
    if sep < tim["meco_s"]:
        raise bad_value(src, "timing.separation_s", f"value {sep:g} is before meco_s = "
                        f"{tim['meco_s']:g}", f"[{tim['meco_s']:g}, 1000] s", sep)
    _check_order(src, "recovery.t_final_s", rec["t_final_s"], sep, "timing.separation_s",
                 f"({sep:g}, 5000] s (after separation)")
    if grav["order"] > grav["degree"]:
        raise bad_value(src, "gravity.order", f"value {grav['order']} exceeds degree = "
                        f"{grav['degree']}", f"an integer in [0, {grav['degree']}]",
                        grav["order"])
    prof_path, notes = _data_file(path, v["ascent"]["profile"], "ascent.profile")
    ascent = load_ascent_profile(prof_path)
    if ascent.time_s[-1] < tim["meco_s"]:
        raise bad_value(str(prof_path), "t_s", f"the profile ends at {ascent.time_s[-1]:g} "
                        f"s, before MECO ({tim['meco_s']:g} s)", "a profile up to MECO",
                        float(ascent.time_s[-1]))
    if rec["terminal_step_s"] is None:
        rec = dict(rec, terminal_step_s=tim["dt_s"])
    flip, land = v["flip"], v["landing"]
    return MissionConfig(
        name=top["name"] or kind, kind=kind, source=src, dt_s=tim["dt_s"],
        meco_s=tim["meco_s"], separation_s=sep, overrun_s=tim["overrun_s"], ascent=ascent,
        flip_delay_s=flip["delay_s"], flip_rate_radps=flip["rate_rad_s"],
        flip_end_theta_rad=float("nan") if auto else flip["end_theta_rad"],
        boostback=_boostback(v.get("boostback")), recovery=Recovery(**rec),
        pad=_pad(pad_t, src), gravity_degree=grav["degree"], gravity_order=grav["order"],
        gravity_update_s=grav["update_s"],
        landing_vz_max_mps=land["vz_max_mps"], landing_vxy_max_mps=land["vxy_max_mps"],
        landing_rxy_max_m=land["rxy_max_m"], landing_contact_m=land["contact_height_m"],
        notes=notes, flip_hold_to_apogee=bool(flip["closed_loop_hold_to_apogee"]))


#: Sub-tables of a mission table, read on their own (``[recovery.convex]``).
_SUBTABLES = {"recovery": ("convex",)}


def _recovery_law(rec: dict, doc: Mapping, src: str) -> dict:
    """``[recovery]`` with the law resolved (``guidance`` or its alias ``terminal_law``)
    and the ``[recovery.convex]`` settings read.

    Raises
    ------
    ConfigError
        ``guidance`` and ``terminal_law`` both given and different; a time-of-flight
        search range that is empty.
    """
    rec = dict(rec)
    law, alias = rec.pop("guidance"), rec.pop("terminal_law")
    if law is not None and alias is not None and law != alias:
        raise bad_value(src, "recovery.terminal_law", f"{alias!r} differs from "
                        f"recovery.guidance = {law!r} (terminal_law is its former name)",
                        f"the same law as recovery.guidance ({law}) or no terminal_law",
                        alias)
    rec["guidance"] = law or alias or DEFAULT_GUIDANCE
    c = read_section(doc.get("recovery", {}), "recovery.convex", MISSION_SPEC["recovery.convex"],
                     src, required=False)
    if not c["t_flight_min_s"] < c["t_flight_max_s"]:
        raise bad_value(src, "recovery.convex.t_flight_max_s", f"value "
                        f"{c['t_flight_max_s']:g} is not above t_flight_min_s = "
                        f"{c['t_flight_min_s']:g}", f"({c['t_flight_min_s']:g}, 1000] s",
                        c["t_flight_max_s"])
    if not c["touchdown_speed_mps"] <= c["approach_speed_mps"]:
        raise bad_value(src, "recovery.convex.touchdown_speed_mps", f"value "
                        f"{c['touchdown_speed_mps']:g} exceeds approach_speed_mps = "
                        f"{c['approach_speed_mps']:g}",
                        f"[0, {c['approach_speed_mps']:g}] m/s", c["touchdown_speed_mps"])
    if c["cone_margin_rad"] is not None and not c["cone_margin_rad"] < c["cone_rad"]:
        raise bad_value(src, "recovery.convex.cone_margin_deg", f"value "
                        f"{math.degrees(c['cone_margin_rad']):g} is not below cone_deg = "
                        f"{math.degrees(c['cone_rad']):g}",
                        f"[0, {math.degrees(c['cone_rad']):g}) deg",
                        math.degrees(c["cone_margin_rad"]))
    q_low_kpa, q_high_kpa = c.pop("air_relative_q_min_kpa"), c.pop("air_relative_q_full_kpa")
    check_fade(src, "recovery.convex.air_relative_q_min_kpa", q_low_kpa,
               "recovery.convex.air_relative_q_full_kpa", q_high_kpa, 1000.0, "kPa")
    c["air_relative_q_low_pa"], c["air_relative_q_high_pa"] = 1e3 * q_low_kpa, 1e3 * q_high_kpa
    c["descent_base_first_q_pa"] = 1e3 * c.pop("descent_base_first_q_kpa")
    c["shaper_air_frame_q_pa"] = 1e3 * c.pop("shaper_air_frame_q_kpa")
    ff_low, ff_high = c.pop("trim_feedforward_q_min_kpa"), c.pop("trim_feedforward_q_full_kpa")
    check_fade(src, "recovery.convex.trim_feedforward_q_min_kpa", ff_low,
               "recovery.convex.trim_feedforward_q_full_kpa", ff_high, 1000.0, "kPa", "off")
    c["trim_feedforward_q_low_pa"], c["trim_feedforward_q_high_pa"] = 1e3 * ff_low, 1e3 * ff_high
    q_kpa = c.pop("q_max_kpa")
    c["q_max_pa"] = math.inf if q_kpa is None else 1e3 * q_kpa
    c["thrust_rate_nps"] = 1e3 * c.pop("thrust_rate_kn_s")
    if c["flare_turn_rate_rad_s"] is None:
        c["flare_turn_rate_rad_s"] = math.inf
    if c["corridor_speed_mps"] is None:
        c["corridor_speed_mps"] = math.inf
    rec["convex"] = ConvexSettings(**c)
    return rec


def _data_file(mission_path: Path, name: str, key: str) -> tuple[Path, tuple[str, ...]]:
    """The data file ``name`` of a mission file and a note on where it was found.

    A relative ``name`` is taken beside the mission file.  If it is not there (a copy of a
    packaged mission in another folder), the same relative path from the package's
    ``data/missions`` folder is used when that file exists, and the note says so.

    Raises
    ------
    ConfigError
        Neither file exists (the message says how to fix it).
    """
    beside = (mission_path.parent / name).resolve()
    if Path(name).is_absolute() or beside.exists():
        return beside, ()
    packaged = (Path(str(resources.files("rlvstab") / "data" / "missions")) / name).resolve()
    if packaged.exists():
        return packaged, (f"{key} = {name!r} is not beside {mission_path}: the package's "
                          f"{packaged} is used",)
    raise ConfigError(f"file {name!r} not found beside the mission file ({beside}) nor in "
                      "the package data; copy it beside the mission file or give an "
                      "absolute path", source=str(mission_path), key=key, value=name)


def _boostback(b: dict | None) -> Boostback | None:
    """The RTLS boostback of the validated ``[boostback]`` table (SI)."""
    if b is None:
        return None
    return Boostback(flip_rate_radps=b["flip_rate_rad_s"], theta_rad=b["theta_rad"],
                     psi_rad=b["psi_rad"], thrust_n=b["thrust_n"], duration_s=b["duration_s"],
                     closed_loop_flip_rate_radps=b["closed_loop_flip_rate_rad_s"])


def _pad(p: dict, src: str) -> Pad:
    """The recovery pad of the validated ``[pad]`` table (SI)."""
    if p["mode"] == "ballistic":
        return Pad("ballistic", offset_downrange_m=p["offset_downrange_m"],
                   offset_crossrange_m=p["offset_crossrange_m"])
    if p["mode"] == "reachable":
        if not p["scan_from_m"] + p["scan_step_m"] <= p["scan_to_m"]:
            raise bad_value(src, "pad.scan_to_m", f"value {p['scan_to_m']:g} leaves no step "
                            f"after scan_from_m = {p['scan_from_m']:g}",
                            f"[{p['scan_from_m'] + p['scan_step_m']:g}, 100000] m",
                            p["scan_to_m"])
        return Pad("reachable", scan_from_m=p["scan_from_m"], scan_to_m=p["scan_to_m"],
                   scan_step_m=p["scan_step_m"], drag_dispersion=p["drag_dispersion"],
                   short_of_impact_m=p["short_of_impact_m"])
    for k in ("latitude_rad", "longitude_rad"):
        if p[k] is None:
            key = k.replace("_rad", "_deg")
            raise bad_value(src, f"pad.{key}", f"missing key {key!r} of a fixed pad",
                            "a number in degrees")
    return Pad("fixed", p["latitude_rad"], p["longitude_rad"], p["altitude_m"])
