"""``rlvstab report``: run the analyses and write the stability report (HTML and PDF).

The analyses are the stages of :mod:`rlvstab.reporting.pipeline`; this command parses the
arguments, runs them with one progress line per stage on stderr (``[2/9] drl mission ...
done in 1.2 s``), writes the files (atomically, only once everything is rendered) and
sets the exit status.  A stage that raises becomes a failed section (its error in a
marked box); the report is still written and the command exits 1.  A
:class:`~rlvstab.errors.ConfigError` from the inputs (vehicle file, flags) propagates:
one line, exit 2, nothing written.
"""

from __future__ import annotations

import sys
import time

from rlvstab.cli import add_vehicle_argument
from rlvstab.commands.common import add_guidance_argument
from rlvstab.errors import ConfigError

NAME = "report"
HELP = "run the analyses and write the stability report (HTML and PDF)"
DESCRIPTION = ("Run (or reuse cached) analyses — DRL and RTLS missions, gain schedule and "
               "stability margins, closed-loop DRL, Q-alpha wind sweep, trim with corner "
               "cases, optional Monte-Carlo — and write reports/<mission>-stability.html and "
               ".pdf with figures, tables, page numbers and a table of contents.")

EXIT_OK, EXIT_FAILED = 0, 1


def _count(text) -> int:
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
    add_guidance_argument(p)
    add_vehicle_argument(p)


def options_from_args(args):
    """Checked :class:`~rlvstab.reporting.pipeline.ReportOptions` of the arguments."""
    from rlvstab.reporting import pipeline  # not at start-up: every command imports this
    if not args.wn > 0:
        raise ConfigError(f"must be > 0 rad/s, got {args.wn}", source="--wn", value=args.wn)
    if not args.zeta > 0:
        raise ConfigError(f"must be > 0, got {args.zeta}", source="--zeta", value=args.zeta)
    argv = sys.argv[2:] if len(sys.argv) > 2 and sys.argv[1] == NAME else []
    return pipeline.ReportOptions(mission=args.mission, wn_radps=args.wn, zeta=args.zeta,
                                  mc_runs=_count(args.mc_runs), vehicle_path=args.vehicle,
                                  command=" ".join(["rlvstab report"] + argv),
                                  out_dir=str(args.out), guidance=args.guidance)


class _Progress:
    """``[i/n] name ... done in 1.2 s`` lines on stderr."""

    def __init__(self, n: int):
        self.n, self.i = n, 0

    def start(self, name: str) -> None:
        self.i += 1
        print(f"[{self.i}/{self.n}] {name} ...", end=" ", file=sys.stderr, flush=True)

    def end(self, stage, seconds: float, failure) -> None:
        if isinstance(failure, ConfigError):
            text = "invalid input"
        elif isinstance(failure, KeyboardInterrupt):
            text = "interrupted"
        elif failure is not None:
            text = f"FAILED in {seconds:.1f} s: {failure.error.splitlines()[0][:160]}"
        else:
            text = f"done in {seconds:.1f} s"
        print(text, file=sys.stderr, flush=True)


def _cached_document(ctx, formats):
    """``(key, hit)``: the document cache key and the cached ``{"files", "failed"}``
    (None: off, a miss, or the inputs stage failed)."""
    from rlvstab.reporting import pipeline
    from rlvstab.reporting.results import ReportInputs
    if ctx.disk is None or not isinstance(ctx.results.inputs, ReportInputs):
        return None, None
    try:
        key = pipeline.document_key(ctx, formats)
    except TypeError:  # inputs without a content key: not cached
        return None, None
    return key, ctx.disk.load_object(key)


def _render(ctx, stages, formats, out_dir, progress, failures: dict) -> tuple:
    """Run the stages after the inputs, assemble and render: ``(files, failed names)``."""
    from rlvstab.reporting import pipeline
    from rlvstab.reporting.render import render_files
    failures.update(pipeline.run_stages(ctx, stages, lambda st: progress.start(st.name),
                                        progress.end))
    progress.start(f"report ({'+'.join(formats)})")
    t0 = time.perf_counter()
    report = pipeline.assemble(ctx)
    files = render_files(report, formats, base_url=str(out_dir.resolve()))
    progress.end(None, time.perf_counter() - t0, None)
    return files, list(failures) or [s.title for s in report.failed_sections]


def run(args) -> int:
    """Entry point: run the stages (or take the cached report), write the report, exit 1
    if any stage failed."""
    from rlvstab.commands.outputs import check_output_path
    from rlvstab.reporting import pipeline
    from rlvstab.reporting.render import write_files
    options = options_from_args(args)
    formats = ("html", "pdf") if args.format == "both" else (args.format,)
    out_dir = check_output_path(args.out, "--out", kind="dir")
    for fmt in formats:
        check_output_path(out_dir / f"{options.mission}-stability.{fmt}", "--out")
    ctx = pipeline.PipelineContext(options)
    stages = pipeline.build_stages(options)
    progress = _Progress(len(stages) + 1)  # + rendering
    failures = pipeline.run_stages(ctx, stages[:1], lambda st: progress.start(st.name),
                                   progress.end)
    key, hit = _cached_document(ctx, formats)
    if hit is not None:
        progress.i = len(stages)
        progress.start(f"report ({'+'.join(formats)})")
        print("cached (same inputs, options and code)", file=sys.stderr, flush=True)
        files, failed = hit["files"], hit["failed"]
    else:
        files, failed = _render(ctx, stages[1:], formats, out_dir, progress, failures)
        if key is not None and not failed:
            ctx.disk.save_object(key, {"files": files, "failed": failed})
    written = write_files(files, out_dir, f"{options.mission}-stability")
    for p in written.values():
        print(f"wrote {p}", file=sys.stderr)
    if failed:
        print(f"rlvstab report: {len(failed)} analysis stage(s) failed: {', '.join(failed)} "
              "(marked in the report)", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK
