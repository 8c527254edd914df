"""The registry of generated blocks of ``docs/validation.md`` and the runner that builds
them (serially or in worker processes)."""

from __future__ import annotations

from collections.abc import Callable, Iterable

from rlvstab.validation.context import ValidationContext
from rlvstab.validation.control_blocks import control_block, trim_block
from rlvstab.validation.guidance_comparison import guidance_block, q_cap_block
from rlvstab.validation.mission_blocks import (
    baseline_block,
    closed_loop_wind_block,
    launch_block,
    montecarlo_block,
    rtls_scan_block,
    table4_block,
    terminal_block,
    wind_block,
)
from rlvstab.validation.model import Block

__all__ = ["BLOCKS", "run_blocks"]

#: Generated blocks of docs/validation.md, in order; later issues register theirs here.
BLOCKS: dict[str, Callable[[ValidationContext], Block]] = {
    "launch": launch_block, "table4": table4_block, "baseline": baseline_block,
    "winds": wind_block, "terminal": terminal_block, "rtls_scan": rtls_scan_block,
    "control": control_block, "closed_loop_winds": closed_loop_wind_block,
    "trim": trim_block, "guidance": guidance_block,
    "guidance_q_cap": q_cap_block, "montecarlo": montecarlo_block}

#: Blocks that must run in the main process (they start worker processes themselves).
_SERIAL_BLOCKS = ("montecarlo",)


def _run_one_block(name, vehicle, vehicle_path=None, guidance=None):
    try:
        if vehicle is None and vehicle_path is not None:
            from rlvstab.config.loader import load_vehicle
            vehicle = load_vehicle(vehicle_path)
        return name, BLOCKS[name](ValidationContext(vehicle, guidance=guidance))
    except Exception as exc:  # a failed block is reported, the others still run
        return name, exc


def _same_vehicle(vehicle, path) -> bool:
    """True when ``path`` reloads to the same data as ``vehicle`` (by content: a vehicle
    modified after loading keeps its ``input_hash`` but not its content key)."""
    try:
        from rlvstab.config.loader import load_vehicle
        from rlvstab.studies.store import content_key
        return content_key(load_vehicle(path)) == content_key(vehicle)
    except Exception:
        return False


def run_blocks(names: Iterable[str] | None = None, vehicle=None,
               progress: Callable[[str], None] | None = None,
               workers: int | None = None,
               guidance: str | None = None) -> dict[str, Block | Exception]:
    """Compute the named blocks (all by default); returns ``{name: Block or Exception}``.

    Parameters
    ----------
    names : list of str, optional
        Blocks to compute (default: all of :data:`BLOCKS`).
    vehicle : Vehicle, optional
        Default: the embedded reference booster.
    progress : callable, optional
        Called with each block name as it starts (or, in parallel, as it ends).
    workers : int, optional
        Run independent blocks in this many processes (default: serially).
    guidance : str, optional
        Recovery guidance law of the flights that do not name theirs (default: each
        mission file's).
    """
    names = list(names) if names else None
    todo = [n for n in BLOCKS if not names or n in names]
    out = {}
    parallel = [n for n in todo if n not in _SERIAL_BLOCKS]
    # workers reload the vehicle from its file (the loaded object holds read-only views)
    path = getattr(vehicle, "source", None) if vehicle is not None else None
    reloadable = vehicle is None or (path and _same_vehicle(vehicle, path))
    if workers and workers > 1 and len(parallel) > 1 and reloadable:
        import concurrent.futures as cf
        with cf.ProcessPoolExecutor(max_workers=workers) as pool:
            futs = [pool.submit(_run_one_block, n, None, path, guidance) for n in parallel]
            for fut in cf.as_completed(futs):
                name, block = fut.result()
                out[name] = block
                if progress:
                    progress(name)
    else:
        ctx = ValidationContext(vehicle, guidance=guidance)
        for name in parallel:
            if progress:
                progress(name)
            try:
                out[name] = BLOCKS[name](ctx)
            except Exception as exc:  # a failed block is reported, the others still run
                out[name] = exc
    for name in todo:
        if name in _SERIAL_BLOCKS:
            if progress:
                progress(name)
            out[name] = _run_one_block(name, vehicle, guidance=guidance)[1]
    return {n: out[n] for n in todo}
