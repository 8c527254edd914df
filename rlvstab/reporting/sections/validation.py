"""Validation appendix: the generated tables of ``docs/validation.md``
(:func:`rlvstab.validation.run_blocks`), computed again from the same code and data."""

from __future__ import annotations

import re

from rlvstab.reporting.model import Section
from rlvstab.reporting.sections.common import start

#: Validation blocks shown in their own section (reporting.sections.guidance_comparison).
GUIDANCE_BLOCKS = ("guidance", "guidance_q_cap")

__all__ = ["validation_section", "add_block", "typeset"]

_POWER = re.compile(r"\^([23])\b")
_SUPERSCRIPT = {"2": "²", "3": "³"}


def typeset(value):
    """A cell or note of docs/validation.md as the report prints it: ``m^2`` -> ``m²``
    (the markdown file keeps ASCII; the report writes units one way throughout)."""
    if not isinstance(value, str):
        return value
    return _POWER.sub(lambda m: _SUPERSCRIPT[m.group(1)], value)

_INTRO = ("The generated tables of docs/validation.md (rlvstab validate), computed again "
          "from the same code and data for this report; the hand-written explanations of "
          "the differences are in that file.")


def validation_section(validation) -> Section | None:
    """Validation appendix: one subsection per validation block.

    Parameters
    ----------
    validation : ValidationTables or Failure or None
        ``blocks`` ``{name: Block or Exception}`` and the ``skipped`` block names.
    """
    sec = start("validation", "Validation appendix", validation)
    if sec is None or sec.status == "failed":
        return sec
    sec.paragraph(_INTRO)
    for name, where in (getattr(validation, "elsewhere", None) or {}).items():
        sec.paragraph(f"The block '{name}' of docs/validation.md is the {where} section of "
                      "this report; it is not repeated here.")
    if validation.skipped:
        sec.paragraph("Not recomputed here (too long for a report): "
                      + ", ".join(validation.skipped)
                      + "; see docs/validation.md and the Monte-Carlo section (--mc-runs).")
    own = [(n, b) for n, b in validation.blocks.items() if n not in GUIDANCE_BLOCKS]
    for i, (name, block) in enumerate(own, 1):  # the guidance blocks have their section
        add_block(sec, f"validation-{i}", name, block, f"validation-tab-{i}")
    return sec


def add_block(sec: Section, key: str, name: str, block, table_key: str) -> None:
    """One validation block as a subsection of ``sec`` with its table; a block that
    failed (an exception) as a failed subsection, marking ``sec`` failed."""
    if isinstance(block, BaseException):
        err = f"{type(block).__name__}: {block}"
        sec.subsection(key, name, "failed", err)
        sec.fail(f"{name}: {err}")
        return
    sub = sec.subsection(key, typeset(block.title))
    sub.table(f"rlvstab beside the published values (docs/validation.md, block '{name}').",
              [typeset(c) for c in block.columns], [[typeset(c) for c in r] for r in block.rows],
              [typeset(n) for n in block.notes], key=table_key)
