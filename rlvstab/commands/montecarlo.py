"""``rlvstab montecarlo``: seeded, parallel, resumable Monte-Carlo campaign (Fig. 12)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

NAME = "montecarlo"
HELP = "Monte-Carlo wind campaign: runs.jsonl, summary.json and the figures of Fig. 12"
DESCRIPTION = (
    "Fly a Monte-Carlo campaign of a mission (default: 1000 DRL runs, perfect attitude, "
    "severe Dryden wind) on all local cores or a Dask cluster.  Each run streams one JSON "
    "line to OUT/runs.jsonl as it ends; --resume continues an interrupted campaign "
    "(interrupted by Ctrl-C, SIGTERM or a kill) from the definition stored in OUT.  Every "
    "input and OUT are checked before anything runs or is written.  "
    "Writes OUT/campaign.json, OUT/runs.jsonl, OUT/summary.json and the figures "
    "(PNG and SVG).  Flags override the campaign file (default: the packaged "
    "data/campaigns/default.toml).")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from rlvstab.cli import add_vehicle_argument
    from rlvstab.campaign.definition import ATTITUDES, MISSIONS, WIND_LEVELS

    parser.add_argument("--campaign", metavar="FILE", default=None,
                        help="campaign TOML (default: the packaged default.toml)")
    parser.add_argument("--runs", type=int, default=None, metavar="N",
                        help="number of runs (default from the campaign file: 1000)")
    parser.add_argument("--mission", default=None, metavar="|".join(MISSIONS),
                        help="mission (default drl)")
    parser.add_argument("--attitude", default=None, metavar="|".join(ATTITUDES),
                        help="attitude mode (default perfect)")
    parser.add_argument("--wind", default=None, metavar="|".join(WIND_LEVELS),
                        help="Dryden wind level (default severe)")
    parser.add_argument("--seed", type=int, default=None, metavar="N",
                        help="master seed (default 1)")
    parser.add_argument("--threshold-speed", type=float, default=None, metavar="MPS",
                        dest="threshold_speed", help="touchdown speed threshold, m/s (default 3.5)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="local worker processes (default: all cores; 1 = serial)")
    parser.add_argument("--scheduler", default=None, metavar="ADDR",
                        help="Dask scheduler address, e.g. tcp://host:8786 (runs on the cluster)")
    parser.add_argument("--scheduler-timeout", type=float, default=5.0, metavar="S",
                        dest="scheduler_timeout",
                        help="scheduler connection timeout, s (default 5)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="output directory "
                             "(default reports/montecarlo-MISSION-WIND-seedSEED-Nruns)")
    parser.add_argument("--resume", action="store_true",
                        help="continue the campaign found in --out (its stored definition; "
                             "flags given must agree with it)")
    parser.add_argument("--retry-failed", action="store_true", dest="retry_failed",
                        help="with --resume: run again the runs recorded with an error")
    parser.add_argument("--no-figures", action="store_true", dest="no_figures",
                        help="do not draw the figures")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    from rlvstab.commands.common import add_guidance_argument
    add_guidance_argument(parser)
    parser.add_argument("--run-function", default=None, metavar="MODULE:FUNC", dest="run_function",
                        help="physics of one run (default: the mission, its files loaded once)")
    add_vehicle_argument(parser)


def _fmt(x, spec=".3g", unit=""):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:{spec}}{unit}"


def _nominal_schedule(vehicle, mission, store=None):
    """The closed loop's gain schedule of a campaign (the iterated design, Sec. IV.A),
    memoised in ``store``."""
    from rlvstab.studies.schedules import iterated_schedule
    return iterated_schedule(vehicle, mission, store=store)[0]


def _campaign(args):
    """The campaign of the flags, and its output folder; with ``--resume`` and no
    ``--campaign`` file, the definition stored in the folder, the flags overriding it."""
    from rlvstab.campaign import load_campaign
    from rlvstab.campaign.store import stored_campaign
    from rlvstab.commands.outputs import check_output_path
    from rlvstab.errors import ConfigError

    vehicle = None
    if args.vehicle is not None:
        vp = Path(args.vehicle)
        if not vp.is_file():
            raise ConfigError("vehicle file not found", source="--vehicle", value=args.vehicle)
        vehicle = str(vp.resolve())
    overrides = {"runs": (args.runs, "--runs"), "mission": (args.mission, "--mission"),
                 "attitude": (args.attitude, "--attitude"), "wind": (args.wind, "--wind"),
                 "seed": (args.seed, "--seed"),
                 "threshold_speed_mps": (args.threshold_speed, "--threshold-speed"),
                 "vehicle_path": (vehicle, "--vehicle"),
                 "guidance": (args.guidance, "--guidance")}
    campaign = load_campaign(args.campaign, overrides)
    out = Path(args.out) if args.out else Path(
        "reports", f"montecarlo-{campaign.mission}-{campaign.wind}-seed{campaign.seed}"
                   f"-{campaign.runs}runs")
    check_output_path(out, "--out", kind="dir")
    if args.resume:
        stored = stored_campaign(out, "--resume")
        if args.campaign is None:
            campaign = load_campaign(None, overrides, base=stored)
    return campaign, out


def _check_flags(args) -> None:
    from rlvstab.errors import ConfigError
    if args.scheduler_timeout <= 0:
        raise ConfigError("must be > 0 s", source="--scheduler-timeout",
                          value=args.scheduler_timeout)
    if args.retry_failed and not args.resume:
        raise ConfigError("retrying failed runs needs --resume", source="--retry-failed")


def run(args) -> int:
    """Entry point.  The nominal mission's expensive set-up (the recovery pad, the convex
    law's t_f search and first plan, the closed loop's iterated gain schedule) goes through
    a :class:`~rlvstab.studies.store.Store` on the disk cache (``$RLVSTAB_CACHE``, as for
    ``simulate`` and ``report``; ``RLVSTAB_CACHE=off``: computed every time): a campaign
    after a ``simulate`` or another campaign of the same inputs reads it."""
    import functools

    from rlvstab.cache import DiskCache
    from rlvstab.campaign import run_campaign
    from rlvstab.campaign.backends import Terminated
    from rlvstab.campaign.run import load_inputs
    from rlvstab.missions.laws import guidance_of
    from rlvstab.studies.store import Store

    _check_flags(args)
    campaign, out = _campaign(args)
    inputs = load_inputs(campaign)  # every input file validated before anything is written
    memo = Store(disk=DiskCache.from_env())
    try:
        result = run_campaign(campaign, args.run_function, out, workers=args.workers,
                              scheduler=args.scheduler, resume=args.resume,
                              progress=not args.quiet,
                              scheduler_timeout_s=args.scheduler_timeout,
                              retry_failed=args.retry_failed,
                              design_schedule=functools.partial(_nominal_schedule,
                                                                store=memo),
                              inputs=inputs, memo=memo)
    except Terminated:
        print("rlvstab montecarlo: terminated (SIGTERM); continue with --resume",
              file=sys.stderr)
        return 143
    s = result.summary
    figures = []
    if not args.no_figures:
        from rlvstab.reporting.figures.montecarlo import save_campaign_figures
        figures = save_campaign_figures(result.records, s, out)
    ci = s["landed_fraction_ci"]

    def pct(x, spec=".1f"):
        return _fmt(None if x is None else 100.0 * x, spec)

    thr = s["threshold_speed_mps"]
    above = f"{pct(s['touchdown_speed_above_threshold_fraction'], '.2f')} % above {thr:g} m/s"
    if thr != 3.5:
        above += f", {pct(s['touchdown_speed_above_3p5_fraction'], '.2f')} % above 3.5 m/s"
    guidance = campaign.guidance or guidance_of(inputs.mission)
    lines = [
        f"campaign  {campaign.mission} / guidance {guidance} / {campaign.attitude} / "
        f"wind {campaign.wind} / "
        f"seed {campaign.seed}: {s['runs']} runs ({result.resumed} resumed, "
        f"{result.executed} run now, {result.failed} failed)",
        f"landed    {s['landed']}/{s['runs']} = {pct(s['landed_fraction'])} % "
        f"(95 % Wilson CI {pct(ci['low'])}-{pct(ci['high'])} %)",
        f"touchdown 3-sigma position dispersion "
        f"{_fmt(s['touchdown_rxy_3sigma_m'], '.3g', ' m')}  (paper: 0.1 m)",
        f"touchdown speed: {above}  (paper: < 1 % above 3.5 m/s)",
        f"wrote     {out / 'runs.jsonl'}, {out / 'summary.json'}"
        + (f", {len(figures)} figures" if figures else ""),
    ]
    msg = ""
    if s.get("errors"):
        msg, count = next(iter(s["errors"].items()))
        lines.append(f"errors    most frequent ({count} runs): {msg}")
    if s.get("model_versions", 0) > 1:
        lines.append(f"warning   the runs report {s['model_versions']} different model versions "
                     "(the data or code changed during the campaign); its statistics mix them")
    print("\n".join(lines))
    if s["runs"] and result.failed == s["runs"]:
        print(f"rlvstab montecarlo: every run failed; most frequent error: {msg}",
              file=sys.stderr)
        return 1
    return 0
