"""Execution of campaign runs: the worker side, local process pools, Dask, signals.

:func:`execute_run` turns one call of ``run_one(inputs)`` into a ``runs.jsonl`` record
(an exception is a recorded result, never a crash of the campaign).
:class:`PoolBackend` runs on local processes (SIGINT ignored in the workers, which end
when the parent dies), :class:`DaskBackend` on a Dask cluster; :func:`run_parallel` keeps
a bounded window of runs in flight, isolates a run that kills its worker process, and on
Ctrl-C cancels the pending runs and records those already running.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import json
import os
import signal
import threading
import time
from typing import Any, Callable, Mapping

import numpy as np

from rlvstab.errors import ConfigError
from rlvstab.io_utils import to_jsonable

__all__ = ["execute_run", "init_worker", "probe", "PoolBackend", "DaskBackend",
           "run_parallel", "Terminated", "terminate_as_interrupt"]


def _plain_json(obj):
    """Plain-JSON copy of ``obj``: numpy to Python, non-finite floats to None
    (:func:`rlvstab.io_utils.to_jsonable`), any other object to its ``str``."""
    return json.loads(json.dumps(to_jsonable(obj), default=str))


def _downsample(traj: dict, n_max: int) -> dict:
    lengths = {len(v) for v in traj.values() if isinstance(v, list)}
    if len(lengths) != 1:
        return traj
    n = lengths.pop()
    if n <= n_max:
        return traj
    idx = np.unique(np.round(np.linspace(0, n - 1, n_max)).astype(int))
    return {k: ([v[i] for i in idx] if isinstance(v, list) else v) for k, v in traj.items()}


def execute_run(run_one: Callable[[dict], dict], inputs: dict,
                trajectory_points: int = 100, seed: int | None = None) -> tuple[dict, float]:
    """Run one case and return ``(record, elapsed_s)``; never raises ``Exception``.

    The record is the ``runs.jsonl`` line: ``run``, ``seed``, ``inputs``, ``landed``,
    ``error`` (None or ``"Type: message"``), ``indicators``, ``touchdown``, ``trajectory``
    and any further key of the output.  Executed in the worker process.
    """
    t0 = time.perf_counter()
    error = None
    try:
        out = run_one(json.loads(json.dumps(inputs)))
        if not isinstance(out, Mapping) or "landed" not in out:
            raise TypeError(f"run_one must return a dict with 'landed', got {type(out).__name__}")
        out = _plain_json(dict(out))
    except Exception as exc:  # a failed run is a result
        error = f"{type(exc).__name__}: {exc}"
        out = {}
    traj = out.get("trajectory")
    if isinstance(traj, dict):
        traj = _downsample(traj, trajectory_points)
    record = {"run": int(inputs["run"]),
              "seed": {"entropy": seed, "spawn_key": [int(inputs["run"])]},
              "inputs": _plain_json(inputs),
              "landed": bool(out.get("landed", False)) if error is None else False,
              "error": error if error is not None else out.get("error"),
              "indicators": out.get("indicators"),
              "touchdown": out.get("touchdown"),
              "trajectory": traj}
    for k, v in out.items():
        record.setdefault(k, v)
    return record, time.perf_counter() - t0


def probe(fn) -> bool:  # executed on a cluster worker: the run function unpickled
    return callable(fn)


class Terminated(KeyboardInterrupt):
    """SIGTERM received while a campaign runs: handled as Ctrl-C (finished runs recorded,
    pending ones cancelled, the directory lock removed)."""


@contextlib.contextmanager
def terminate_as_interrupt():
    """While the block runs, SIGTERM raises :class:`Terminated` in the main thread (a
    no-op in other threads, where no handler can be installed)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise Terminated(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def init_worker(parent_pid: int, close_fds: tuple = ()) -> None:
    """Initializer of the local worker processes.

    Ctrl-C is handled by the parent only (SIGINT ignored here, SIGTERM ends the worker);
    inherited descriptors of the parent (the directory lock) are closed; and a watchdog
    thread ends the worker when the parent process is gone (e.g. killed with SIGKILL),
    instead of leaving it orphaned.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's (terminate_as_interrupt)
    for fd in close_fds:
        try:
            os.close(fd)
        except OSError:
            pass

    def watch():
        while True:
            time.sleep(0.5)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="rlvstab-parent-watch", daemon=True).start()



class PoolBackend:
    def __init__(self, workers: int):
        self.workers = workers
        self.window = 2 * workers
        self.close_fds: tuple = ()
        self.pool = None  # created at the first submission (after the directory lock)

    def _new(self, workers=None):
        return cf.ProcessPoolExecutor(max_workers=workers or self.workers,
                                      initializer=init_worker,
                                      initargs=(os.getpid(), self.close_fds))

    def submit(self, *args):
        if self.pool is None:
            self.pool = self._new()
        return self.pool.submit(execute_run, *args)

    def wait(self, futures, timeout):
        done, _ = cf.wait(futures, timeout=timeout, return_when=cf.FIRST_COMPLETED)
        return done

    def cancel_pending(self, inflight: dict) -> None:
        """Cancel the runs not started; keep those running in ``inflight``."""
        for fut in list(inflight):
            if fut.cancel():
                inflight.pop(fut)

    def restart(self):
        self.close(cancel=True)

    def close(self, cancel=False):
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=cancel)
            self.pool = None


class DaskBackend:
    def __init__(self, scheduler, timeout_s: float):
        try:
            import distributed
        except ImportError:  # pragma: no cover - optional dependency
            raise ConfigError("Dask distributed is not installed; pip install "
                              "'rlvstab[cluster]'", source="--scheduler") from None
        self.distributed = distributed
        if isinstance(scheduler, distributed.Client):
            self.client, self.own = scheduler, False
        else:
            try:
                self.client = distributed.Client(scheduler, timeout=timeout_s,
                                                 set_as_default=False)
            except (OSError, TimeoutError, ValueError, TypeError) as exc:
                raise ConfigError(f"cannot connect to the Dask scheduler within "
                                  f"{timeout_s:g} s ({exc}); give a reachable address such "
                                  "as tcp://host:8786", source="--scheduler",
                                  value=scheduler) from None
            self.own = True
        self._fn = self._fn_future = None  # the run function, scattered once
        threads = sum(self.client.nthreads().values()) or 1
        self.workers = threads
        self.window = max(4, 2 * threads)

    def submit(self, fn, *args):
        """Submit one run; the run function goes to the workers once (scattered)."""
        if self._fn is not fn:
            self._fn, self._fn_future = fn, self.client.scatter(fn, broadcast=True,
                                                                hash=False)
        return self.client.submit(execute_run, self._fn_future, *args, pure=False)

    def cancel_pending(self, inflight: dict) -> None:
        """Cancel every unfinished run on the cluster; keep the finished ones."""
        todo = [f for f in inflight if f.status != "finished"]
        for f in todo:
            inflight.pop(f)
        if todo:
            try:
                self.client.cancel(todo)
            except Exception:  # pragma: no cover - the cluster is going away anyway
                pass

    def check(self, fn, timeout_s: float) -> None:
        """Make sure a worker of the cluster can load ``fn`` (before anything is written)."""
        try:
            self.client.submit(probe, fn, pure=False).result(timeout=timeout_s)
        except Exception as exc:
            self.close()
            raise ConfigError(f"no worker of the cluster could load the run function within "
                              f"{timeout_s:g} s ({type(exc).__name__}: {exc}); is rlvstab (and "
                              "the run function's module) installed on the workers?",
                              source="--scheduler", value=repr(fn)) from None

    def wait(self, futures, timeout):
        try:
            with self.client.as_current():
                done, _ = self.distributed.wait(list(futures), timeout=timeout,
                                                return_when="FIRST_COMPLETED")
        except TimeoutError:
            return set()
        return set(done)

    def close(self, cancel=False):
        if self.own:
            self.client.close()



def run_parallel(backend, pending: list[int], args_of, record) -> None:
    """Bounded-window submission loop; handles crashed workers and Ctrl-C."""
    queue = list(reversed(pending))
    inflight: dict[Any, int] = {}

    def fill():
        while queue and len(inflight) < backend.window:
            k = queue.pop()
            try:
                fut = backend.submit(*args_of(k))
            except cf.process.BrokenProcessPool:
                queue.append(k)
                return True
            inflight[fut] = k
        return False

    try:
        while inflight or queue:
            broken = fill()
            if not broken:
                done = backend.wait(set(inflight), timeout=0.5)
                for fut in sorted(done, key=lambda f: inflight[f]):
                    k = inflight.pop(fut)
                    try:
                        rec, dt = fut.result()
                    except cf.process.BrokenProcessPool:
                        inflight[fut] = k
                        broken = True
                        continue
                    except KeyboardInterrupt:
                        raise
                    except Exception as exc:  # infrastructure failure (e.g. a killed worker)
                        rec, dt = _crash_record(args_of(k), f"{type(exc).__name__}: {exc}"), 0.0
                    record(rec, dt)
            if broken:  # a worker process died: find the culprit among the runs in flight
                suspects = sorted(inflight.values())
                inflight.clear()
                backend.restart()
                _isolate(backend, suspects, args_of, record)
    except KeyboardInterrupt:
        backend.cancel_pending(inflight)
        # record the runs already running when they end (a second Ctrl-C skips this)
        try:
            deadline = time.monotonic() + 30.0
            while inflight and time.monotonic() < deadline:
                for fut in backend.wait(set(inflight), timeout=0.5):
                    k = inflight.pop(fut)
                    try:
                        rec, dt = fut.result()
                    except BaseException:
                        continue
                    record(rec, dt)
        except KeyboardInterrupt:
            pass
        raise


def _crash_record(args, error: str) -> dict:
    fn, inputs, _, seed = args
    return {"run": int(inputs["run"]), "seed": {"entropy": seed, "spawn_key": [int(inputs["run"])]},
            "inputs": _plain_json(inputs), "landed": False, "error": error, "indicators": None,
            "touchdown": None, "trajectory": None}


def _isolate(backend, suspects, args_of, record) -> None:
    """Re-run the runs in flight when a worker process died, one per fresh process."""
    for k in suspects:
        pool = backend._new(1)
        try:
            rec, dt = pool.submit(execute_run, *args_of(k)).result()
        except cf.process.BrokenProcessPool as exc:
            rec, dt = _crash_record(args_of(k), f"worker process died: {exc}"), 0.0
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        record(rec, dt)


