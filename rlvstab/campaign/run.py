"""One Monte-Carlo run of a mission: the physics behind ``rlvstab montecarlo``.

Implements the ``run_one(inputs) -> dict`` contract of :mod:`rlvstab.campaign.driver`:
applies the sampled dispersions to the vehicle, flies the mission with the run's gust seed
and returns the indicators, the touchdown state and a down-sampled landing trajectory in
the recovery-pad frame.

The recovery pad, the end pitch of the flip-over and (closed loop) the gain schedule are
planned before launch, on the *nominal* vehicle: :meth:`MissionRun.prepare` loads the
vehicle and mission files once per campaign, computes that plan once and hands it to every
run explicitly, so a dispersion moves the touchdown, not the pad.  The closed-loop gain
schedule is designed by :mod:`rlvstab.studies.schedules` (a layer above) and given to
:meth:`MissionRun.prepare`.  A dispersed vehicle gets
its own ``input_hash`` (:func:`apply_dispersions`), so nothing keyed on it can mix up two
runs: a run gives the same result whichever runs the process flew before.

Dispersions ``mu_alpha_scale`` and ``mu_f_scale`` scale the aerodynamic and fin moments;
under perfect attitude control all moments are cancelled (Sec. V.A), so they do not act
there (they are recorded); the closed loop does not apply them yet and refuses them.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, NamedTuple

import numpy as np

from rlvstab.errors import ConfigError

__all__ = ["MissionRun", "CampaignInputs", "load_inputs", "check_dispersions",
           "apply_dispersions", "montecarlo_run", "NOT_IN_CLOSED_LOOP"]

#: Dispersions the closed loop does not apply (yet).
NOT_IN_CLOSED_LOOP = ("mu_alpha_scale", "mu_f_scale")


def apply_dispersions(vehicle, dispersions: Mapping[str, float] | None):
    """Vehicle with the sampled parameter values.

    Parameters
    ----------
    vehicle : Vehicle
        The nominal vehicle.
    dispersions : mapping
        ``{name: value}`` of the campaign's active dispersions.

    Returns
    -------
    Vehicle
        The nominal vehicle itself when nothing it carries changes; else a copy with the
        changed parameters and a new ``input_hash`` (sha256 of the nominal hash and the
        values), so that it never shares the nominal's identity.
    """
    d = {k: float(v) for k, v in (dispersions or {}).items()}
    tanks, dry, engine = vehicle.tanks, vehicle.dry, vehicle.engine
    if "propellant_mass_scale" in d:
        k = d["propellant_mass_scale"]
        tanks = dataclasses.replace(tanks, fuel_mass_kg=tanks.fuel_mass_kg * k,
                                    oxidizer_mass_kg=tanks.oxidizer_mass_kg * k)
    if "dry_mass_kg" in d:
        dry = dataclasses.replace(dry, mass_kg=d["dry_mass_kg"])
    if "dry_cg_m" in d:
        dry = dataclasses.replace(dry, cg_height_m=d["dry_cg_m"])
    if "isp_s" in d:
        engine = dataclasses.replace(engine, isp_s=d["isp_s"])
    if (tanks, dry, engine) == (vehicle.tanks, vehicle.dry, vehicle.engine):
        return vehicle
    changed = {k: v.hex() for k, v in sorted(d.items()) if k not in NOT_IN_CLOSED_LOOP}
    digest = hashlib.sha256(f"{vehicle.input_hash}|dispersed|{json.dumps(changed)}".encode())
    return dataclasses.replace(vehicle, tanks=tanks, dry=dry, engine=engine,
                               input_hash=digest.hexdigest())


def _file_hash(*paths) -> str:
    """sha256 (hex) of the files' bytes, in order (a missing file counts as empty)."""
    h = hashlib.sha256()
    for p in paths:
        try:
            h.update(Path(p).read_bytes())
        except OSError:
            pass
        h.update(b"\0")
    return h.hexdigest()


class CampaignInputs(NamedTuple):
    """The files a campaign flies, loaded and validated (:func:`load_inputs`)."""

    vehicle: Any
    mission: Any


def check_dispersions(campaign, attitude: str | None = None) -> None:
    """Raise ConfigError for an active dispersion the attitude mode does not apply."""
    if (attitude or campaign.attitude) != "closed-loop":
        return
    for d in campaign.dispersions:
        if d.active and d.name in NOT_IN_CLOSED_LOOP:
            raise ConfigError(f"the closed loop does not apply the dispersion "
                              f"{d.name!r} yet; allowed: sigma = 0",
                              key=f"dispersions.{d.name}.sigma", value=d.sigma)


def load_inputs(campaign) -> CampaignInputs:
    """Load and validate everything a campaign's runs read, before any run starts.

    The vehicle file (``campaign.vehicle_path``, default the embedded booster) and the
    mission files of ``campaign.mission``; the dispersions are checked against the
    attitude mode.  :meth:`MissionRun.prepare` takes the result, so nothing is parsed
    twice.

    Raises
    ------
    ConfigError
        An invalid vehicle or mission file (naming the file, key and value), or a
        dispersion the closed loop does not apply.
    """
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions.config import load_mission
    from rlvstab.missions.laws import with_guidance
    vehicle = load_vehicle(campaign.vehicle_path)
    mission = with_guidance(load_mission(campaign.mission), campaign.guidance, "guidance")
    check_dispersions(campaign)
    return CampaignInputs(vehicle, mission)


@dataclass(frozen=True)
class MissionRun:
    """The physics of a campaign's runs, with its inputs loaded and planned once.

    A picklable callable ``run(inputs) -> dict`` (the ``run_one`` contract of
    :mod:`rlvstab.campaign.driver`); the worker processes receive it loaded, so the
    vehicle, mission and ascent files are parsed once per campaign.

    Parameters
    ----------
    vehicle : Vehicle
        The nominal vehicle (dispersions are applied to it per run).
    mission : MissionConfig
        The mission flown, its flip-over end pitch fixed to the nominal plan's.
    attitude : {'perfect', 'closed-loop'}
    plan : RecoveryPlan
        Recovery pad (fixed position) and flip-over end pitch planned on the nominal
        vehicle (:func:`rlvstab.missions.runner.recovery_pad`).
    schedule : GainSchedule or None
        Closed loop: the gain schedule designed on the nominal vehicle.
    model : mapping
        Fingerprint of the physics inputs (``model`` of each record).
    memo : object, optional
        Memo of the planning the runs share (``get(kind, key_parts, compute)``): the
        convex law's first plan from the nominal re-ignition state, filled by
        :meth:`prepare` with one nominal flight and pickled to the workers with the rest.
    """

    vehicle: Any
    mission: Any
    attitude: str
    plan: Any
    schedule: Any = None
    model: Mapping = dataclasses.field(default_factory=dict)
    memo: Any = None

    @classmethod
    def prepare(cls, campaign=None, *, vehicle=None, mission=None,
                attitude: str | None = None, schedule=None,
                design_schedule=None, memo=None) -> "MissionRun":
        """Load the inputs and plan the nominal mission (pad, flip-over, schedule) once.

        Parameters
        ----------
        campaign : Campaign, optional
            Gives the vehicle file, mission and attitude (unless given below).
        vehicle : Vehicle, optional
            Loaded nominal vehicle (default: ``campaign.vehicle_path`` or the embedded one).
        mission : str or MissionConfig, optional
            Default: ``campaign.mission``.
        attitude : {'perfect', 'closed-loop'}, optional
            Default: ``campaign.attitude``.
        schedule : GainSchedule, optional
            Closed loop (required): the gain schedule designed on the nominal vehicle, e.g.
            ``rlvstab.studies.schedules.iterated_schedule(vehicle, mission)[0]`` (the
            design is a study, a layer above the campaign).
        design_schedule : callable, optional
            ``design_schedule(vehicle, mission) -> GainSchedule``, called for a closed loop
            given no ``schedule``.
        memo : object, optional
            Planning memo of the runs (see the class); with a convex recovery law the
            nominal mission is flown once here to fill it (either attitude mode).

        Raises
        ------
        ConfigError
            A dispersion the attitude mode does not apply, a closed loop without its
            schedule, or invalid vehicle/mission files.
        """
        from rlvstab.config.loader import load_vehicle
        from rlvstab.missions.config import MissionConfig, load_mission
        if attitude is None:
            attitude = campaign.attitude if campaign is not None else "perfect"
        if vehicle is None:
            vehicle = load_vehicle(campaign.vehicle_path if campaign is not None else None)
        if mission is None:
            mission = campaign.mission if campaign is not None else "drl"
        if not isinstance(mission, MissionConfig):
            mission = load_mission(mission)
        if campaign is not None:
            from rlvstab.missions.laws import with_guidance
            mission = with_guidance(mission, campaign.guidance, "guidance")
            check_dispersions(campaign, attitude)
        if attitude == "closed-loop" and schedule is None and design_schedule is not None:
            schedule = design_schedule(vehicle, mission)
        if attitude == "closed-loop" and schedule is None:
            raise ConfigError("a closed-loop campaign needs the nominal gain schedule; "
                              "allowed: MissionRun.prepare(..., schedule=...) (designed by "
                              "rlvstab.studies.schedules)", key="attitude", value=attitude)
        plan = _nominal_plan(vehicle, mission, attitude, schedule)
        model = {"vehicle_input_hash": vehicle.input_hash,
                 "mission_hash": _file_hash(mission.source, mission.ascent.source)[:16]}
        run = cls(vehicle=vehicle,
                  mission=mission.replace(flip_end_theta_rad=plan.flip_end_theta_rad),
                  attitude=attitude, plan=plan, schedule=schedule, model=model, memo=memo)
        if memo is not None and getattr(mission.recovery, "guidance", None) == "convex":
            run.fly(None, "none", 0)      # the first plan, once, before the workers start
        return run

    def fly(self, dispersions: Mapping[str, float] | None, wind: str, seed: int):
        """Fly the mission with these dispersions; return the ``MissionResult``."""
        vehicle = apply_dispersions(self.vehicle, dispersions)
        if self.attitude == "closed-loop":
            from rlvstab.missions.closed_loop import simulate_closed_loop
            return simulate_closed_loop(vehicle=vehicle, mission=self.mission, wind=wind,
                                        seed=seed, schedule=self.schedule, plan=self.plan,
                                        store=self.memo)
        from rlvstab.missions.runner import simulate_mission
        return simulate_mission(vehicle, self.mission, wind=wind, seed=seed, plan=self.plan,
                                store=self.memo)

    def __call__(self, inputs: Mapping) -> dict:
        """One campaign run (``run_one`` contract)."""
        for key, have in (("mission", self.mission.kind), ("attitude", self.attitude)):
            if inputs.get(key, have) != have:
                raise ConfigError(f"the run asks for {key} {inputs[key]!r}; allowed: "
                                  f"{have!r} (the one prepared)", key=key, value=inputs[key])
        res = self.fly(inputs.get("dispersions"), inputs["wind"], int(inputs["wind_seed"]))
        return dict(run_output(res), model=dict(self.model))


def _nominal_plan(vehicle, mission, attitude: str, schedule):
    """The :class:`~rlvstab.missions.runner.RecoveryPlan` of the nominal vehicle.

    Perfect attitude: :func:`rlvstab.missions.runner.recovery_pad`.  Closed loop: for a
    pad placed from the un-propelled flight (``ballistic``, or the convex law's
    ``reachable`` pad back along that ground track), where the attitude-controlled stage
    comes down without the recovery burn with ``schedule``, as the closed loop places it by
    default (:func:`rlvstab.missions.closed_loop.closed_loop_ballistic_pad`); its
    re-ignition state is the convex law's nominal start.
    """
    from rlvstab.missions.runner import recovery_pad
    plan = recovery_pad(vehicle, mission)
    if attitude != "closed-loop" or mission.pad.mode == "fixed":
        return plan
    from rlvstab.missions import closed_loop as cl
    alloc = cl._allocation_config(vehicle, None)
    pad, bal = cl.closed_loop_ballistic_pad(vehicle, mission, plan.flip_end_theta_rad,
                                            schedule, alloc)
    return plan._replace(pad=pad, ballistic=bal)


def run_output(res) -> dict:
    """The ``run_one`` output of a ``MissionResult``: landed, indicators, touchdown state
    and the landing trajectory (from 10 s before re-ignition, at most 200 points) in the
    recovery-pad frame."""
    tr = res.trajectory
    t = tr.time_s
    t_rec = res.indicators["events"].get("reignition_s") or t[0]
    sel = np.nonzero(t >= t_rec - 10.0)[0]
    if sel.size > 200:
        sel = sel[np.unique(np.linspace(0, sel.size - 1, 200).round().astype(int))]
    x, y, z = tr["r_r_x_m"], tr["r_r_y_m"], tr["r_r_z_m"]
    return {
        "landed": bool(res.indicators["landed"]),
        "outcome": res.meta.get("outcome"),
        "indicators": res.indicators,
        "touchdown": {"r_xy_m": [float(x[-1]), float(y[-1])],
                      "v_z_mps": float(abs(tr["v_r_z_mps"][-1])),
                      "v_xy_mps": float(np.hypot(tr["v_r_x_mps"][-1], tr["v_r_y_mps"][-1]))},
        "trajectory": {"t_s": t[sel].tolist(), "x_m": x[sel].tolist(), "y_m": y[sel].tolist(),
                       "z_m": z[sel].tolist()},
    }


def montecarlo_run(inputs: Mapping) -> dict:
    """One perfect-attitude run from its inputs alone (loads and plans per call;
    ``run_one=None`` in :func:`rlvstab.campaign.run_campaign` does that once per campaign
    instead)."""
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions.config import load_mission
    from rlvstab.missions.laws import with_guidance
    mission = with_guidance(load_mission(inputs["mission"]), inputs.get("guidance"), "guidance")
    run = MissionRun.prepare(vehicle=load_vehicle(inputs.get("vehicle_path")),
                             mission=mission,
                             attitude=inputs.get("attitude", "perfect"))
    return run(inputs)
