"""The campaign of the stability report (``rlvstab report --mc-runs N``)."""

from __future__ import annotations

from pathlib import Path

from rlvstab.campaign.definition import Campaign
from rlvstab.campaign.driver import run_campaign
from rlvstab.campaign.store import CAMPAIGN_FILE
from rlvstab.config.loader import default_vehicle_path

__all__ = ["report_data"]


def report_data(vehicle=None, runs: int = 1000, mission: str = "drl", wind: str = "severe",
                seed: int = 1, out_dir=None, workers: int | None = None, run_one=None,
                progress: bool = True, parent_dir=None, guidance: str | None = None) -> dict:
    """Campaign for the stability report (``rlvstab report --mc-runs N``).

    Runs (or resumes) the campaign in ``out_dir`` (default
    ``<parent_dir>/montecarlo-<definition hash[:12]>``, ``parent_dir`` defaulting to
    ``reports``, so that the same campaign is never flown twice) and returns
    ``{"summary", "runs", "out_dir"}``: the summary of :func:`run_campaign` and the run
    records sorted by index, each with a ``landing`` view of its trajectory
    ``{"t_s", "r_r_x_m", "r_r_y_m", "altitude_m"}`` (recovery-pad frame; altitude is the
    height above the pad).

    Parameters
    ----------
    vehicle : Vehicle, optional
        Its ``source`` file is passed to the runs (None or the embedded booster: default).
    guidance : str, optional
        Recovery guidance law overriding the mission file's (``report --guidance``).
    """
    vehicle_path = None
    src = getattr(vehicle, "source", None)
    if src:
        if Path(src).resolve() != default_vehicle_path().resolve():
            vehicle_path = str(Path(src).resolve())
    camp = Campaign(mission=mission, attitude="perfect", wind=wind, runs=runs, seed=seed,
                    vehicle_path=vehicle_path, guidance=guidance)
    parent = Path(parent_dir) if parent_dir else Path("reports")
    out = Path(out_dir) if out_dir else parent / f"montecarlo-{camp.definition_hash()[:12]}"
    res = run_campaign(camp, run_one, out, workers=workers,
                       resume=(out / CAMPAIGN_FILE).exists(), progress=progress,
                       lock_timeout_s=600.0)
    recs = []
    for r in res.records:
        tr = r.get("trajectory") or {}
        recs.append(dict(r, landing={"t_s": tr.get("t_s", []), "r_r_x_m": tr.get("x_m", []),
                                     "r_r_y_m": tr.get("y_m", []),
                                     "altitude_m": tr.get("z_m", [])}))
    return {"summary": res.summary, "runs": recs, "out_dir": str(out)}
