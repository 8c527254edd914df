"""Render a :class:`~rlvstab.reporting.model.Report` to self-contained HTML (and PDF).

Templates are jinja2 with autoescaping on: every string coming from data (vehicle names,
error messages, table cells) is escaped.  The only markup let through unescaped is the SVG
of the figures, which our own matplotlib code produced; it is still sanitised
(:func:`sanitize_svg`: no ``<script>``, no event handlers, no external references) and its
ids are made unique per figure so that several inline SVGs do not clash.

Templates are found inside the installed package (``rlvstab/templates``, force-included by
the wheel build) or, for an editable install, in the repository's top-level ``templates/``.
"""

from __future__ import annotations

import base64
import os
import re
from importlib import resources
from pathlib import Path
from typing import Iterable

import jinja2
from markupsafe import Markup

from rlvstab.io_utils import atomic_write_bytes
from rlvstab.reporting.model import Report, layout

__all__ = ["templates_dir", "environment", "sanitize_svg", "render_html", "render_files",
           "write_files", "write_report", "FORMATS"]

FORMATS = ("html", "pdf")


def templates_dir() -> Path:
    """Folder holding ``report.html.j2``: the installed package's, else the repository's."""
    try:
        pkg = resources.files("rlvstab") / "templates"
        if pkg.is_dir() and (pkg / "report.html.j2").is_file():
            return Path(str(pkg))
    except (ModuleNotFoundError, TypeError):  # pragma: no cover - unusual loaders
        pass
    repo = Path(__file__).resolve().parents[2] / "templates"
    if (repo / "report.html.j2").is_file():
        return repo
    raise FileNotFoundError(
        f"report templates not found (looked in the package's 'templates' folder and in {repo})")


def environment() -> jinja2.Environment:
    """A jinja2 environment on the templates folder, autoescaping HTML and ``.j2``
    templates (a new one per call: no state kept between renderings)."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir())),
        autoescape=jinja2.select_autoescape(["html", "j2"], default_for_string=True,
                                            default=True),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True, lstrip_blocks=True,
    )
    env.filters["svg"] = _svg_filter
    return env


# ---------------------------------------------------------------------------- SVG ------
_XML_DECL = re.compile(r"<\?xml[^>]*\?>\s*", re.I)
_DOCTYPE = re.compile(r"<!DOCTYPE[^>[]*(\[[^\]]*\])?\s*>\s*", re.I)
_SCRIPT = re.compile(r"<script\b.*?(</script\s*>|/>)", re.I | re.S)
_UNSAFE_ELEM = re.compile(r"<(foreignObject|iframe|object|embed)\b.*?(</\1\s*>|/>)", re.I | re.S)
_EVENT_ATTR = re.compile(r"\s+on[a-z]+\s*=\s*(\"[^\"]*\"|'[^']*')", re.I)
_JS_HREF = re.compile(r"(href\s*=\s*[\"'])\s*javascript:[^\"']*", re.I)
_EXT_HREF = re.compile(r"((?:xlink:)?href\s*=\s*[\"'])(?!#|data:image/)[^\"']*", re.I)
_ID = re.compile(r"\bid=\"([^\"]+)\"")


def sanitize_svg(svg: str, prefix: str = "") -> str:
    """Strip what must not be inlined from an SVG document and namespace its ids.

    Removes the XML declaration and DOCTYPE, ``<script>``, ``<foreignObject>`` and similar
    elements, ``on*`` event attributes, ``javascript:`` and external links (only ``#id``
    and ``data:image/`` references are kept).  With ``prefix``, every ``id="x"`` becomes
    ``id="<prefix>x"`` and the references ``#x`` / ``url(#x)`` follow.

    Parameters
    ----------
    svg : str
        SVG document text.
    prefix : str
        Id prefix, unique per figure in the page.

    Returns
    -------
    str
        The ``<svg ...>...</svg>`` element text.
    """
    s = _XML_DECL.sub("", svg)
    s = _DOCTYPE.sub("", s)
    s = _SCRIPT.sub("", s)
    s = _UNSAFE_ELEM.sub("", s)
    s = _EVENT_ATTR.sub("", s)
    s = _JS_HREF.sub(r"\1#", s)
    s = _EXT_HREF.sub(r"\1#", s)
    start = s.find("<svg")
    if start < 0:
        raise ValueError("not an SVG document (no <svg element)")
    s = s[start:]
    if prefix:
        ids = set(_ID.findall(s))
        if ids:
            s = _ID.sub(lambda m: f'id="{prefix}{m.group(1)}"', s)
            pattern = re.compile(r"(#)(" + "|".join(re.escape(i) for i in
                                                     sorted(ids, key=len, reverse=True))
                                 + r")(?=[\"')\s])")
            s = pattern.sub(lambda m: f"#{prefix}{m.group(2)}", s)
    return s.strip()


def _svg_filter(svg: str, number: int, mode: str = "inline") -> Markup:
    """Figure markup: the sanitised SVG inline, or (``mode='img'``) an ``<img>`` with the
    SVG as a base64 data URI (what the PDF path uses: weasyprint typesets it as an image,
    several times faster than inline SVG whose every node joins the HTML style cascade)."""
    # The only place where markup is trusted: our own matplotlib output, sanitised.
    clean = sanitize_svg(svg, prefix=f"f{number}-")
    if mode == "inline":
        return Markup(clean)
    if mode == "img":
        m = re.search(r'<svg[^>]*\swidth="([0-9.]+)pt"', clean)
        width = f' style="width: {float(m.group(1)):.1f}pt"' if m else ""
        data = base64.b64encode(clean.encode("utf-8")).decode("ascii")
        return Markup(f'<img class="figure-img" alt="Figure {int(number)}"{width} '
                      f'src="data:image/svg+xml;base64,{data}">')
    raise ValueError(f"svg mode must be 'inline' or 'img', got {mode!r}")


# --------------------------------------------------------------------------- HTML ------
def render_html(report: Report, svg_mode: str = "inline") -> str:
    """Render the report as one self-contained HTML document (CSS and SVG inline).

    Parameters
    ----------
    report : Report
        The report.
    svg_mode : {'inline', 'img'}
        Figures as inline ``<svg>`` elements (the HTML file) or as ``<img>`` elements with
        a data URI (the PDF path; same pixels, faster to typeset).

    Returns
    -------
    str
        HTML5 text.
    """
    env = environment()
    view = layout(report)
    css = (templates_dir() / "style.css").read_text(encoding="utf-8")
    return env.get_template("report.html.j2").render(report=view, css=Markup(css),
                                                     svg_mode=svg_mode)


# -------------------------------------------------------------------------- files ------
def render_files(report: Report, formats: Iterable[str] = FORMATS, base_url=None) -> dict:
    """The report rendered in memory: ``{format: bytes}`` for 'html' and/or 'pdf'.

    Parameters
    ----------
    report : Report
    formats : iterable of {'html', 'pdf'}
    base_url : str, optional
        Base of relative URLs for the PDF (none are expected).
    """
    formats = tuple(dict.fromkeys(formats))
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise ValueError(f"formats must be a non-empty subset of {FORMATS}, got {formats}")
    payload = {}
    if "html" in formats:
        payload["html"] = render_html(report).encode("utf-8")
    if "pdf" in formats:
        from rlvstab.reporting.pdf import html_to_pdf
        payload["pdf"] = html_to_pdf(render_html(report, svg_mode="img"), base_url=base_url)
    return payload


def write_files(payload: dict, out_dir, stem: str) -> dict:
    """Write ``{format: bytes}`` as ``<out_dir>/<stem>.<format>``, each atomically;
    returns ``{format: Path}``."""
    if not stem or "/" in stem or os.sep in stem:
        raise ValueError(f"stem must be a plain file name, got {stem!r}")
    out_dir = Path(out_dir)
    return {fmt: atomic_write_bytes(out_dir / f"{stem}.{fmt}", data)
            for fmt, data in payload.items()}


def write_report(report: Report, out_dir, stem: str,
                 formats: Iterable[str] = FORMATS) -> dict:
    """Render and write the report as ``<out_dir>/<stem>.html`` and/or ``.pdf``.

    Every requested output is rendered in memory first (:func:`render_files`); files are
    written only when all rendering succeeded, each atomically, so that a failure (or an
    interrupt) leaves the previous files untouched.

    Parameters
    ----------
    report : Report
        The report.
    out_dir : path-like
        Output folder (created if needed).
    stem : str
        File name without extension, e.g. ``"drl-stability"``.
    formats : iterable of {'html', 'pdf'}
        Outputs to write.

    Returns
    -------
    dict
        ``{format: Path}`` of the files written.
    """
    if not stem or "/" in stem or os.sep in stem:
        raise ValueError(f"stem must be a plain file name, got {stem!r}")
    payload = render_files(report, formats, base_url=str(Path(out_dir).resolve()))
    return write_files(payload, out_dir, stem)
