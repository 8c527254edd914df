"""Report figures: matplotlib only here, never pyplot (no global state).

Every figure function takes result data (plain arrays / dicts), an optional ``ax`` to draw
into, and returns the :class:`matplotlib.figure.Figure`; :func:`fig_to_svg` turns it into
the SVG string a :class:`~rlvstab.reporting.model.Figure` holds.

House style (:data:`STYLE`): A4 text width (6.7 in), fonts >= 8 pt at that width, light
grid, colour-blind-safe cycle (Okabe-Ito), units in parentheses on every axis label
(enforced by :func:`require_unit`; dimensionless quantities use "(-)").

Robustness: NaN and inf are dropped point by point; a panel or figure left without any
finite data raises :class:`EmptyFigureError` (an empty figure must never appear in a
report; the section builders catch it and mark the section).

Families (one module each): :mod:`.timehistory` (time histories with flight phases),
:mod:`.xy` (curves in any plane), :mod:`.statistics` (scatter with covariance ellipse,
histogram), :mod:`.trim` (trim curves of Eq. 56), :mod:`.family` (curve families over a
parameter, e.g. the Q-alpha wind sweep), :mod:`.stability` (s-plane pole maps),
:mod:`.montecarlo` (the campaign figures of Fig. 12 that ``rlvstab montecarlo`` writes).

Files: :func:`save_figure` is the one way a figure reaches a file (every command that
writes a plot uses it: format from the extension, atomic write).
"""

from __future__ import annotations

import functools
import io
import re
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from rlvstab.errors import ConfigError
from rlvstab.io_utils import atomic_write_bytes

__all__ = ["STYLE", "TEXT_WIDTH_IN", "COLOURS", "EmptyFigureError", "styled", "new_figure",
           "fig_to_svg", "FIGURE_FORMATS", "figure_format", "save_figure", "require_unit",
           "finite_xy", "masked_xy", "apply_grid", "line_kwargs"]

#: Width of the A4 text block (210 mm - 2 x 17 mm margins = 176 mm), inches.
TEXT_WIDTH_IN = 6.7

#: Okabe-Ito colour-blind-safe cycle (black last).
COLOURS = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442",
           "#000000"]

STYLE = {
    "font.family": "DejaVu Sans",
    "font.size": 8.5,
    "axes.titlesize": 9,
    "axes.labelsize": 8.5,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "legend.fontsize": 8,
    "legend.framealpha": 0.85,
    "legend.borderaxespad": 0.4,
    "legend.handlelength": 1.8,
    "figure.titlesize": 9.5,
    "axes.grid": True,
    "grid.color": "#d0d4d9",
    "grid.linewidth": 0.5,
    "grid.linestyle": "-",
    "axes.axisbelow": True,
    "axes.linewidth": 0.7,
    "axes.prop_cycle": matplotlib.cycler(color=COLOURS),
    "lines.linewidth": 1.2,
    "lines.markersize": 3,
    "xtick.direction": "out",
    "ytick.direction": "out",
    "axes.formatter.useoffset": False,
    "axes.formatter.limits": (-4, 5),
    "svg.fonttype": "none",        # real text: 3x faster to draw and typeset, searchable
    "svg.hashsalt": "rlvstab",     # deterministic ids
    "text.parse_math": False,      # a "$" in data never turns into mathtext
    "figure.dpi": 100,
    "figure.constrained_layout.use": True,
}


class EmptyFigureError(ValueError):
    """A figure (or one of its panels) has no finite data to show."""


def styled(func):
    """Decorator: run a figure function inside the house style (``rc_context``)."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with matplotlib.rc_context(STYLE):
            return func(*args, **kwargs)
    return wrapper


def new_figure(height_in: float, width_in: float = TEXT_WIDTH_IN) -> Figure:
    """A figure with the Agg canvas attached (no pyplot), constrained layout.

    Call inside :func:`styled` code so that the house style applies.
    """
    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(width_in, height_in), layout="constrained")
        FigureCanvasAgg(fig)
    return fig


def fig_to_svg(fig: Figure) -> str:
    """SVG text of a figure (deterministic: no date, salted ids).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Figure to serialise.

    Returns
    -------
    str
        SVG document text.
    """
    buf = io.StringIO()
    with matplotlib.rc_context(STYLE):
        fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()


#: File formats :func:`save_figure` writes (from the file name's extension).
FIGURE_FORMATS = ("png", "svg", "pdf")


def figure_format(path, flag: str = "--plot") -> str:
    """The format of a figure file from its extension; ConfigError if not supported.

    Parameters
    ----------
    path : path-like
        Figure file name.
    flag : str
        Command-line flag named in the error message.

    Returns
    -------
    str
        One of :data:`FIGURE_FORMATS`.
    """
    ext = Path(path).suffix.lower().lstrip(".")
    if ext not in FIGURE_FORMATS:
        raise ConfigError("figure file must end in .png, .svg or .pdf", source=flag,
                          value=str(path))
    return ext


def save_figure(fig: Figure, path, flag: str = "--plot", dpi: int = 150) -> Path:
    """Write a figure to a file atomically, the format from the extension.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Figure to write.
    path : path-like
        ``.png`` (at ``dpi``), ``.svg`` (no date, salted ids: deterministic) or ``.pdf``; the folder
        is created if needed.
    flag : str
        Command-line flag named when the extension is not supported.
    dpi : int
        Resolution of PNG files.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    ext = figure_format(path, flag)
    kw = {"png": {"dpi": dpi}, "svg": {"metadata": {"Date": None}}, "pdf": {}}[ext]
    buf = io.BytesIO()
    with matplotlib.rc_context({"svg.hashsalt": STYLE["svg.hashsalt"]}):  # stable ids
        fig.savefig(buf, format=ext, **kw)
    return atomic_write_bytes(path, buf.getvalue())


_UNIT = re.compile(r"\(([^()]*)\)\s*$|\[[^\[\]]*\]\s*$")


def require_unit(label: str, what: str = "axis label") -> str:
    """Check that an axis label ends with its unit in parentheses, e.g. ``"Altitude (km)"``.

    Dimensionless quantities use ``"(-)"``.  Raises ValueError otherwise.
    """
    if not isinstance(label, str) or not _UNIT.search(label.strip()):
        raise ValueError(f"{what} {label!r} must end with its unit in parentheses, "
                         "e.g. 'Altitude (km)' or 'Mach number (-)'")
    return label


def _finite_mask(x, y, positive: bool):
    """``x, y`` as flat float arrays and the mask of points finite in both (and ``y > 0``
    with ``positive``); raises ValueError on a length mismatch."""
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.shape != y.shape:
        raise ValueError(f"x and y lengths differ ({x.size} vs {y.size})")
    ok = np.isfinite(x) & np.isfinite(y)
    if positive:
        ok &= y > 0
    return x, y, ok


def finite_xy(x, y, positive: bool = False):
    """Arrays ``x, y`` as float with the points where either is not finite removed
    (and, with ``positive``, where ``y <= 0``, for log axes).  Also handles scalars,
    lists and length mismatch (raises ValueError)."""
    x, y, ok = _finite_mask(x, y, positive)
    return x[ok], y[ok]


def masked_xy(x, y, positive: bool = False):
    """Like :func:`finite_xy` but keeps the length, with NaN where not finite (lines break
    at gaps instead of jumping across them).  Returns (x, y, n_finite)."""
    x, y, ok = _finite_mask(x, y, positive)
    y = np.where(ok, y, np.nan)
    return x, y, int(ok.sum())


def apply_grid(ax) -> None:
    """House grid on an axes (major grid, minor ticks off)."""
    ax.grid(True, which="major")


def line_kwargs(style) -> dict:
    """Matplotlib keyword arguments from a series style: None, a format-like string
    (``"--"``, ``":"``, ``"-."``, ``"-"``, ``"o"``, optionally with a colour letter
    ``"k--"``) or a dict of Line2D properties."""
    if style is None:
        return {}
    if isinstance(style, dict):
        return dict(style)
    if isinstance(style, str):
        kw = {}
        s = style
        colours = {"k": "#000000", "b": COLOURS[0], "r": COLOURS[1], "g": COLOURS[2],
                   "m": COLOURS[3], "o": None}
        if s and s[0] in "kbrgm" and (len(s) == 1 or s[1] in "-.:o"):
            kw["color"] = colours[s[0]]
            s = s[1:]
        for ls in ("-.", "--", ":", "-"):
            if s.startswith(ls):
                kw["linestyle"] = ls
                s = s[len(ls):]
                break
        if s == "o":
            kw["marker"] = "o"
            kw.setdefault("linestyle", "none")
        elif s:
            raise ValueError(f"unsupported series style {style!r}")
        return kw
    raise TypeError(f"series style must be None, str or dict, got {type(style).__name__}")
