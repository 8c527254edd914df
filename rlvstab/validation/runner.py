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

__all__ = ["BLOCKS", "run_blocks", "block_pool", "submit_blocks", "order_blocks",
           "reloadable_path"]

#: Generated blocks of docs/validation.md, in order; later issues register theirs here.
BLOCKS: dict[str, Callable[[ValidationContext], Block]] = {
    "launch": launch_block, "table4": table4_block, "baseline": baseline_block,
    "winds": wind_block, "terminal": terminal_block, "rtls_scan": rtls_scan_block,
    "control": control_block, "closed_loop_winds": closed_loop_wind_block,
    "trim": trim_block, "guidance": guidance_block,
    "guidance_q_cap": q_cap_block, "montecarlo": montecarlo_block}

#: Blocks that must run in the main process (they start worker processes themselves).
_SERIAL_BLOCKS = ("montecarlo",)

#: Order in which worker processes take the blocks: the longest first (CPU seconds on a
#: 2-core machine, cold, 2026-12-23: guidance 28 of which 13 and 15 in the convex
#: flights, winds 6.7, rtls_scan 6.5, terminal 4.7), those reading the closed loop (which
#: the report's main process flies meanwhile) last; blocks not named keep their registry
#: order.  With a disk cache the flights of the blocks of :data:`FLIGHT_CASES` are tasks
#: of their own, ahead of every block, and the blocks then read them.
_COST_ORDER = ("guidance", "guidance_q_cap", "closed_loop_winds", "winds", "rtls_scan",
               "terminal", "baseline", "launch", "table4", "control", "trim")


def _flight_cases():
    from rlvstab.validation import guidance_comparison as gc
    from rlvstab.validation import mission_blocks as mb
    return {"guidance": (gc.comparison_cases, gc.comparison_flight),
            "rtls_scan": (mb.rtls_scan_cases, mb.rtls_scan_flight),
            "winds": (mb.wind_cases, mb.wind_flight),
            "terminal": (mb.terminal_cases, mb.terminal_flight)}


#: Blocks whose flights are listed (``cases(ctx) -> [case]``) and flown one by one
#: (``flight(ctx, case) -> MissionResult``) by the block itself: the report flies them as
#: tasks of their own ahead of the blocks (two workers share a block's flights), in this
#: order (the guidance comparison's convex flights, 12-15 s each, first).
FLIGHT_CASES = ("guidance", "rtls_scan", "winds", "terminal")


def _disk(folder, wait=True):
    if folder is None:
        return None
    from rlvstab.cache import DiskCache
    return DiskCache(folder, wait=wait)


def _context(vehicle, vehicle_path, guidance, disk_folder, wait=True):
    if vehicle is None and vehicle_path is not None:
        from rlvstab.config.loader import load_vehicle
        vehicle = load_vehicle(vehicle_path)
    # a memo of its own on the shared disk cache (flights, plans, schedules: each computed
    # once among the processes, read by the others)
    return ValidationContext(vehicle, guidance=guidance, disk=_disk(disk_folder, wait))


def _run_one_block(name, vehicle, vehicle_path=None, guidance=None, disk_folder=None):
    try:
        return name, BLOCKS[name](_context(vehicle, vehicle_path, guidance, disk_folder))
    except Exception as exc:  # a failed block is reported, the others still run
        return name, exc


def _preflight(block, index, vehicle_path, guidance, disk_folder):
    """Fly flight ``index`` of ``block``'s :data:`FLIGHT_CASES` into the disk cache,
    unless it is there or another process is flying it or something it needs (the
    report's main process: its mission stages' flights are the winds block's no-wind
    ones); a failure is left to the block, which flies it again and reports it."""
    from rlvstab.cache import EntryBusy
    try:
        ctx = _context(None, vehicle_path, guidance, disk_folder, wait=False)
        cases, flight = _flight_cases()[block]
        flight(ctx, cases(ctx)[index])
    except EntryBusy:
        pass
    except Exception:  # noqa: BLE001 - the block meets the same error and reports it
        pass
    return None


def order_blocks(names, preflights: bool = False) -> list:
    """``names`` in the order the workers take them (:data:`_COST_ORDER`; with
    ``preflights``, the blocks of :data:`FLIGHT_CASES` just before the closed-loop ones:
    their flights are flown ahead)."""
    rank = {n: i for i, n in enumerate(_COST_ORDER)}
    if preflights:
        late = rank.get("control", len(rank)) - 0.5
        rank.update({n: late for n in FLIGHT_CASES})
    return sorted(names, key=lambda n: rank.get(n, -1))


def submit_blocks(pool, names, vehicle_path=None, guidance=None, disk_folder=None,
                  vehicle=None) -> dict:
    """Submit the blocks ``names`` (and, with a disk cache, the flights of their
    :data:`FLIGHT_CASES` first, one task each) to a process pool made by
    :func:`block_pool`: ``{name: Future of (name, Block or Exception)}``, the longest
    first.  ``vehicle``: the loaded vehicle of ``vehicle_path`` (to list the flights;
    default: loaded here)."""
    names = order_blocks(names, preflights=disk_folder is not None)
    if disk_folder is not None:
        ctx = _context(vehicle, vehicle_path, guidance, None)
        cases = _flight_cases()
        for n in FLIGHT_CASES:
            if n in names:
                for i in range(len(cases[n][0](ctx))):
                    pool.submit(_preflight, n, i, vehicle_path, guidance, disk_folder)
    return {n: pool.submit(_run_one_block, n, None, vehicle_path, guidance, disk_folder)
            for n in names}


def block_pool(workers: int):
    """A process pool for :func:`submit_blocks`."""
    import concurrent.futures as cf
    return cf.ProcessPoolExecutor(max_workers=workers)


def reloadable_path(vehicle):
    """The file the worker processes reload ``vehicle`` from (None: the embedded booster),
    or ``False`` when it cannot be reloaded as it is (modified after loading)."""
    path = getattr(vehicle, "source", None) if vehicle is not None else None
    if vehicle is None or (path and _same_vehicle(vehicle, path)):
        return path
    return False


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
               guidance: str | None = None, disk=None) -> dict[str, Block | Exception]:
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
    disk : DiskCache, optional
        Disk cache shared by the blocks and their workers (flights, recovery plans,
        schedules, first plans: each computed once); default: none.
    """
    names = list(names) if names else None
    todo = [n for n in BLOCKS if not names or n in names]
    out = {}
    parallel = [n for n in todo if n not in _SERIAL_BLOCKS]
    # workers reload the vehicle from its file (the loaded object holds read-only views)
    path = reloadable_path(vehicle)
    folder = None if disk is None else str(disk.folder)
    if workers and workers > 1 and len(parallel) > 1 and path is not False:
        import concurrent.futures as cf
        with block_pool(workers) as pool:
            futs = submit_blocks(pool, parallel, path, guidance, folder)
            for fut in cf.as_completed(futs.values()):
                name, block = fut.result()
                out[name] = block
                if progress:
                    progress(name)
    else:
        ctx = ValidationContext(vehicle, guidance=guidance, disk=disk)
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
