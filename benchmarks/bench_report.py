"""Benchmark: render time of a synthetic 10-figure report as HTML and PDF, and the real
``rlvstab report`` cold (empty cache) and warm (everything cached).

Run: ``python benchmarks/bench_report.py [--repeat 3]``: the time to draw the figures
(matplotlib -> SVG), to render the HTML (jinja2) and to typeset the PDF (weasyprint), best
of N, with the machine description.  ``--real``: the default ``rlvstab report`` in a fresh
process with an empty temporary ``$RLVSTAB_CACHE`` (cold), then twice again with that
cache (warm), wall times and their ratio in one run (targets: cold <= 60 s, issue 13; warm
<= 5 s), with the cold run's stage lines.  ``--tree DIR`` (repeatable): the same for the rlvstab
sources in each folder (``PYTHONPATH=DIR``; e.g. a worktree of an earlier commit), one
after the other in one run; ``--guidance LAW``: ``rlvstab report --guidance LAW``;
``--cold-only``: no warm runs; ``--no-numba-cache``: the first report after an install,
also without numba's compiled kernels (each tree's ``rlvstab`` and ``templates`` folders
copied, times kept, without numba's cache files into a temporary folder the runs use:
numba's cache lives beside the sources, :mod:`rlvstab.vehicle.compiled`; Python's
bytecode stays, as an install writes it); the warm runs then have the kernels the cold
run compiled.  Results go to ``benchmarks/RESULTS.md`` by hand.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # synthetic fixtures


def synthetic_report(n_figures: int = 10):
    """A report with ``n_figures`` figures of the kinds the real report has."""
    from fixtures.report_results import synthetic_gains, synthetic_trajectory
    from rlvstab.reporting.figures import fig_to_svg
    from rlvstab.reporting.figures.statistics import histogram, scatter_with_ellipse
    from rlvstab.reporting.figures.timehistory import time_history_panels
    from rlvstab.reporting.figures.trim import trim_curves
    from fixtures.report_results import synthetic_trim_case
    from rlvstab.reporting.model import Report, Section

    traj = synthetic_trajectory("drl", n=3900)  # a full mission at 10 Hz
    t, c = traj.time_s, traj.columns
    ga = synthetic_gains(3900)
    g = {"t_s": ga.columns["t_s"], "kp": ga.schedule.kp, "kd": ga.schedule.kd}
    rng = np.random.default_rng(0)
    makers = [
        lambda: time_history_panels(
            [{"ylabel": "Angle (deg)", "series": [(t, np.degrees(c["theta_rad"]), "θ", None),
                                                  (t, np.degrees(c["alpha_eff_rad"]), "α_eff",
                                                   None)]},
             {"ylabel": "Thrust T (kN)", "series": [(t, c["thrust_n"] / 1e3, "T", None)]},
             {"ylabel": "Mass (t)", "yscale": "log",
              "series": [(t, c["mass_kg"] / 1e3, None, None)]},
             {"ylabel": "Position from base (m)", "series": [(t, c["x_cp_m"], "x_CP", None),
                                                             (t, c["x_cg_m"], "x_CG", None)]}],
            phases=traj.phases),
        lambda: time_history_panels([{"ylabel": "k_p (1/s²)",
                                      "series": [(g["t_s"], g["kp"], None, None)]},
                                     {"ylabel": "k_d (1/s)",
                                      "series": [(g["t_s"], g["kd"], None, None)]}],
                                    phases=traj.phases),
        lambda: trim_curves(synthetic_trim_case(335.0, "max Qα").analysis.curves.to_list(),
                            [("1", 22.0, 0.0)], 40, 15),
        lambda: scatter_with_ellipse(rng.normal(0, .03, 1000), rng.normal(0, .02, 1000)),
        lambda: histogram(np.abs(rng.normal(1, 1, 1000)), "Touchdown speed (m/s)", threshold=3.5),
    ]
    t0 = time.perf_counter()
    sec = Section("bench", "Benchmark section")
    for i in range(n_figures):
        sec.paragraph(f"Paragraph {i} " + "text " * 60)
        sec.figure(f"Figure of kind {i % len(makers)}.", fig_to_svg(makers[i % len(makers)]()))
        sec.table(f"Table {i}.", ["a", "b", "c"], [[k, k * 0.5, "x"] for k in range(8)])
    t_fig = time.perf_counter() - t0
    return Report("Benchmark report", "synthetic", {"figures": n_figures}, [sec]), t_fig


def _timed_report(out: str, cache: str, tree: str | None = None, extra=()) -> tuple:
    """(wall s, CPU s of the command and its worker processes, stage lines) of one
    ``rlvstab report`` (sources of ``tree`` if given)."""
    import resource
    import subprocess
    env, cwd = dict(os.environ, RLVSTAB_CACHE=cache), None
    if tree:  # python -m puts the working folder first on sys.path: run from the tree
        env["PYTHONPATH"] = cwd = str(Path(tree).resolve())
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "rlvstab", "report", "--out", out, *extra],
                          check=True, env=env, cwd=cwd, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    stages = [ln for ln in proc.stderr.splitlines() if ln.startswith("[")]
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime), stages


ROOT = Path(__file__).resolve().parents[1]


def fresh_copy(tree: str | None, folder: str) -> str:
    """``tree``'s (default: this checkout's) ``rlvstab`` and ``templates`` folders copied
    into ``folder`` (file times kept: the bytecode stays valid) without numba's cache
    (``numba-*`` folders, ``*.nbi`` / ``*.nbc`` files): the sources as an install leaves
    them.  Returns ``folder``."""
    import shutil
    src = Path(tree).resolve() if tree else ROOT
    for name in ("rlvstab", "templates"):
        if (src / name).is_dir():
            shutil.copytree(src / name, Path(folder) / name,
                            ignore=shutil.ignore_patterns("numba-*", "*.nbi", "*.nbc"))
    return folder


def real_report(trees=(None,), guidance=None, cold_only=False, keep=None,
                no_numba_cache=False) -> None:
    """Cold and warm wall times of the default ``rlvstab report`` (for each source tree;
    ``keep``: a folder the cold run's HTML is copied to, ``<i>-<tree name>.html``, to
    compare the reports of two trees; ``no_numba_cache``: each tree run from a
    :func:`fresh_copy`, numba compiling its kernels in the cold run)."""
    import shutil
    import tempfile
    extra = ("--guidance", guidance) if guidance else ()
    print(f"machine: {platform.machine()} {os.cpu_count()} cpus, python "
          f"{platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
          f"; rlvstab report{' ' + ' '.join(extra) if extra else ''}"
          f"{'; numba cache removed (fresh copies of the sources)' if no_numba_cache else ''}")
    for i, tree in enumerate(trees):
        with tempfile.TemporaryDirectory() as tmp:
            cache, out = os.path.join(tmp, "cache"), os.path.join(tmp, "out")
            run_tree = tree
            if no_numba_cache:
                run_tree = fresh_copy(tree, os.path.join(tmp, "src"))
            load0 = os.getloadavg()[0]
            cold, cold_cpu, stages = _timed_report(out, cache, run_tree, extra)
            load1 = os.getloadavg()[0]
            if keep:
                Path(keep).mkdir(parents=True, exist_ok=True)
                for f in Path(out).glob("*.html"):
                    shutil.copy(f, Path(keep) / f"{i}-{Path(tree or '.').resolve().name}.html")
            if not cold_only:
                warm, warm_cpu, _ = min(_timed_report(out, cache, run_tree, extra)
                                        for _ in range(2))
            size = sum(f.stat().st_size for f in Path(cache).rglob("*") if f.is_file())
        print(f"sources: {tree or 'this checkout'}; load average {load0:.1f} -> {load1:.1f} "
              "(cold run)")
        print(f"  rlvstab report, cold (empty cache): {cold:.1f} s wall, {cold_cpu:.1f} s CPU")
        for line in stages:
            print(f"    {line}")
        if not cold_only:
            print(f"  rlvstab report, warm (best of 2):   {warm:.1f} s wall, {warm_cpu:.1f} s "
                  f"CPU  (cold / warm = {cold / warm:.0f}x wall, {cold_cpu / warm_cpu:.0f}x "
                  "CPU)")
        print(f"  cache size after the runs:          {size / 1e6:.1f} MB")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--figures", type=int, default=10)
    ap.add_argument("--real", action="store_true",
                    help="time the real rlvstab report, cold and warm")
    ap.add_argument("--tree", action="append", default=None,
                    help="with --real: rlvstab sources to time (repeatable; default: these)")
    ap.add_argument("--guidance", default=None, help="with --real: rlvstab report --guidance")
    ap.add_argument("--cold-only", action="store_true", help="with --real: no warm runs")
    ap.add_argument("--keep", default=None,
                    help="with --real: copy each cold run's HTML into this folder")
    ap.add_argument("--no-numba-cache", action="store_true",
                    help="with --real: run fresh copies of the sources (numba compiles its "
                         "kernels: the first report after an install)")
    a = ap.parse_args()
    if a.real:
        real_report(a.tree or (None,), a.guidance, a.cold_only, a.keep, a.no_numba_cache)
        return
    from rlvstab.reporting.pdf import html_to_pdf, pdf_page_count
    from rlvstab.reporting.render import render_html
    html_to_pdf("<p>warm-up</p>")  # import and font set-up not counted
    best = {"figures": np.inf, "html": np.inf, "pdf": np.inf}
    for _ in range(a.repeat):
        rep, t_fig = synthetic_report(a.figures)
        best["figures"] = min(best["figures"], t_fig)
        t0 = time.perf_counter()
        render_html(rep)
        best["html"] = min(best["html"], time.perf_counter() - t0)
        t0 = time.perf_counter()
        pdf = html_to_pdf(render_html(rep, svg_mode="img"))
        best["pdf"] = min(best["pdf"], time.perf_counter() - t0)
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cpus, "
          f"python {platform.python_version()}, {time.strftime('%Y-%m-%d')}")
    print(f"synthetic report: {a.figures} figures, {a.figures} tables, "
          f"{pdf_page_count(pdf)} PDF pages; best of {a.repeat}")
    print(f"  figures (matplotlib -> SVG): {best['figures']:.2f} s "
          f"({best['figures'] / a.figures * 1e3:.0f} ms per figure)")
    print(f"  HTML (jinja2, inline SVG):   {best['html']:.3f} s")
    print(f"  PDF (weasyprint):            {best['pdf']:.2f} s")


if __name__ == "__main__":
    main()
