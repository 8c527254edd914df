"""``rlvstab report``: run the analyses and write the stability report (HTML and PDF).

The command is a list of stages (:func:`build_stages`); each is a callable taking the
shared context and returning a result or raising.  One progress line per stage goes to
stderr (``[2/8] drl mission ... done in 1.2 s``).  A stage that raises becomes a failed
section (its error in a marked box); the report is still written and the command exits 1.
A :class:`~rlvstab.errors.ConfigError` from the inputs (vehicle file, flags) propagates:
one line, exit 2, nothing written.

Analysis entry points the stages call (a stage whose entry point does not exist yet
gives a failed section "not available yet"; keyword arguments a function does not accept
are not passed, so ``wn`` and its alias ``wn_radps`` are both offered):

=================  ==========================================================================
stage              entry point -> result (shapes: :mod:`rlvstab.reporting.sections`)
=================  ==========================================================================
inputs             ``rlvstab.config.loader.load_vehicle(path)`` -> Vehicle (ConfigError: exit 2)
drl, rtls          ``rlvstab.missions.simulate_mission(vehicle, mission=, attitude='perfect',
                   wind='none', seed=None)`` -> MissionResult (``.trajectory``,
                   ``.indicators``) or a ``(trajectory, indicators)`` tuple
gains              ``rlvstab.analysis.gains.report_data(vehicle, mission_result, wn=,
                   zeta=)`` or ``rlvstab.commands.gains.gains_report_data`` -> ``gains`` dict
closed_loop        ``rlvstab.missions.closed_loop.simulate_closed_loop(vehicle=, mission=,
                   wind='none', seed=None, wn=, zeta=)`` -> MissionResult
wind_sweep         ``rlvstab.analysis.trim.wind_sweep_report_data(vehicle, closed_loop_result)``
                   (or the same name in ``rlvstab.commands.trim``) -> ``wind_sweep`` dict
trim               ``rlvstab.analysis.trim.trim_report_data(vehicle, closed_loop_result)``
                   (or ``rlvstab.commands.trim``) -> ``{"cases": [<trim --json> + "label"]}``
montecarlo         ``rlvstab.campaign.report_data.report_data(vehicle, runs=, mission=,
                   wind='severe', seed=1)`` -> ``{"summary", "runs"}`` (only ``--mc-runs`` > 0)
validation         ``rlvstab.validation.report_data(results)`` -> ``{"paragraphs", "groups"}``,
                   else ``rlvstab.validation.run_blocks(vehicle=)`` converted by
                   :func:`validation_data`
=================  ==========================================================================

The closed-loop-dependent stages use the perfect-attitude trajectory of ``--mission``
when the closed loop is unavailable (said in the section).
"""

from __future__ import annotations

import hashlib
import importlib
import inspect
import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from rlvstab.cli import add_vehicle_argument
from rlvstab.errors import ConfigError

NAME = "report"
HELP = "run the analyses and write the stability report (HTML and PDF)"
DESCRIPTION = ("Run (or reuse cached) analyses — DRL and RTLS missions, gain schedule and "
               "stability margins, closed-loop DRL, Q-alpha wind sweep, trim with corner "
               "cases, optional Monte-Carlo — and write reports/<mission>-stability.html and "
               ".pdf with figures, tables, page numbers and a table of contents.")

EXIT_OK, EXIT_FAILED = 0, 1


class NotAvailable(RuntimeError):
    """An analysis entry point does not exist (yet) in this installation."""


def _positive_int(text):
    try:
        v = int(text)
    except ValueError:
        raise ConfigError("must be an integer >= 0", source="--mc-runs", value=text) from None
    if v < 0:
        raise ConfigError(f"must be >= 0, got {v}", source="--mc-runs", value=v)
    return v


def add_arguments(p):
    """Options of ``rlvstab report``."""
    p.add_argument("--mission", default="drl", choices=("drl", "rtls"),
                   help="mission of the stability analyses (default: drl); the trajectory "
                        "and Table 4 sections always show both DRL and RTLS")
    p.add_argument("--format", default="both", choices=("pdf", "html", "both"),
                   help="output format(s) (default: both)")
    p.add_argument("--out", default="reports", metavar="DIR",
                   help="output folder (default: reports/)")
    p.add_argument("--mc-runs", type=str, default="0", metavar="N",
                   help="Monte-Carlo runs with severe wind (default: 0 = no Monte-Carlo section)")
    p.add_argument("--wn", type=float, default=4.0,
                   help="natural frequency of the attitude loop, rad/s (default: 4)")
    p.add_argument("--zeta", type=float, default=0.8,
                   help="damping ratio of the attitude loop (default: 0.8)")
    add_vehicle_argument(p)


# ------------------------------------------------------------------------- stages ------
@dataclass
class Stage:
    """One step of the report: ``func(ctx) -> result`` stored as ``ctx.results[key]``."""

    name: str
    key: str
    func: Callable[["Context"], Any]


@dataclass
class Context:
    """What the stages share: the arguments, the vehicle, the results so far."""

    args: Any
    vehicle: Any = None
    results: dict = None
    timings: dict = None

    def __post_init__(self):
        self.results = {} if self.results is None else self.results
        self.timings = {} if self.timings is None else self.timings


def entry_point(module: str, name: str) -> Callable:
    """The function ``module.name``; :class:`NotAvailable` when the module or the name
    does not exist (an ImportError raised *inside* an existing module propagates)."""
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        missing = exc.name or ""
        if module == missing or module.startswith(missing + "."):
            raise NotAvailable(f"{module}.{name} is not available yet") from None
        raise
    func = getattr(mod, name, None)
    if func is None:
        raise NotAvailable(f"{module}.{name} is not available yet")
    return func


def first_entry_point(*candidates) -> Callable:
    """The first existing of several ``(module, name)`` entry points (NotAvailable names
    them all when none exists)."""
    for module, name in candidates:
        try:
            return entry_point(module, name)
        except NotAvailable:
            continue
    raise NotAvailable(" / ".join(f"{m}.{n}" for m, n in candidates) + " not available yet")


def call(func: Callable, *args, **kwargs):
    """Call ``func`` with the keyword arguments its signature accepts."""
    try:
        params = inspect.signature(func).parameters
    except (TypeError, ValueError):
        return func(*args, **kwargs)
    if any(p.kind == p.VAR_KEYWORD for p in params.values()):
        return func(*args, **kwargs)
    return func(*args, **{k: v for k, v in kwargs.items() if k in params})


def mission_outcome(result) -> dict:
    """``{"trajectory", "indicators"}`` from a MissionResult or a (trajectory, indicators)
    tuple."""
    if isinstance(result, tuple) and len(result) == 2:
        return {"trajectory": result[0], "indicators": dict(result[1])}
    if isinstance(result, dict) and "trajectory" in result:
        return result
    traj = getattr(result, "trajectory", None)
    ind = getattr(result, "indicators", None)
    if traj is None or ind is None:
        raise TypeError(f"mission result {type(result).__name__} has no trajectory/indicators")
    return {"trajectory": traj, "indicators": dict(ind), "raw": result}


def _stage_inputs(ctx: Context):
    load_vehicle = entry_point("rlvstab.config.loader", "load_vehicle")
    ctx.vehicle = load_vehicle(ctx.args.vehicle)  # ConfigError propagates: exit 2
    v = ctx.vehicle
    vehicle_data = v.to_dict() if hasattr(v, "to_dict") else v
    params = {"mission": ctx.args.mission, "wn_radps": ctx.args.wn, "zeta": ctx.args.zeta,
              "mc_runs": ctx.args.mc_runs}
    h = hashlib.sha256()
    h.update(str(getattr(v, "input_hash", "") or getattr(v, "name", "")).encode())
    h.update(json.dumps(params, sort_keys=True).encode())
    from rlvstab.reporting.sections import software_versions
    return {"vehicle": vehicle_data, "parameters": params,
            "data_sources": [("vehicle", str(getattr(v, "source", "") or "embedded")),
                             ("mission definitions", "rlvstab/data/missions (embedded)"),
                             ("aero tables", "see the vehicle's aero paths"),
                             ("reference values", "the paper's Table 4 and Figs. 8-16")],
            "software": software_versions(),
            "seeds": {"Monte-Carlo master seed": 1} if ctx.args.mc_runs else {},
            "input_hash": h.hexdigest(),
            "command": "rlvstab report " + " ".join(sys.argv[2:] if len(sys.argv) > 2 and
                                                    sys.argv[1] == NAME else [])}


def _mission_stage(mission: str):
    def run(ctx: Context):
        sim = entry_point("rlvstab.missions", "simulate_mission")
        res = call(sim, ctx.vehicle, mission=mission, attitude="perfect", wind="none",
                   seed=None)
        return mission_outcome(res)
    return run


def _need(ctx: Context, key: str, what: str):
    from rlvstab.reporting.model import Failure
    val = ctx.results.get(key)
    if val is None or isinstance(val, Failure):
        raise RuntimeError(f"needs the {what}, which is not available"
                           + (f" ({val.error})" if isinstance(val, Failure) else ""))
    return val


def _base_trajectory(ctx: Context):
    """The closed-loop result if there is one, else the perfect-attitude mission."""
    from rlvstab.reporting.model import Failure
    cl = ctx.results.get("closed_loop")
    if cl is not None and not isinstance(cl, Failure):
        return cl
    m = ctx.results.get("missions", {}).get(ctx.args.mission)
    if m is None or isinstance(m, Failure):
        raise RuntimeError(f"needs the {ctx.args.mission.upper()} trajectory, which is not "
                           "available")
    return m


def _stage_gains(ctx: Context):
    # the paper's Fig. 8 is drawn along the closed-loop DRL (Sec. IV.A); the perfect-
    # attitude trajectory is the fall-back
    m = _base_trajectory(ctx)
    f = first_entry_point(("rlvstab.analysis.gains", "report_data"),
                          ("rlvstab.commands.gains", "gains_report_data"))
    return call(f, ctx.vehicle, m.get("raw", m), wn=ctx.args.wn, wn_radps=ctx.args.wn,
                zeta=ctx.args.zeta)


def _stage_closed_loop(ctx: Context):
    f = entry_point("rlvstab.studies.schedules", "simulate_closed_loop")
    res = call(f, vehicle=ctx.vehicle, mission=ctx.args.mission, wind="none", seed=None,
               wn=ctx.args.wn, wn_radps=ctx.args.wn, zeta=ctx.args.zeta)
    return mission_outcome(res)


def _stage_wind_sweep(ctx: Context):
    f = first_entry_point(("rlvstab.analysis.trim", "wind_sweep_report_data"),
                          ("rlvstab.commands.trim", "wind_sweep_report_data"))
    base = _base_trajectory(ctx)
    return call(f, ctx.vehicle, base.get("raw", base))


def _stage_trim(ctx: Context):
    f = first_entry_point(("rlvstab.analysis.trim", "trim_report_data"),
                          ("rlvstab.commands.trim", "trim_report_data"))
    base = _base_trajectory(ctx)
    return call(f, ctx.vehicle, base.get("raw", base))


def _stage_montecarlo(ctx: Context):
    f = entry_point("rlvstab.campaign.report_data", "report_data")
    return call(f, ctx.vehicle, runs=ctx.args.mc_runs, mission=ctx.args.mission,
                wind="severe", seed=1)


def validation_data(blocks: dict) -> dict:
    """The ``validation`` result from :func:`rlvstab.validation.run_blocks` output
    ``{name: Block or Exception}`` (the tables ``rlvstab validate`` writes to
    ``docs/validation.md``)."""
    groups = []
    for name, b in blocks.items():
        if isinstance(b, BaseException):
            groups.append({"title": name, "error": f"{type(b).__name__}: {b}"})
        else:
            groups.append({"title": getattr(b, "title", name), "columns": list(b.columns),
                           "rows": [list(r) for r in b.rows], "notes": list(b.notes)})
    return {"paragraphs": ["The generated tables of docs/validation.md (rlvstab validate), "
                           "computed again from the same code and data for this report; the "
                           "hand-written explanations of the differences are in that file."],
            "groups": groups}


#: Validation blocks too expensive for the report (wind campaigns: the 1000-run
#: Monte-Carlo and the closed-loop gust runs); the Monte-Carlo section (``--mc-runs``)
#: covers them, docs/validation.md holds their tables.
SKIPPED_VALIDATION_BLOCKS = ("montecarlo", "closed_loop_winds")


def _stage_validation(ctx: Context):
    try:
        f = entry_point("rlvstab.validation", "report_data")
    except NotAvailable:
        run_blocks = entry_point("rlvstab.validation", "run_blocks")
        names = list(getattr(importlib.import_module("rlvstab.validation"), "BLOCKS", {}))
        keep = [n for n in names if n not in SKIPPED_VALIDATION_BLOCKS]
        data = validation_data(call(run_blocks, names=keep, vehicle=ctx.vehicle,
                                    workers=os.cpu_count() or 1))
        left = [n for n in names if n in SKIPPED_VALIDATION_BLOCKS]
        if left:
            data["paragraphs"].append(
                "Not recomputed here (too long for a report): " + ", ".join(left)
                + "; see docs/validation.md and the Monte-Carlo section (--mc-runs).")
        return data
    return call(f, ctx.results)


def build_stages(args) -> list:
    """The stages of the report for these arguments, in order."""
    stages = [Stage("inputs", "config", _stage_inputs),
              Stage("drl mission", "missions.drl", _mission_stage("drl")),
              Stage("rtls mission", "missions.rtls", _mission_stage("rtls")),
              Stage("closed-loop " + args.mission, "closed_loop", _stage_closed_loop),
              Stage("gains and margins", "gains", _stage_gains),
              Stage("q-alpha wind sweep", "wind_sweep", _stage_wind_sweep),
              Stage("trim", "trim", _stage_trim)]
    if args.mc_runs:
        stages.append(Stage(f"monte-carlo ({args.mc_runs} runs)", "montecarlo",
                            _stage_montecarlo))
    stages.append(Stage("validation tables", "validation", _stage_validation))
    return stages


def run_stages(ctx: Context, stages: list, stream=None) -> dict:
    """Run the stages in order, one progress line each; failures become Failure results.

    Returns
    -------
    dict
        ``{stage name: Failure}`` of the stages that failed.
    """
    from rlvstab.reporting.model import Failure
    stream = stream or sys.stderr
    n = len(stages) + 1  # + rendering
    failures = {}
    for i, st in enumerate(stages, 1):
        print(f"[{i}/{n}] {st.name} ...", end=" ", file=stream, flush=True)
        t0 = time.perf_counter()
        try:
            res = st.func(ctx)
        except ConfigError:
            print("invalid input", file=stream, flush=True)
            raise
        except KeyboardInterrupt:
            print("interrupted", file=stream, flush=True)
            raise
        except Exception as exc:  # noqa: BLE001 - a failed analysis is a report result
            res = Failure.from_exception(exc, st.name)
            failures[st.name] = res
            dt = time.perf_counter() - t0
            first = res.error.splitlines()[0]
            print(f"FAILED in {dt:.1f} s: {first[:160]}", file=stream, flush=True)
        else:
            dt = time.perf_counter() - t0
            print(f"done in {dt:.1f} s", file=stream, flush=True)
        ctx.timings[st.name] = dt
        if "." in st.key:
            top, sub = st.key.split(".", 1)
            ctx.results.setdefault(top, {})[sub] = res
        else:
            ctx.results[st.key] = res
    return failures


def run(args) -> int:
    """Entry point: run the stages, write the report, exit 1 if any stage failed."""
    from rlvstab import __version__
    from rlvstab.reporting.render import write_report
    from rlvstab.reporting.sections import build_report
    args.mc_runs = _positive_int(args.mc_runs)
    if not args.wn > 0:
        raise ConfigError(f"must be > 0 rad/s, got {args.wn}", source="--wn", value=args.wn)
    if not args.zeta > 0:
        raise ConfigError(f"must be > 0, got {args.zeta}", source="--zeta", value=args.zeta)
    formats = ("html", "pdf") if args.format == "both" else (args.format,)
    out_dir = Path(args.out)
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError("is not a folder", source="--out", value=str(out_dir))
    ctx = Context(args)
    stages = build_stages(args)
    failures = run_stages(ctx, stages)
    n = len(stages) + 1
    print(f"[{n}/{n}] report ({'+'.join(formats)}) ...", end=" ", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    vname = getattr(ctx.vehicle, "name", None) or "unknown vehicle"
    mission = args.mission.upper()
    report = build_report(
        ctx.results, title=f"{mission} stability report",
        subtitle=f"Flight mechanics, guidance and attitude-control assessment of '{vname}'",
        metadata={"Vehicle": vname, "Mission": mission,
                  "Attitude loop": f"ω_n = {args.wn:g} rad/s, ζ = {args.zeta:g}",
                  "Monte-Carlo runs": args.mc_runs or "none",
                  "Input hash": (ctx.results.get("config") or {}).get("input_hash", "–")
                  if isinstance(ctx.results.get("config"), dict) else "–",
                  "Generated": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                  "Software": f"rlvstab {__version__}"})
    written = write_report(report, out_dir, f"{args.mission}-stability", formats)
    print(f"done in {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    for p in written.values():
        print(f"wrote {p}", file=sys.stderr)
    failed = report.failed_sections
    if failures or failed:
        names = list(failures) or [s.title for s in failed]
        print(f"rlvstab report: {len(names)} analysis stage(s) failed: {', '.join(names)} "
              "(marked in the report)", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK
