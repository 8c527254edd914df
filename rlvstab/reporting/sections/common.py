"""Helpers the section builders share: section shells, figures, number formats, landing
criteria, trajectory columns and flight-phase line styles."""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from rlvstab.reporting.model import Cell, Failure, Section

__all__ = ["DEG", "is_failure", "error_text", "start", "add_figure", "num", "fmt", "decimals",
           "column", "prefixed", "event_list", "split_by_phase", "phase_styles", "phase_caption",
           "event_caption", "column_texts", "LANDING_DECIMALS",
           "LANDING_LIMITS", "landing_cells", "landed_cell", "landing_caption"]

DEG = 180.0 / math.pi


def is_failure(result) -> bool:
    """True for a :class:`Failure` or an exception instance."""
    return isinstance(result, (Failure, BaseException))


def error_text(result) -> str:
    """The error message of a Failure or an exception."""
    if isinstance(result, Failure):
        return result.error
    return Failure.from_exception(result).error


def start(key: str, title: str, result) -> Section | None:
    """The section shell: None when absent, failed when the result is a failure."""
    if result is None:
        return None
    if is_failure(result):
        return Section(key, title, "failed", error=error_text(result))
    return Section(key, title)


def add_figure(section: Section, caption: str, build: Callable, key: str | None = None):
    """Build a figure and add it; an empty figure marks the section failed instead."""
    from rlvstab.reporting.figures import EmptyFigureError, fig_to_svg
    try:
        fig = build()
    except EmptyFigureError as exc:
        section.paragraph(f"Figure not drawn ({caption.rstrip('.')}): {exc}.", "warning")
        section.fail(f"figure not drawn: {exc}")
        return None
    section.figure(caption, fig_to_svg(fig), key)
    return fig


def num(v) -> float:
    """``float(v)``, NaN when ``v`` is None or not a number."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def decimals(s: str) -> int:
    """Decimals of a number written as text (``"4.98"`` -> 2)."""
    return len(s.split(".")[1]) if "." in s else 0


def fmt(v, n_decimals: int) -> str:
    """A number with ``n_decimals`` decimals and a true minus sign; "n/a" or "–" if none."""
    x = num(v)
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    if not math.isfinite(x):
        return "n/a" if v is not None else "–"
    return f"{x:.{n_decimals}f}".replace("-", "−")


def column_texts(values, significant: int = 3) -> list:
    """One format for a whole table column: fixed decimals giving ``significant`` digits
    to its largest magnitude, or, when the column spans more than three decades,
    scientific notation with ``significant`` digits for every entry (no 0.001661 beside
    9.300e-05 in one column)."""
    x = np.asarray([num(v) for v in values], float)
    fin = np.abs(x[np.isfinite(x) & (x != 0)])
    if not fin.size:
        return [fmt(v, 0) for v in x]
    if fin.max() / fin.min() > 1e3:
        return [f"{v:.{significant - 1}e}".replace("-", "−") if math.isfinite(v) and v != 0
                else fmt(v, 0) for v in x]
    dec = max(0, significant - 1 - int(math.floor(math.log10(fin.max()))))
    return [fmt(v, dec) for v in x]


# --------------------------------------------------------------------- trajectories ----
def column(traj, name: str):
    """Column ``name`` of a Trajectory as a float array, None when it has no such column."""
    if name not in traj.columns:
        return None
    return np.asarray(traj.columns[name], float).ravel()


def prefixed(traj, prefix: str, suffix: str = "") -> dict:
    """Columns whose name starts with ``prefix`` (and ends with ``suffix``), sorted."""
    return {n: np.asarray(traj.columns[n], float).ravel() for n in sorted(traj.columns)
            if n.startswith(prefix) and n.endswith(suffix)}


def event_list(traj) -> list:
    """``[(name, t_s)]`` of the trajectory's events with a finite time."""
    return [(k, float(v)) for k, v in traj.events.items()
            if v is not None and math.isfinite(num(v))]


def _phase_style(name: str) -> str:
    n = name.lower()
    if "launch" in n or "ascent" in n:
        return "-."
    if "recovery" in n or "landing" in n or "terminal" in n or "descent" in n:
        return "-"
    return "--"


def split_by_phase(traj, x, y, label, colour, use_phases=True):
    """Series pieces of y(x), one line style per flight phase (as the paper's Figs. 10-11)."""
    if not use_phases or not traj.phases:
        return [(x, y, label, {"color": colour})]
    t = np.asarray(traj.time_s, float)
    out = []
    first = True
    for name, t0, t1 in traj.phases:
        m = (t >= t0) & (t <= t1)
        if m.sum() < 2:
            continue
        out.append((x[m], y[m], label if first else None,
                    {"color": colour, "linestyle": _phase_style(name)}))
        first = False
    return out or [(x, y, label, {"color": colour})]


def event_caption(events) -> str:
    """Caption sentence naming the dotted vertical lines of the events ``[(name, t_s)]``."""
    named = [(str(n).removesuffix("_s").replace("_", " "), t)
             for n, t in sorted(events, key=lambda e: e[1])]
    names = [f"{'MECO' if n == 'meco' else n} ({t:.0f} s)" for n, t in named
             if not n.endswith(" start")]
    if not names:
        return ""
    starts = " and the starts of the phases" if len(names) < len(named) else ""
    return f" Dotted vertical lines: {', '.join(names)}{starts}."


def phase_styles(traj) -> list:
    """``[(line style, "phase, phase")]``: the phases drawn in each line style, in flight
    order (a phase flown twice is named once)."""
    groups = {}
    for name, _, _ in traj.phases or ():
        names = groups.setdefault(_phase_style(name), [])
        if name not in names:
            names.append(name)
    return [(ls, ", ".join(names)) for ls, names in groups.items()]


def phase_caption(traj) -> str:
    """Caption sentence naming the line style of each phase ("" without phases)."""
    if not traj.phases:
        return ""
    words = {"-.": "dash-dotted", "--": "dashed", "-": "solid"}
    parts = [f"{words[ls]} {names}" for ls, names in phase_styles(traj)]
    return (" Colours are the quantities; line styles the phases: " + "; ".join(parts)
            + " (grey in the legend).")


# ------------------------------------------------------------------ landing criteria ---
#: Touchdown indicator -> the MissionConfig field (the mission file's ``[landing]``) that
#: bounds it.
LANDING_LIMITS = (("touchdown_vz_mps", "landing_vz_max_mps"),
                  ("touchdown_vxy_mps", "landing_vxy_max_mps"),
                  ("touchdown_rxy_m", "landing_rxy_max_m"))


#: Decimals of each touchdown indicator in the landing tables (one precision per column).
LANDING_DECIMALS = {"touchdown_vz_mps": 2, "touchdown_vxy_mps": 2, "touchdown_rxy_m": 3}


def landing_cells(recovery: dict, mission) -> list:
    """|v_z|, |v_xy|, |r_xy| and the propellant margin, each judged against the mission's
    landing criteria (no judgement when the mission is unknown)."""
    cells = []
    for key, limit_field in LANDING_LIMITS:
        v = abs(num(recovery.get(key)))
        status = None
        if math.isfinite(v) and mission is not None:
            status = "pass" if v <= getattr(mission, limit_field) else "fail"
        cells.append(Cell(fmt(v, LANDING_DECIMALS[key]), status))
    m = num(recovery.get("propellant_margin_pct"))
    cells.append(Cell(fmt(m, 2), None if not math.isfinite(m) else ("pass" if m > 0 else "fail")))
    return cells


def landed_cell(indicators: dict) -> Cell:
    """The mission's own landed / not landed verdict."""
    landed = indicators.get("landed")
    if landed is None:
        return Cell("–")
    return Cell("landed" if landed else "not landed", "pass" if landed else "fail")


def landing_caption(missions) -> str:
    """Caption of a landing table from the criteria of the missions it shows."""
    crit = sorted({tuple(getattr(m, f) for _, f in LANDING_LIMITS) for m in missions
                   if m is not None})
    if len(crit) != 1:
        return "Landing criteria of each mission's file, with propellant left."
    vz, vxy, rxy = crit[0]
    return (f"Landing criteria: touchdown within {vz:g} m/s vertical, {vxy:g} m/s "
            f"horizontal, {rxy:g} m of the pad centre, with propellant left.")
