"""Plain-data model of a report: sections made of paragraphs, lists, tables and figures.

Nothing here holds raw HTML.  Text is plain text (escaped by the templates), tables hold
values (formatted here), figures hold an SVG string produced by our own matplotlib code
(sanitised by :mod:`rlvstab.reporting.render` before it is embedded).

Numbering (figures, tables, sections) is assigned in reading order by :func:`layout`, which
also resolves cross references written in paragraph text as ``{fig:KEY}``, ``{tab:KEY}``
and ``{sec:KEY}`` (replaced by "Figure 3", "Table 2", "Section 4.1").
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, Iterable, Sequence, Union

__all__ = [
    "STATUSES", "Paragraph", "BulletList", "Cell", "Table", "Figure", "Section", "Report",
    "Failure", "format_value", "layout",
]

#: Allowed section statuses.
STATUSES = ("ok", "failed", "skipped")
#: Allowed cell / paragraph highlight classes (whitelisted: they become CSS classes).
CELL_STATUSES = (None, "pass", "fail", "warn", "muted")
PARAGRAPH_KINDS = ("text", "note", "warning")


@dataclass(frozen=True)
class Paragraph:
    """A paragraph of plain text.

    Parameters
    ----------
    text : str
        Plain text; may contain ``{fig:KEY}``, ``{tab:KEY}``, ``{sec:KEY}`` references.
    kind : {'text', 'note', 'warning'}
        'note' and 'warning' are set off in a box.
    """

    text: str
    kind: str = "text"

    def __post_init__(self):
        if self.kind not in PARAGRAPH_KINDS:
            raise ValueError(f"paragraph kind {self.kind!r} not in {PARAGRAPH_KINDS}")


@dataclass(frozen=True)
class BulletList:
    """A bulleted list of plain-text items."""

    items: tuple

    def __post_init__(self):
        object.__setattr__(self, "items", tuple(str(i) for i in self.items))


@dataclass(frozen=True)
class Cell:
    """A table cell with an optional highlight.

    Parameters
    ----------
    value : object
        Value, formatted by :func:`format_value` unless it is a str.
    status : {None, 'pass', 'fail', 'warn', 'muted'}
        Highlight class (pass green, fail red with a mark, warn amber).
    """

    value: Any
    status: str | None = None

    def __post_init__(self):
        if self.status not in CELL_STATUSES:
            raise ValueError(f"cell status {self.status!r} not in {CELL_STATUSES}")


@dataclass(frozen=True)
class Table:
    """A numbered table.

    Parameters
    ----------
    caption : str
        Caption text (rendered as "Table n. caption").
    columns : sequence of str
        Column headers (repeated on each PDF page the table spans).
    rows : sequence of sequences
        One sequence of values (or :class:`Cell`) per row, ``len(columns)`` each.
    notes : sequence of str
        Foot notes printed under the table.
    key : str, optional
        Key for cross references ``{tab:KEY}``.
    """

    caption: str
    columns: tuple
    rows: tuple
    notes: tuple = ()
    key: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "columns", tuple(str(c) for c in self.columns))
        rows = tuple(tuple(r) for r in self.rows)
        for i, r in enumerate(rows):
            if len(r) != len(self.columns):
                raise ValueError(f"table {self.caption!r}: row {i} has {len(r)} cells, "
                                 f"expected {len(self.columns)}")
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "notes", tuple(str(n) for n in self.notes))


@dataclass(frozen=True)
class Figure:
    """A numbered figure: an SVG string from :func:`rlvstab.reporting.figures.fig_to_svg`.

    Parameters
    ----------
    caption : str
        Caption text (rendered as "Figure n. caption").
    svg : str
        SVG document text; must contain an ``<svg`` element.
    key : str, optional
        Key for cross references ``{fig:KEY}``.
    """

    caption: str
    svg: str
    key: str | None = None

    def __post_init__(self):
        if "<svg" not in self.svg:
            raise ValueError(f"figure {self.caption!r}: not an SVG document")


@dataclass(frozen=True)
class Failure:
    """Marker of an analysis that failed; builders turn it into a failed section.

    Parameters
    ----------
    error : str
        One-line description (exception type and message).
    stage : str, optional
        Name of the stage that failed.
    """

    error: str
    stage: str | None = None

    @classmethod
    def from_exception(cls, exc: BaseException, stage: str | None = None) -> "Failure":
        """Failure from an exception: ``"TypeName: message"``."""
        msg = str(exc).strip() or "(no message)"
        return cls(f"{type(exc).__name__}: {msg}", stage)


Block = Union[Paragraph, BulletList, Table, Figure, "Section"]


@dataclass
class Section:
    """A (sub)section of the report.

    Parameters
    ----------
    key : str
        Identifier (letters, digits, '-', '_'); used for the anchor and ``{sec:KEY}``.
    title : str
        Heading text.
    status : {'ok', 'failed', 'skipped'}
        'failed' shows ``error`` in a red box; 'skipped' shows it in a grey note.
    content : list
        Ordered blocks: :class:`Paragraph`, :class:`BulletList`, :class:`Table`,
        :class:`Figure` or nested :class:`Section` (subsections).
    error : str, optional
        Error message (failed) or reason (skipped).
    """

    key: str
    title: str
    status: str = "ok"
    content: list = field(default_factory=list)
    error: str | None = None

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"section status {self.status!r} not in {STATUSES}")
        if not re.fullmatch(r"[A-Za-z0-9_-]+", self.key):
            raise ValueError(f"section key {self.key!r}: use letters, digits, '-' and '_'")
        if self.status == "failed" and not self.error:
            raise ValueError(f"section {self.key!r} is failed but has no error message")

    # convenience builders -------------------------------------------------------------
    def paragraph(self, text: str, kind: str = "text") -> "Section":
        """Append a :class:`Paragraph`; returns self."""
        self.content.append(Paragraph(text, kind))
        return self

    def bullets(self, items: Iterable[str]) -> "Section":
        """Append a :class:`BulletList`; returns self."""
        self.content.append(BulletList(tuple(items)))
        return self

    def table(self, caption: str, columns: Sequence[str], rows: Sequence[Sequence],
              notes: Sequence[str] = (), key: str | None = None) -> "Section":
        """Append a :class:`Table`; returns self."""
        self.content.append(Table(caption, tuple(columns), tuple(rows), tuple(notes), key))
        return self

    def figure(self, caption: str, svg: str, key: str | None = None) -> "Section":
        """Append a :class:`Figure`; returns self."""
        self.content.append(Figure(caption, svg, key))
        return self

    def subsection(self, key: str, title: str, status: str = "ok",
                   error: str | None = None) -> "Section":
        """Append and return a new subsection."""
        sub = Section(key, title, status, [], error)
        self.content.append(sub)
        return sub

    def fail(self, error: str) -> "Section":
        """Mark the section failed with ``error`` (keeps the content built so far)."""
        self.status = "failed"
        self.error = error if not self.error else f"{self.error}; {error}"
        return self

    def findings(self) -> list:
        """The flags raised in this section and its subsections, as text.

        Every table cell marked ``'fail'`` or ``'warn'`` (a margin below its threshold, a
        criterion not met, a limit reached) gives one finding
        ``"<row label> / <column>: <value>"``, in the order of the pages.
        """
        out = []
        for sec in self.walk():
            for block in sec.content:
                if not isinstance(block, Table):
                    continue
                for row in block.rows:
                    label = _cell_text(row[0]) if row else ""
                    for col, cell in zip(block.columns, row):
                        if isinstance(cell, Cell) and cell.status in ("fail", "warn"):
                            out.append(f"{label} / {col}: {_cell_text(cell)}")
        return out

    def walk(self):
        """Yield this section and every nested subsection, depth first."""
        yield self
        for b in self.content:
            if isinstance(b, Section):
                yield from b.walk()


@dataclass
class Report:
    """A whole report.

    Parameters
    ----------
    title, subtitle : str
        Title page text; the title is also the running header of the PDF.
    metadata : dict
        Shown as a key/value table on the title page (str keys, plain-text values).
    sections : list of Section
        Top-level sections in order.
    """

    title: str
    subtitle: str = ""
    metadata: dict = field(default_factory=dict)
    sections: list = field(default_factory=list)

    def section(self, key: str) -> Section | None:
        """The (sub)section with this key, or None."""
        for s in self.sections:
            for sub in s.walk():
                if sub.key == key:
                    return sub
        return None

    @property
    def failed_sections(self) -> list:
        """Sections (at any depth) whose status is 'failed'."""
        return [sub for s in self.sections for sub in s.walk() if sub.status == "failed"]


# --------------------------------------------------------------------------------------
def _cell_text(cell) -> str:
    """Plain text of a table cell (a :class:`Cell` or a value)."""
    value = cell.value if isinstance(cell, Cell) else cell
    return value if isinstance(value, str) else format_value(value)


def format_value(value: Any) -> str:
    """Format a table value as plain text.

    None -> "–", NaN -> "n/a", ±inf -> "∞"/"−∞", bool -> "yes"/"no", int as is, float with
    4 significant digits (no exponent between 1e-3 and 1e6), str unchanged.
    """
    if value is None:
        return "–"
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(v):
        return "n/a"
    if math.isinf(v):
        return "∞" if v > 0 else "−∞"
    if v == 0:
        return "0"
    a = abs(v)
    if 1e-3 <= a < 1e6:
        digits = max(0, 3 - int(math.floor(math.log10(a))))
        s = f"{v:.{digits}f}"
        if "." in s:
            s = s.rstrip("0").rstrip(".")
        return s.replace("-", "−")
    return f"{v:.3e}".replace("-", "−")


_NUMERIC = re.compile(r"^([+\-−]?(\d[\d.,]*(e[+\-−]?\d+)?|∞)( ?%)?|–|n/a)$")
_REF = re.compile(r"\{(fig|tab|sec):([A-Za-z0-9_.-]+)\}")


def _check_unique(kind: str, key: str | None, seen: dict):
    if key is None:
        return
    if key in seen:
        raise ValueError(f"duplicate {kind} key {key!r}")


def layout(report: Report) -> dict:
    """Number sections, figures and tables in reading order; build the view model.

    Returns
    -------
    dict
        ``{"title", "subtitle", "metadata": [(k, v)], "toc": [...], "sections": [...],
        "n_figures", "n_tables", "failed": [titles]}`` where every block is a dict with a
        ``type`` key ('paragraph', 'list', 'table', 'figure', 'section') and numbers and
        anchors assigned.  Figure SVG text is passed through unchanged (the renderer
        sanitises it).

    Raises
    ------
    ValueError
        Duplicate keys or a cross reference to an unknown key.
    """
    numbers = {"fig": {}, "tab": {}, "sec": {}}
    counters = {"fig": 0, "tab": 0}

    # pass 1: numbers
    def number_section(sec: Section, prefix: str):
        _check_unique("section", sec.key, numbers["sec"])
        numbers["sec"][sec.key] = prefix
        n_sub = 0
        for b in sec.content:
            if isinstance(b, Section):
                n_sub += 1
                number_section(b, f"{prefix}.{n_sub}")
            elif isinstance(b, Figure):
                counters["fig"] += 1
                _check_unique("figure", b.key, numbers["fig"])
                if b.key:
                    numbers["fig"][b.key] = counters["fig"]
            elif isinstance(b, Table):
                counters["tab"] += 1
                _check_unique("table", b.key, numbers["tab"])
                if b.key:
                    numbers["tab"][b.key] = counters["tab"]

    for i, sec in enumerate(report.sections, 1):
        number_section(sec, str(i))

    def resolve(text: str) -> str:
        def sub(m):
            kind, key = m.group(1), m.group(2)
            if key not in numbers[kind]:
                raise ValueError(f"unknown cross reference {{{kind}:{key}}} in {text[:60]!r}")
            word = {"fig": "Figure", "tab": "Table", "sec": "Section"}[kind]
            return f"{word} {numbers[kind][key]}"
        return _REF.sub(sub, text)

    # pass 2: view model
    counters = {"fig": 0, "tab": 0}
    toc = []

    def view_section(sec: Section, depth: int) -> dict:
        num = numbers["sec"][sec.key]
        anchor = f"sec-{sec.key}"
        entry = {"number": num, "title": sec.title, "anchor": anchor, "status": sec.status,
                 "children": []}
        blocks = []
        for b in sec.content:
            if isinstance(b, Paragraph):
                blocks.append({"type": "paragraph", "text": resolve(b.text), "kind": b.kind})
            elif isinstance(b, BulletList):
                blocks.append({"type": "list", "items": [resolve(i) for i in b.items]})
            elif isinstance(b, Table):
                counters["tab"] += 1
                n = counters["tab"]
                rows = []
                for r in b.rows:
                    cells = []
                    for c in r:
                        value, status = (c.value, c.status) if isinstance(c, Cell) else (c, None)
                        numeric = (value is None  # "–" sits where the number would
                                   or (isinstance(value, (int, float))
                                       and not isinstance(value, bool))
                                   or type(value).__module__ == "numpy"
                                   or (isinstance(value, str)
                                       and _NUMERIC.match(value) is not None))
                        text = format_value(value)
                        cells.append({"text": text, "status": status, "num": bool(numeric),
                                      "short": len(text) <= 14})
                    rows.append(cells)
                blocks.append({"type": "table", "number": n, "anchor": f"tab-{n}",
                               "key": b.key or "",
                               "caption": resolve(b.caption), "columns": list(b.columns),
                               "width": "narrow" if len(b.columns) <= 3 and max(
                                   (len(c["text"]) for r in rows for c in r), default=0) <= 40
                               else "wide",
                               "rows": rows, "notes": [resolve(x) for x in b.notes]})
            elif isinstance(b, Figure):
                counters["fig"] += 1
                n = counters["fig"]
                blocks.append({"type": "figure", "number": n, "anchor": f"fig-{n}",
                               "caption": resolve(b.caption), "svg": b.svg})
            elif isinstance(b, Section):
                child = view_section(b, depth + 1)
                entry["children"].append(child["toc"])
                blocks.append(child)
            else:
                raise TypeError(f"section {sec.key!r}: unsupported block {type(b).__name__}")
        return {"type": "section", "number": num, "title": sec.title, "anchor": anchor,
                "depth": depth, "status": sec.status, "error": sec.error, "key": sec.key,
                "blocks": blocks, "toc": entry}

    sections = []
    for sec in report.sections:
        v = view_section(sec, 1)
        sections.append(v)
        toc.append(v["toc"])
    failed = [s.title for top in report.sections for s in top.walk() if s.status == "failed"]
    return {"title": report.title, "subtitle": report.subtitle,
            "metadata": [(str(k), format_value(v)) for k, v in report.metadata.items()],
            "toc": toc, "sections": sections, "n_figures": counters["fig"],
            "n_tables": counters["tab"], "failed": failed}
