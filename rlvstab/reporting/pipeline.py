"""The report pipeline: the analyses of ``rlvstab report``, run in order, into a
:class:`~rlvstab.reporting.results.ReportResults`.

Each stage is a plain function ``stage(ctx) -> result`` that calls its analysis by a
direct import (studies, validation, analysis; never the CLI commands) and returns the
analysis' own result object.  :func:`run_stages` runs them in order: a stage that raises
becomes a :class:`~rlvstab.reporting.model.Failure` (its section is shown as failed, the
rest still runs); a :class:`~rlvstab.errors.ConfigError` (bad inputs) and an interrupt
propagate.  :func:`assemble` turns the results into a :class:`~rlvstab.reporting.model.Report`.

=================  =========================================================================
stage              analysis -> result
=================  =========================================================================
inputs             vehicle file and mission files -> :class:`ReportInputs`
drl, rtls          perfect-attitude flight -> MissionResult
closed_loop        closed-loop flight of ``--mission`` -> MissionResult
gains              gain schedule and margins along the closed loop -> GainsAnalysis
wind_sweep         Q-alpha under normal winds along the closed loop -> :class:`WindSweep`
trim               trim at re-ignition and max recovery Q-alpha -> TrimStudy
montecarlo         severe-wind campaign (``mc_runs`` > 0) -> ``{"summary", "runs",
                   "campaign"}``
validation         the tables of docs/validation.md -> :class:`ValidationTables`
=================  =========================================================================

The closed-loop-dependent stages use the perfect-attitude flight of the mission when the
closed loop failed.

Two cores: a stage may have a ``start`` hook, called once as soon as the inputs are loaded.
The validation stage's (:func:`start_validation`) starts its blocks in worker processes
(one per core, the longest first) while the main process flies the missions and the
closed loop; when its turn comes, the stage draws the other sections
(:func:`prebuild_sections`) while the workers finish, then collects the blocks.  The
workers and the main process share the disk cache: a flight, recovery plan, gain
schedule or convex first plan is computed by one process, under a lock on its entry, and
read (unpickled, bit-identical) by the others (:meth:`~rlvstab.cache.DiskCache.
get_or_compute`).  Cold, 2-core machine: 113.7 s of CPU before, 79.4 s after (the same
report, to the byte); see benchmarks/RESULTS.md.

Caching (:class:`~rlvstab.cache.DiskCache`, ``$RLVSTAB_CACHE``): the flights are cached by
:func:`rlvstab.studies.flights.fly`; every other stage marked ``cached`` stores its result
under :func:`stage_key` (the stage, the vehicle and mission data, the analysis options and
the code fingerprint), the validation blocks one by one, and the rendered files under
:func:`document_key` (the same inputs, the command line, the templates and the software
versions).  A failed stage or a report with a failed section is never stored.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from rlvstab.cache import DiskCache
from rlvstab.errors import ConfigError
from rlvstab.reporting.model import Failure, Report
from rlvstab.reporting.results import ReportInputs, ReportResults, ValidationTables, WindSweep
from rlvstab.studies.store import Store

__all__ = ["ReportOptions", "Stage", "PipelineContext", "SKIPPED_VALIDATION_BLOCKS",
           "SHOWN_ELSEWHERE_BLOCKS",
           "build_stages", "run_stages", "assemble", "stage_key", "document_key"]

#: Missions whose perfect-attitude flights every report shows.
REPORT_MISSIONS = ("drl", "rtls")
#: Validation blocks too expensive for the report (the 1000-run Monte-Carlo and the
#: closed-loop gust runs, the convex law's Q-ceiling study); the Monte-Carlo section covers
#: the first, docs/validation.md holds their tables.
SKIPPED_VALIDATION_BLOCKS = ("montecarlo", "closed_loop_winds", "guidance_q_cap")
#: Validation blocks another section of the report already shows (block -> section).
SHOWN_ELSEWHERE_BLOCKS = {"table4": "Table 4 comparison"}
#: Master seed of the report's Monte-Carlo campaign.
MC_SEED = 1


@dataclass(frozen=True)
class ReportOptions:
    """What the report is asked for.

    Parameters
    ----------
    mission : str
        Mission of the stability analyses (``"drl"`` or ``"rtls"``).
    wn_radps, zeta : float
        Design of the attitude loop (Eq. 52).
    mc_runs : int
        Monte-Carlo runs (0: no Monte-Carlo stage).
    vehicle_path : str, optional
        Vehicle file (None: the embedded reference booster).
    command : str
        The command line, shown in the configuration section.
    out_dir : str, optional
        The report's output folder; the Monte-Carlo campaign runs in a
        ``montecarlo-<definition hash>`` folder inside it (None: ``reports/``).
    guidance : str, optional
        Recovery guidance law of every flight, overriding the mission files' (None: the
        files'); the guidance-comparison appendix flies every law.
    """

    mission: str = "drl"
    wn_radps: float = 4.0
    zeta: float = 0.8
    mc_runs: int = 0
    vehicle_path: str | None = None
    command: str = ""
    out_dir: str | None = None
    guidance: str | None = None


@dataclass(frozen=True)
class Stage:
    """One step of the report: ``func(ctx)`` stored in ``ctx.results`` at ``target``
    (a ReportResults field, or ``"missions.<name>"``)."""

    name: str
    target: str
    func: Callable[["PipelineContext"], Any]
    cached: bool = False
    #: ``start(ctx)``, called once as soon as the inputs are loaded (before the stages
    #: in between run): starts the stage's work in the background (worker processes);
    #: ``func`` then collects it.  An exception in ``start`` leaves the work to ``func``.
    start: Callable[["PipelineContext"], None] | None = None


@dataclass
class PipelineContext:
    """What the stages share: the options, the vehicle, a memo (on the disk cache when
    there is one), the disk cache (None: off), the results so far, the names of the stages
    read from the disk cache, the work started in the background (``{stage name:
    state}``) and the sections built ahead of :func:`assemble` (``{section key:
    Section}``)."""

    options: ReportOptions
    vehicle: Any = None
    store: Store | None = None
    results: ReportResults = field(default_factory=ReportResults)
    timings: dict = field(default_factory=dict)
    disk: Any = field(default_factory=DiskCache.from_env)
    cache_hits: list = field(default_factory=list)
    background: dict = field(default_factory=dict)
    prebuilt: dict = field(default_factory=dict)

    def __post_init__(self):
        self.results.closed_loop_mission = self.options.mission
        if self.store is None:
            self.store = Store(disk=self.disk)

    def mission(self, name: str):
        """The MissionConfig of ``name`` loaded by the inputs stage."""
        return self.results.mission_config(name)


# ------------------------------------------------------------------------- stages ------
def _input_hash(vehicle, parameters: dict) -> str:
    h = hashlib.sha256()
    h.update(str(getattr(vehicle, "input_hash", "") or vehicle.name).encode())
    h.update(json.dumps(parameters, sort_keys=True).encode())
    return h.hexdigest()


def stage_inputs(ctx: PipelineContext) -> ReportInputs:
    """Load the vehicle and the mission files (ConfigError: bad inputs, exit 2)."""
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions import load_mission
    from rlvstab.missions.laws import with_guidance
    from rlvstab.reporting.sections.configuration import software_versions
    opt = ctx.options
    ctx.vehicle = load_vehicle(opt.vehicle_path)
    names = dict.fromkeys(REPORT_MISSIONS + (opt.mission,))
    params = {"mission": opt.mission, "wn_radps": opt.wn_radps, "zeta": opt.zeta,
              "mc_runs": opt.mc_runs}
    if opt.guidance:
        params["guidance"] = opt.guidance
    return ReportInputs(
        vehicle=ctx.vehicle, parameters=params,
        missions={n: with_guidance(load_mission(n), opt.guidance) for n in names},
        data_sources=(("vehicle", str(getattr(ctx.vehicle, "source", "") or "embedded")),
                      ("mission definitions", "rlvstab/data/missions (embedded)"),
                      ("aero tables", "see the vehicle's aero paths"),
                      ("reference values", "the paper's Table 4 and Figs. 8-16")),
        software=software_versions(),
        seeds={"Monte-Carlo master seed": MC_SEED} if opt.mc_runs else {},
        input_hash=_input_hash(ctx.vehicle, params), command=opt.command)


def _fly(ctx: PipelineContext, mission: str, attitude: str, options=None):
    from rlvstab.studies.flights import fly
    return fly(ctx.vehicle, ctx.mission(mission), attitude=attitude, options=options,
               store=ctx.store, disk=ctx.disk)


def mission_stage(mission: str) -> Callable[[PipelineContext], Any]:
    """The stage flying ``mission`` with perfect attitude control."""
    def stage_mission(ctx: PipelineContext):
        return _fly(ctx, mission, "perfect")
    stage_mission.__name__ = f"stage_mission_{mission}"
    return stage_mission


def stage_closed_loop(ctx: PipelineContext):
    """The closed-loop flight of the report's mission."""
    return _fly(ctx, ctx.options.mission, "closed-loop",
                {"wn": ctx.options.wn_radps, "zeta": ctx.options.zeta})


def _ok(result) -> bool:
    return result is not None and not isinstance(result, Failure)


def _base_flight(ctx: PipelineContext):
    """The closed-loop flight if there is one, else the perfect-attitude one."""
    res = ctx.results
    if _ok(res.closed_loop):
        return res.closed_loop
    m = res.missions.get(ctx.options.mission)
    if not _ok(m):
        raise RuntimeError(f"needs the {ctx.options.mission.upper()} trajectory, which is "
                           "not available")
    return m


def stage_gains(ctx: PipelineContext):
    """Gain schedule, effectiveness and margins along the flight (Fig. 8 is drawn along the
    closed-loop DRL, Sec. IV.A)."""
    from rlvstab.analysis.gain_study import analyse
    base = _base_flight(ctx)
    meta = base.meta or {}
    return analyse(ctx.vehicle, base, ctx.options.wn_radps, ctx.options.zeta,
                   trajectory=f"{meta.get('mission', '?')} {meta.get('attitude', '?')} attitude")


def stage_wind_sweep(ctx: PipelineContext) -> WindSweep:
    """Q-alpha along the flight under the normal-wind grid (Fig. 14)."""
    from rlvstab.analysis.gain_study import trajectory_columns
    from rlvstab.analysis.trim_study import q_alpha_sweep
    from rlvstab.studies.trim import default_winds_mps
    tr = _base_flight(ctx).trajectory
    sweep = q_alpha_sweep(trajectory_columns(tr), dict(tr.events), default_winds_mps(),
                          ctx.vehicle)
    return WindSweep(sweep, tuple(tr.phases))


def stage_trim(ctx: PipelineContext):
    """Trim with corner cases at the paper's times (288 s, 335 s) and at the flight's own
    re-ignition and max recovery Q-alpha."""
    from rlvstab.studies.trim import trim_study
    from rlvstab.validation import paper
    return trim_study(ctx.vehicle, _base_flight(ctx), paper_times=paper.TRIM_TIMES_S)


def stage_montecarlo(ctx: PipelineContext) -> dict:
    """The severe-wind campaign of ``mc_runs`` runs."""
    from rlvstab.campaign.report_data import report_data
    opt = ctx.options
    data = report_data(ctx.vehicle, runs=opt.mc_runs, mission=opt.mission, wind="severe",
                       seed=MC_SEED, parent_dir=opt.out_dir, guidance=opt.guidance)
    return {"summary": data["summary"], "runs": data["runs"],
            "campaign": {"mission": opt.mission, "wind": "severe", "seed": MC_SEED}}


def _validation_plan(ctx: PipelineContext) -> tuple:
    """``(kept block names, {name: disk key}, {name: cached Block})`` of the report's
    validation blocks."""
    from rlvstab.validation import BLOCKS
    keep = [n for n in BLOCKS if n not in SKIPPED_VALIDATION_BLOCKS
            and n not in SHOWN_ELSEWHERE_BLOCKS]
    try:
        keys = {n: stage_key(ctx, f"validation block {n}") for n in keep} if ctx.disk else {}
    except TypeError:  # inputs without a content key (test doubles): not cached
        keys = {}
    cached = {}
    for n in keys:
        hit = ctx.disk.load_object(keys[n])
        if hit is not None:
            cached[n] = hit
    return keep, keys, cached


#: the numba kernels the report's workers compile (or load) first, one each: the
#: perfect-attitude step every process needs within seconds, the closed loop's step the
#: main process needs after its first flight (it would otherwise compile both itself, on
#: the report's longest chain; each once, :func:`rlvstab.vehicle.compiled.compile_once`)
COMPILED_AHEAD = ("translational", "booster")


def compile_ahead(kernel: str, vehicle_path=None, mission: str = "drl") -> bool:
    """A worker task: compile (or load) the numba kernel ``kernel`` of
    :data:`COMPILED_AHEAD` for the vehicle of ``vehicle_path`` (None: the embedded
    booster) and ``mission``; ``False`` without numba, for other models, or on an error
    (the flights then compile it as they would)."""
    try:
        from rlvstab.config.loader import load_vehicle
        from rlvstab.missions.config import load_mission
        from rlvstab.missions.runner import build_setup
        from rlvstab.vehicle.compiled import numba_available
        if not numba_available():
            return False
        vehicle = load_vehicle(vehicle_path)
        setup = build_setup(vehicle, load_mission(mission))
        if kernel == "booster":
            from rlvstab.missions.booster_kernel import compile_ahead as ahead
            return ahead(vehicle, setup)
        from rlvstab.missions.translational_kernel import compile_ahead as ahead
        return ahead(setup)
    except Exception:  # noqa: BLE001 - an optimisation only
        return False


def start_validation(ctx: PipelineContext) -> None:
    """Start the validation blocks that are not cached in worker processes (one per core,
    the longest blocks first) while the main process runs the other stages; the workers
    share the report's disk cache, so the flights, schedules and plans the stages and
    the workers need are each computed once (the closed loop by the main process)."""
    from rlvstab.validation.runner import block_pool, reloadable_path, submit_blocks
    keep, keys, cached = _validation_plan(ctx)
    todo = [n for n in keep if n not in cached]
    workers = os.cpu_count() or 1
    path = reloadable_path(ctx.vehicle)
    if workers < 2 or len(todo) < 2 or path is False:
        return  # stage_validation runs them
    folder = None if ctx.disk is None else str(ctx.disk.folder)
    pool = block_pool(min(workers, len(todo)))
    try:
        for kernel in COMPILED_AHEAD:  # the workers' first tasks: one kernel each
            pool.submit(compile_ahead, kernel, path, ctx.options.mission)
        futures = submit_blocks(pool, todo, path, ctx.options.guidance, folder,
                                vehicle=ctx.vehicle)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    ctx.background["validation tables"] = {"plan": (keep, keys, cached), "pool": pool,
                                           "futures": futures}


def prebuild_sections(ctx: PipelineContext) -> None:
    """Build (and draw) the sections that do not show the validation tables into
    ``ctx.prebuilt`` (the stages they show have all run), and import the PDF typesetter
    (half a second less after the last block)."""
    from rlvstab.reporting.sections import SECTIONS_WITHOUT_VALIDATION, build_sections
    ctx.prebuilt.update(build_sections(ctx.results, SECTIONS_WITHOUT_VALIDATION))
    try:
        import weasyprint  # noqa: F401
    except ImportError:  # an HTML-only installation
        pass


def stage_validation(ctx: PipelineContext) -> ValidationTables:
    """The generated tables of docs/validation.md, but the campaign blocks; each block
    read from and written to the disk cache on its own (a failed block is not stored).
    Started in the background by :func:`start_validation`: while the workers finish, the
    main process builds the other sections (:func:`prebuild_sections`)."""
    from rlvstab.validation import BLOCKS, run_blocks
    bg = ctx.background.pop("validation tables", None)
    if bg is not None:
        (keep, keys, blocks), pool = bg["plan"], bg["pool"]
        blocks = dict(blocks)
        try:
            if not all(f.done() for f in bg["futures"].values()):
                prebuild_sections(ctx)
            fresh = {n: f.result()[1] for n, f in bg["futures"].items()}
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    else:
        keep, keys, blocks = _validation_plan(ctx)
        todo = [n for n in keep if n not in blocks]
        fresh = run_blocks(names=todo, vehicle=ctx.vehicle, workers=os.cpu_count() or 1,
                           guidance=ctx.options.guidance,
                           disk=ctx.disk) if todo else {}
    for n in keep:
        if n in blocks:
            ctx.cache_hits.append(f"validation block {n}")
    for n, block in fresh.items():
        blocks[n] = block
        if n in keys and not isinstance(block, BaseException):
            ctx.disk.save_object(keys[n], block)
    return ValidationTables(blocks={n: blocks[n] for n in keep if n in blocks},
                            skipped=tuple(n for n in BLOCKS if n in SKIPPED_VALIDATION_BLOCKS),
                            elsewhere=dict(SHOWN_ELSEWHERE_BLOCKS))


def build_stages(options: ReportOptions) -> list:
    """The stages of the report for these options, in order."""
    # the report's mission and its closed loop first (the longest chain: perfect flight,
    # schedule design, closed-loop iteration), the other missions after them: a worker
    # flies them meanwhile, so the main process does not wait for it
    missions = sorted(REPORT_MISSIONS, key=lambda m: m != options.mission)
    stages = [Stage("inputs", "inputs", stage_inputs)]
    stages += [Stage(f"{m} mission", f"missions.{m}", mission_stage(m)) for m in missions[:1]]
    stages.append(Stage("closed-loop " + options.mission, "closed_loop", stage_closed_loop))
    stages += [Stage(f"{m} mission", f"missions.{m}", mission_stage(m)) for m in missions[1:]]
    stages += [Stage("gains and margins", "gains", stage_gains, cached=True),
               Stage("q-alpha wind sweep", "wind_sweep", stage_wind_sweep, cached=True),
               Stage("trim", "trim", stage_trim, cached=True)]
    if options.mc_runs:
        stages.append(Stage(f"monte-carlo ({options.mc_runs} runs)", "montecarlo",
                            stage_montecarlo))
    stages.append(Stage("validation tables", "validation", stage_validation,
                        start=start_validation))
    return stages


# -------------------------------------------------------------------------- caching ----
def _key_inputs(ctx: PipelineContext) -> tuple:
    """What every stage's result depends on besides the code: the vehicle, the mission
    definitions and the analysis options (not the command line nor the output folder)."""
    opt, inputs = ctx.options, ctx.results.inputs
    if not isinstance(inputs, ReportInputs):
        raise RuntimeError("stage keys need the inputs stage")
    missions = tuple(sorted(inputs.missions.items()))
    options = {k: v for k, v in dataclasses.asdict(opt).items()
               if k not in ("command", "out_dir")}  # every analysis option (guidance, ...)
    return (ctx.vehicle, missions, options)


def stage_key(ctx: PipelineContext, name: str) -> str:
    """Disk-cache key of the result of stage ``name`` (needs the inputs stage and a disk
    cache in ``ctx``): the stage name, :func:`_key_inputs` and the code fingerprint."""
    return ctx.disk.key("report stage", name, *_key_inputs(ctx))


def document_key(ctx: PipelineContext, formats) -> str:
    """Disk-cache key of the rendered report files: :func:`_key_inputs`, the formats, the
    command line (printed in the report), the templates and the software versions."""
    from rlvstab.reporting.render import templates_dir
    tdir = templates_dir()
    templates = tuple((str(f.relative_to(tdir)), hashlib.sha256(f.read_bytes()).hexdigest())
                      for f in sorted(tdir.rglob("*")) if f.is_file())
    inputs = ctx.results.inputs
    return ctx.disk.key("report document", tuple(formats), ctx.options.command, templates,
                        tuple(sorted(inputs.software.items())), *_key_inputs(ctx))


def _run_cached(ctx: PipelineContext, st: Stage):
    """Run a stage, through the disk cache when it is marked ``cached``."""
    if not (st.cached and ctx.disk is not None and isinstance(ctx.results.inputs,
                                                              ReportInputs)):
        return st.func(ctx)
    try:
        key = stage_key(ctx, st.name)
    except TypeError:  # inputs without a content key (test doubles): not cached
        return st.func(ctx)
    hit = ctx.disk.load_object(key)
    if hit is not None:
        ctx.cache_hits.append(st.name)
        return hit
    res = st.func(ctx)
    ctx.disk.save_object(key, res)
    return res


# -------------------------------------------------------------------------- running ----
def _start_background(ctx: PipelineContext, stages: list) -> None:
    """Call the ``start`` hook of each of ``stages`` once, when the inputs are loaded."""
    if not isinstance(ctx.results.inputs, ReportInputs):
        return
    started = ctx.background.setdefault("_started", set())
    for st in stages:
        if st.start is None or st.name in started:
            continue
        started.add(st.name)
        try:
            st.start(ctx)
        except (ConfigError, KeyboardInterrupt):
            stop_background(ctx)
            raise
        except Exception:  # noqa: BLE001 - the stage itself does the work
            pass


def stop_background(ctx: PipelineContext) -> None:
    """Cancel the work started in the background and not collected (an interrupt, a
    ConfigError)."""
    for name in [n for n in ctx.background if n != "_started"]:
        pool = ctx.background.pop(name).get("pool")
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)


def _store(results: ReportResults, target: str, value) -> None:
    if target.startswith("missions."):
        results.missions[target.split(".", 1)[1]] = value
        rank = {m: i for i, m in enumerate(REPORT_MISSIONS)}  # shown in this order
        results.missions = dict(sorted(results.missions.items(),
                                       key=lambda kv: rank.get(kv[0], len(rank))))
    else:
        setattr(results, target, value)


def run_stages(ctx: PipelineContext, stages: list, on_start: Callable | None = None,
               on_end: Callable | None = None) -> dict:
    """Run the stages in order; a stage that raises gives a Failure result.

    Parameters
    ----------
    ctx : PipelineContext
    stages : list of Stage
    on_start : callable, optional
        ``on_start(stage)`` before each stage (progress output).
    on_end : callable, optional
        ``on_end(stage, seconds, failure_or_None)`` after each stage; also called (with
        the exception) before a ConfigError or an interrupt propagates.

    Returns
    -------
    dict
        ``{stage name: Failure}`` of the stages that failed.
    """
    failures = {}
    for i, st in enumerate(stages):
        _start_background(ctx, stages[i:])
        if on_start:
            on_start(st)
        t0 = time.perf_counter()
        try:
            res = _run_cached(ctx, st)
        except (ConfigError, KeyboardInterrupt) as exc:
            if on_end:
                on_end(st, time.perf_counter() - t0, exc)
            stop_background(ctx)
            raise
        except Exception as exc:  # noqa: BLE001 - a failed analysis is a report result
            res = failures[st.name] = Failure.from_exception(exc, st.name)
        dt = ctx.timings[st.name] = time.perf_counter() - t0
        if on_end:
            on_end(st, dt, failures.get(st.name))
        _store(ctx.results, st.target, res)
    return failures


def assemble(ctx: PipelineContext, generated: str | None = None) -> Report:
    """The report of the results gathered in ``ctx``."""
    from rlvstab import __version__
    from rlvstab.reporting.sections import build_report
    opt = ctx.options
    vname = getattr(ctx.vehicle, "name", None) or "unknown vehicle"
    mission = opt.mission.upper()
    inputs = ctx.results.inputs
    return build_report(
        ctx.results, prebuilt=ctx.prebuilt, title=f"{mission} stability report",
        subtitle=f"Flight mechanics, guidance and attitude-control assessment of '{vname}'",
        metadata={"Vehicle": vname, "Mission": mission,
                  "Attitude loop": f"ω_n = {opt.wn_radps:g} rad/s, ζ = {opt.zeta:g}",
                  "Monte-Carlo runs": opt.mc_runs or "none",
                  "Input hash": inputs.input_hash if isinstance(inputs, ReportInputs)
                  else "–",
                  "Generated": generated or time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                  "Software": f"rlvstab {__version__}"})
