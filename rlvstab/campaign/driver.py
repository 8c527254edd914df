"""Run (or resume) a Monte-Carlo campaign: :func:`run_campaign`.

The physics is one function ``run_one(inputs) -> dict`` (by default the mission physics
of :mod:`rlvstab.campaign.run`, loaded once per campaign).

Contract of ``run_one``
-----------------------
``inputs`` (a fresh dict per run, JSON types only)::

    {"run": k, "mission": "drl"|"rtls", "attitude": "perfect"|"closed-loop",
     "wind": "none"|"light"|"moderate"|"severe", "wind_seed": int,
     "dispersions": {name: value, ...},   # only the dispersions with sigma > 0
     "vehicle_path": str | None}

and it returns::

    {"landed": bool,
     "indicators": {...},     # the JSON of ``rlvstab simulate --json``
     "touchdown": {"r_xy_m": [x, y], "v_z_mps": float, "v_xy_mps": float},
     "trajectory": {"t_s": [...], "x_m": [...], "y_m": [...], "z_m": [...]}}

It may add ``"model": <JSON value>``, a fingerprint of the physics inputs (e.g. hashes of
the vehicle and mission files); the summary counts the distinct values
(``model_versions``) to expose a campaign resumed after its data changed.  ``error`` is
reserved (set here when ``run_one`` raises).
``touchdown`` and ``trajectory`` are in the recovery-pad frame R (x, y horizontal, z up,
origin at the pad centre); ``trajectory`` is the landing part, down-sampled (it is cut to
``Campaign.trajectory_points`` points here in any case).  Any exception raised by
``run_one`` becomes a recorded result with ``landed = false`` and its ``error`` string.
To run in parallel ``run_one`` must pickle: a module-level function, or a picklable
callable object such as :class:`rlvstab.campaign.run.MissionRun`.
"""

from __future__ import annotations

import datetime as _dt
import importlib
import os
import pickle
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from rlvstab.campaign.backends import (
    DaskBackend, PoolBackend, execute_run, run_parallel, terminate_as_interrupt,
)
from rlvstab.campaign.definition import Campaign, is_int
from rlvstab.campaign.progress import Progress
from rlvstab.campaign.seeding import run_inputs
from rlvstab.campaign.store import (
    CAMPAIGN_FILE, RUNS_FILE, SCHEMA, SUMMARY_FILE, DirLock, dump_line, inspect_out_dir,
)
from rlvstab.errors import ConfigError
from rlvstab.io_utils import atomic_write_text, write_json

__all__ = ["DEFAULT_RUN_FUNCTION", "CampaignResult", "run_campaign", "resolve_run_function"]

#: Import path of the mission physics, ``module:function`` (loads its inputs per call;
#: ``run_one=None`` loads them once per campaign instead).
DEFAULT_RUN_FUNCTION = "rlvstab.campaign.run:montecarlo_run"


@dataclass(frozen=True)
class CampaignResult:
    """Outcome of :func:`run_campaign`.

    Attributes
    ----------
    out_dir : Path
    summary : dict
        Content of ``summary.json``.
    executed : int
        Runs executed by this call.
    resumed : int
        Runs found finished in ``runs.jsonl`` and skipped.
    failed : int
        Runs of the campaign whose ``error`` is set.
    elapsed_s : float
        Wall time of this call.
    run_time_s : float
        Mean wall time of ``run_one`` per executed run, s (measured in the workers).
    """

    out_dir: Path
    summary: dict
    executed: int
    resumed: int
    failed: int
    elapsed_s: float
    run_time_s: float
    records: list = field(repr=False, default_factory=list)


def _default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover
        return os.cpu_count() or 1


def _guidance(campaign) -> str:
    """The recovery guidance law the campaign flies (its own, else the mission file's)."""
    if campaign.guidance is not None:
        return campaign.guidance
    from rlvstab.missions.config import load_mission
    from rlvstab.missions.laws import guidance_of
    return guidance_of(load_mission(campaign.mission))


def run_campaign(campaign: Campaign, run_one=None, out_dir="montecarlo", workers: int | None = None,
                 scheduler=None, resume: bool = False, progress: bool = True,
                 scheduler_timeout_s: float = 5.0, progress_stream=None,
                 progress_interval_s: float | None = None,
                 retry_failed: bool = False,
                 lock_timeout_s: float | None = 0.0,
                 design_schedule: Callable | None = None,
                 inputs=None, memo=None) -> CampaignResult:
    """Run (or resume) a campaign, streaming each finished run to ``out_dir/runs.jsonl``.

    Parameters
    ----------
    campaign : Campaign
    run_one : callable, str or None
        The physics ``run_one(inputs) -> dict`` (module-level, picklable), an import path
        ``'module:function'``, or None for the mission physics with the vehicle, the
        mission and the nominal plan loaded once (:meth:`rlvstab.campaign.run.MissionRun.prepare`).
    out_dir : str or Path
        Output directory (created); refused if it holds another campaign, or this one
        without ``resume``.
    workers : int, optional
        Local worker processes (default: all cores); 1 runs serially in this process.
    scheduler : str or distributed.Client, optional
        Dask scheduler address (e.g. ``tcp://host:8786``) or a connected client; runs go
        to the cluster instead of local processes.  Exclusive with ``workers``.
    resume : bool
        Continue the campaign found in ``out_dir`` (finished runs are kept, not redone).
    progress : bool
        Report progress on stderr.
    scheduler_timeout_s : float
        Connection timeout of the scheduler.
    retry_failed : bool
        With ``resume``: run again the runs recorded with an error (their lines are
        removed from ``runs.jsonl`` first), e.g. after fixing an environment problem.
    lock_timeout_s : float or None
        ``out_dir`` is locked while the campaign runs, so that two processes never run
        the same campaign into the same directory: wait this long for another process's
        lock (None: wait until it ends), then raise ConfigError.
    design_schedule : callable, optional
        With ``run_one=None`` and a closed-loop campaign: ``(vehicle, mission) ->
        GainSchedule``, the nominal gain schedule's design (a study, e.g. from
        :mod:`rlvstab.studies.schedules`), called once, only if runs are pending.
    memo : object, optional
        Memo of the mission physics' planning (``get(kind, key_parts, compute)``, e.g.
        :class:`rlvstab.studies.store.Store`): the convex law's first plan, computed once
        in this process and given to every worker (:meth:`MissionRun.prepare`).
    inputs : CampaignInputs, optional
        With ``run_one=None``: the vehicle and mission already loaded and validated by
        :func:`rlvstab.campaign.run.load_inputs` (default: loaded here).

    Returns
    -------
    CampaignResult

    Raises
    ------
    ConfigError
        Bad workers, unreachable scheduler, unusable run function or ``out_dir``; raised
        before anything is written.
    KeyboardInterrupt
        On Ctrl-C (or :class:`~rlvstab.campaign.backends.Terminated` on SIGTERM), after
        cancelling pending runs and recording those already finished; ``runs.jsonl``
        stays valid and ``resume=True`` continues it.  The directory lock
        (``montecarlo.lock``) is removed in every case.
    """
    t_start = time.monotonic()
    if not isinstance(campaign, Campaign):
        raise TypeError("campaign must be a Campaign")
    if workers is not None and (not is_int(workers) or workers < 1):
        raise ConfigError(f"number of workers must be an integer >= 1, got {workers!r}",
                          source="--workers", value=workers)
    if workers is not None and scheduler is not None:
        raise ConfigError("--workers and --scheduler are exclusive (the cluster has its own "
                          "workers)", source="--workers", value=workers)
    fn = resolve_run_function(run_one) if run_one is not None else None
    out_dir = Path(out_dir)
    if retry_failed and not resume:
        raise ConfigError("retrying failed runs needs --resume", source="--retry-failed")
    records, truncated = _drop_failed(*inspect_out_dir(out_dir, campaign, resume),
                                      retry_failed)
    pending = [k for k in range(campaign.runs) if k not in records]
    resumed = len(records)

    backend = None
    if pending and fn is None:  # the mission physics, its inputs loaded once
        from rlvstab.campaign.run import MissionRun
        fn = MissionRun.prepare(campaign, design_schedule=design_schedule,
                                vehicle=getattr(inputs, "vehicle", None),
                                mission=getattr(inputs, "mission", None), memo=memo)
    if pending:
        if scheduler is not None:
            backend = DaskBackend(scheduler, scheduler_timeout_s)
        else:
            n = min(workers or _default_workers(), len(pending))
            if n > 1:
                backend = PoolBackend(n)
        if backend is not None:
            try:
                pickle.dumps(fn)
            except Exception as exc:
                if backend is not None:
                    backend.close()
                raise ConfigError(f"the run function must be a module-level (picklable) "
                                  f"function to run in parallel: {exc}",
                                  source="run_one", value=repr(fn)) from None
            if isinstance(backend, DaskBackend):
                backend.check(fn, max(10.0, 2.0 * scheduler_timeout_s))

    # ---- from here on, files are written; only one process at a time in out_dir
    def notify(line: str) -> None:
        (progress_stream or sys.stderr).write(line + "\n")

    lock = DirLock(out_dir, lock_timeout_s, notify=notify)
    with terminate_as_interrupt():
        try:
            lock.acquire()
            if isinstance(backend, PoolBackend) and lock.fh is not None:
                backend.close_fds = (lock.fh.fileno(),)  # workers must not hold the lock
            # authoritative look, under the lock (another process may have written meanwhile)
            records, truncated = inspect_out_dir(out_dir, campaign, resume)
        except BaseException:
            lock.release()
            if backend is not None:
                backend.close()
            raise
        try:
            return _run_locked(campaign, fn, out_dir, backend, records, truncated, resume,
                               retry_failed, resumed, progress, progress_stream,
                               progress_interval_s, t_start)
        finally:
            lock.release()


def _run_locked(campaign, fn, out_dir, backend, records, truncated, resume, retry_failed,
                resumed, progress, progress_stream, progress_interval_s, t_start):
    """Body of :func:`run_campaign` once ``out_dir`` is locked."""
    records, truncated = _drop_failed(records, truncated, retry_failed)
    pending = [k for k in range(campaign.runs) if k not in records]
    resumed = len(records)
    if not pending and backend is not None:
        backend.close()
        backend = None
    out_dir.mkdir(parents=True, exist_ok=True)
    cpath, rpath = out_dir / CAMPAIGN_FILE, out_dir / RUNS_FILE
    if not cpath.exists():
        from rlvstab import __version__
        meta = {"schema": SCHEMA, "definition": campaign.to_dict(),
                "definition_hash": campaign.definition_hash(), "rlvstab_version": __version__,
                "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}
        write_json(cpath, meta, indent=2)
    if truncated:  # rewrite the complete lines cleanly (temp + rename)
        atomic_write_text(rpath, "".join(dump_line(records[k]).decode("utf-8")
                                          for k in records))

    fd = os.open(rpath, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    prog = Progress(campaign.runs, len(records), enabled=progress and bool(pending),
                    stream=progress_stream, interval_s=progress_interval_s)
    times: list[float] = []

    def record(rec: dict, dt: float):
        line = dump_line(rec)
        view = memoryview(line)
        while view:
            n = os.write(fd, view)
            view = view[n:]
        os.fsync(fd)
        records[rec["run"]] = rec
        times.append(dt)
        prog.update(len(records))

    args_of = lambda k: (fn, run_inputs(campaign, k), campaign.trajectory_points,  # noqa: E731
                         campaign.seed)
    interrupted = False
    try:
        if prog.tty:
            prog.update(len(records), force=True)
        if backend is None:
            for k in pending:
                record(*execute_run(*args_of(k)))
        else:
            run_parallel(backend, pending, args_of, record)
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        os.close(fd)
        prog.close()
        if backend is not None:
            backend.close(cancel=True)
        if interrupted and progress:
            (progress_stream or sys.stderr).write(
                f"montecarlo: interrupted with {len(records)}/{campaign.runs} runs in "
                f"{rpath}; continue with --resume\n")

    from rlvstab.campaign.stats import summarize_runs
    ordered = [records[k] for k in sorted(records)]
    summary = {"runs": campaign.runs, "seed": campaign.seed, "mission": campaign.mission,
               "attitude": campaign.attitude, "wind": campaign.wind,
               "guidance": _guidance(campaign),
               "definition_hash": campaign.definition_hash()}
    summary.update(summarize_runs(ordered, threshold_speed_mps=campaign.threshold_speed_mps))
    summary["runs"] = campaign.runs  # planned runs (summarize_runs counts the records)
    write_json(out_dir / SUMMARY_FILE, summary, indent=2)
    return CampaignResult(out_dir=out_dir, summary=summary, executed=len(times),
                          resumed=resumed, failed=sum(1 for r in ordered if r.get("error")),
                          elapsed_s=time.monotonic() - t_start,
                          run_time_s=float(np.mean(times)) if times else 0.0,
                          records=ordered)


def _drop_failed(records: dict, truncated: bool, retry_failed: bool) -> tuple[dict, bool]:
    """With ``retry_failed``, forget the runs recorded with an error; ``truncated`` then
    also asks for ``runs.jsonl`` to be rewritten without them."""
    if not retry_failed:
        return records, truncated
    retried = [k for k, r in records.items() if r.get("error")]
    for k in retried:
        del records[k]
    return records, truncated or bool(retried)


def resolve_run_function(run_one=None) -> Callable[[dict], dict]:
    """The physics: a callable, an import path ``'module:function'``, or None
    (:data:`DEFAULT_RUN_FUNCTION`).

    Raises
    ------
    ConfigError
        The function cannot be imported.
    """
    if callable(run_one):
        return run_one
    spec = run_one or DEFAULT_RUN_FUNCTION
    mod_name, _, func_name = str(spec).partition(":")
    if not func_name:
        raise ConfigError("run function must be given as 'module:function'",
                          source="--run-function", value=spec)
    try:
        fn = getattr(importlib.import_module(mod_name), func_name)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"cannot import the run function {spec!r}: {exc}",
                          source="--run-function", value=spec) from None
    if not callable(fn):
        raise ConfigError(f"{spec!r} is not callable", source="--run-function", value=spec)
    return fn


