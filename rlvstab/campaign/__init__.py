"""Monte-Carlo campaigns: definition, seeding, run store, execution backends, statistics.

Sits above :mod:`rlvstab.analysis` and below :mod:`rlvstab.studies`.  Modules:
:mod:`~rlvstab.campaign.definition` (the campaign and its file),
:mod:`~rlvstab.campaign.seeding` (the inputs of run ``k``),
:mod:`~rlvstab.campaign.store` (``campaign.json``, ``runs.jsonl``, the directory lock),
:mod:`~rlvstab.campaign.backends` (worker side, process pool, Dask, signals),
:mod:`~rlvstab.campaign.driver` (:func:`run_campaign`),
:mod:`~rlvstab.campaign.run` (the mission physics of one run),
:mod:`~rlvstab.campaign.stats` (statistics of the runs),
:mod:`~rlvstab.campaign.report_data` (the report's campaign).
"""

from rlvstab.campaign.definition import (
    ATTITUDES, DISTRIBUTIONS, KNOWN_DISPERSIONS, MISSIONS, WIND_LEVELS, Campaign, Dispersion,
    load_campaign,
)
from rlvstab.campaign.driver import CampaignResult, run_campaign
from rlvstab.campaign.seeding import run_inputs
from rlvstab.campaign.store import CAMPAIGN_FILE, RUNS_FILE, SUMMARY_FILE, load_runs, read_runs

__all__ = ["run_campaign", "load_campaign", "Campaign", "Dispersion", "CampaignResult",
           "run_inputs", "load_runs", "read_runs", "MISSIONS", "ATTITUDES", "WIND_LEVELS",
           "DISTRIBUTIONS", "KNOWN_DISPERSIONS", "RUNS_FILE", "CAMPAIGN_FILE", "SUMMARY_FILE"]
