"""A generated validation table (:class:`Block`) and the cell formats its builders share."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["Block", "fmt_value", "pct_difference"]


@dataclass
class Block:
    """One generated table: rlvstab's numbers beside the paper's.

    Attributes
    ----------
    name : str
        Marker name in ``docs/validation.md`` (``<!-- BEGIN GENERATED: name -->``).
    title : str
        Bold title above the table.
    columns : list of str
        Column headers.
    rows : list of sequences
        Cell texts, one sequence per row.
    notes : list of str
        Italic notes under the table.
    data : dict
        What a figure of the block is drawn from (arrays; not rendered in the table nor in
        :meth:`to_dict`), e.g. the time histories of the guidance comparison.
    """

    name: str
    title: str
    columns: list
    rows: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    data: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON form ``{"name", "title", "columns", "rows", "notes"}``."""
        return {"name": self.name, "title": self.title, "columns": list(self.columns),
                "rows": [list(r) for r in self.rows], "notes": list(self.notes)}


def fmt_value(v, fmt: str = "{:.2f}") -> str:
    """``fmt.format(v)``, or ``"-"`` for ``None`` and non-finite floats."""
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt.format(v)


def pct_difference(ours, paper, fmt: str = "{:+.1f} %") -> str:
    """Relative difference ``100 (ours - paper) / |paper|`` as text, ``"-"`` if undefined."""
    if ours is None or paper is None or paper == 0:
        return "-"
    return fmt.format(100.0 * (ours - paper) / abs(paper))
