"""The report's validation blocks started in worker processes as soon as the inputs are
loaded (Stage.start), collected by their stage, on the report's disk cache."""

from __future__ import annotations

import os
import time

import pytest

from rlvstab.cache import DiskCache
from rlvstab.reporting import pipeline
from rlvstab.validation import runner
from rlvstab.validation.model import Block


def test_start_hooks_run_once_when_the_inputs_are_loaded():
    from rlvstab.reporting.results import ReportInputs
    inputs = ReportInputs(vehicle=None, missions={}, parameters={})
    calls = []

    def rec(name, value=None):
        def run(ctx):
            calls.append(name)
            return value
        return run

    def failing_start(ctx):
        calls.append("b-start")
        raise RuntimeError("no workers here")
    ctx = pipeline.PipelineContext(pipeline.ReportOptions(), disk=None)
    stages = [pipeline.Stage("inputs", "inputs", rec("inputs", inputs)),
              pipeline.Stage("a", "gains", rec("a")),
              pipeline.Stage("b", "trim", rec("b"), start=failing_start),
              pipeline.Stage("v", "validation", rec("v"), start=rec("v-start"))]
    assert pipeline.run_stages(ctx, stages[:1]) == {}
    assert pipeline.run_stages(ctx, stages[1:]) == {}     # as the report command runs them
    assert calls == ["inputs", "b-start", "v-start", "a", "b", "v"]
    pipeline.run_stages(ctx, stages[1:])
    assert calls.count("v-start") == 1                    # once per context


def _fake_block(name):
    def block(ctx):
        time.sleep(0.3)
        return Block(name, name, ["pid", "disk", "memo on disk"],
                     [(os.getpid(), str(ctx.disk.folder) if ctx.disk else "-",
                       ctx.store.disk is not None)])
    return block


@pytest.fixture
def fake_blocks(monkeypatch):
    """Three cheap blocks in place of the real ones, and none of the real blocks' flights
    flown ahead (the workers are forked: they see them too)."""
    saved = dict(runner.BLOCKS)
    runner.BLOCKS.clear()
    runner.BLOCKS.update({n: _fake_block(n) for n in ("launch", "winds", "trim")})
    monkeypatch.setattr(runner, "FLIGHT_CASES", ())
    monkeypatch.setattr(pipeline, "COMPILED_AHEAD", ())   # no numba kernels to compile
    yield list(runner.BLOCKS)
    runner.BLOCKS.clear()
    runner.BLOCKS.update(saved)


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores for the workers")
def test_validation_blocks_run_in_workers_on_the_report_cache(tmp_path, fake_blocks):
    disk = DiskCache(tmp_path / "cache")
    ctx = pipeline.PipelineContext(pipeline.ReportOptions(), disk=disk)
    ctx.results.inputs = pipeline.stage_inputs(ctx)
    pipeline.start_validation(ctx)
    assert "validation tables" in ctx.background
    tables = pipeline.stage_validation(ctx)
    assert list(tables.blocks) == fake_blocks and not ctx.background
    for block in tables.blocks.values():
        pid, folder, memo_on_disk = block.rows[0]
        assert pid != os.getpid() and folder == str(disk.folder) and memo_on_disk
    assert "configuration" in ctx.prebuilt          # drawn while the workers ran
    again = pipeline.PipelineContext(pipeline.ReportOptions(), disk=disk)
    again.results.inputs = pipeline.stage_inputs(again)
    pipeline.start_validation(again)                # every block cached: no workers
    assert not again.background
    assert pipeline.stage_validation(again).blocks["winds"].rows == tables.blocks["winds"].rows
    assert again.cache_hits == [f"validation block {n}" for n in fake_blocks]


def test_workers_compile_the_numba_kernels_first(monkeypatch, fake_blocks):
    """The workers' first tasks compile (or load) the numba kernels, one each, before any
    block: the perfect-attitude step every process needs within seconds and the closed
    loop's step the main process needs after its first flight (which it would otherwise
    compile itself, on the report's longest chain)."""
    submitted = []

    class Pool:
        def submit(self, fn, *args):
            submitted.append((fn, args))
            return None

        def shutdown(self, **kw):
            pass
    monkeypatch.setattr(runner, "block_pool", lambda workers: Pool())
    monkeypatch.setattr(pipeline, "COMPILED_AHEAD", ("translational", "booster"))
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    ctx = pipeline.PipelineContext(pipeline.ReportOptions(), disk=None)
    ctx.results.inputs = pipeline.stage_inputs(ctx)
    pipeline.start_validation(ctx)
    assert [(fn, args[0]) for fn, args in submitted[:2]] == [
        (pipeline.compile_ahead, "translational"), (pipeline.compile_ahead, "booster")]
    assert [args[0] for fn, args in submitted[2:]] == runner.order_blocks(fake_blocks)
    ctx.background.clear()


def test_worker_order_puts_the_long_blocks_first_and_the_closed_loop_ones_last():
    names = ["launch", "table4", "baseline", "winds", "terminal", "rtls_scan", "control",
             "trim", "guidance"]
    order = runner.order_blocks(names)
    assert order[0] == "guidance" and order[-2:] == ["control", "trim"]
    # their flights flown ahead as tasks of their own, the blocks that list them are short
    order = runner.order_blocks(names, preflights=True)
    assert order[-2:] == ["control", "trim"]
    assert set(order[-6:-2]) == set(runner.FLIGHT_CASES)


def test_listed_flights_are_the_blocks_flights():
    """What the report flies ahead of a block (its FLIGHT_CASES) is what the block flies:
    the same flights, by the same function."""
    from rlvstab.validation import ValidationContext
    from rlvstab.validation import mission_blocks as mb
    ctx = ValidationContext(guidance="convex")
    flown = []

    def fake_fly(vehicle, mission, **kwargs):
        flown.append((mission.name, mission.pad.offset_downrange_m,
                      vehicle.engine.thrust_min_n, mission.recovery.guidance))
        raise RuntimeError("stop")
    ctx.fly = fake_fly
    cases = mb.rtls_scan_cases(ctx)
    assert len(cases) == 8
    for case in cases:
        with pytest.raises(RuntimeError, match="stop"):
            mb.rtls_scan_flight(ctx, case)
    # the scan is the CTV's whatever the context's law (the convex law places its pad)
    assert flown == [("rtls", off, floor, "ctv-drag") for floor, off in cases]
    with pytest.raises(RuntimeError, match="stop"):
        mb.rtls_scan_block(ctx)                   # the block: the first of the same list
    assert flown[-1] == flown[0]
    assert [c for c in mb.wind_cases(ctx) if c[1] == "none"] == [("drl", "none", None),
                                                                 ("rtls", "none", None)]
    assert len(mb.terminal_cases(ctx)) == 16


def test_the_reports_mission_and_its_closed_loop_come_first():
    """The longest chain (the report's mission, its closed loop) runs before the other
    mission, whose flight a worker takes meanwhile; the missions are still shown DRL
    first."""
    from rlvstab.reporting.results import ReportResults
    for mission, other in (("drl", "rtls"), ("rtls", "drl")):
        names = [s.name for s in pipeline.build_stages(pipeline.ReportOptions(mission=mission))]
        assert names[:4] == ["inputs", f"{mission} mission", f"closed-loop {mission}",
                             f"{other} mission"]
    res = ReportResults()
    pipeline._store(res, "missions.rtls", "R")
    pipeline._store(res, "missions.drl", "D")
    assert list(res.missions) == ["drl", "rtls"]
