"""Guidance-comparison appendix (issue 12): the paper's CTV, the drag-aware CTV and the
convex law side by side on DRL and RTLS, their altitude-airspeed, thrust and alpha_eff
histories, and the convex law's dynamic-pressure ceiling against propellant.

Built from the validation stage's ``guidance`` and ``guidance_q_cap`` blocks
(:mod:`rlvstab.validation.guidance_comparison`), which the validation appendix leaves to
this section.
"""

from __future__ import annotations

from rlvstab.reporting.model import Section
from rlvstab.reporting.sections.common import add_figure, start
from rlvstab.reporting.sections.validation import GUIDANCE_BLOCKS, add_block

__all__ = ["GUIDANCE_BLOCKS", "guidance_comparison_section"]

_INTRO = ("The recovery guidance laws flown on the same missions and pads (perfect "
          "attitude, no wind): the paper's CTV of Eqs. (47)-(49), the drag-aware CTV "
          "(zero-effort prediction with drag) and the convex powered-descent law "
          "(fuel-optimal, thrust within a cone about -v_air, re-planned in flight).  A "
          "booster flies its recovery base first: alpha_eff near 180 deg while the "
          "dynamic pressure is high (issue 12 asks 160 deg or more above 2 kPa).")


def _table(sec: Section, block, key: str) -> None:
    add_block(sec, key, key, block, f"{key}-tab")


def guidance_comparison_section(validation) -> Section | None:
    """The guidance comparison, or None when the validation stage did not compute it.

    Parameters
    ----------
    validation : ValidationTables or Failure or None
        The validation stage's result (its ``blocks`` ``{name: Block or Exception}``).
    """
    from rlvstab.reporting.figures.guidance import guidance_caption, guidance_figure
    blocks = getattr(validation, "blocks", None)
    if validation is not None and blocks is not None and "guidance" not in blocks:
        return None
    sec = start("guidance_comparison", "Guidance comparison", validation)
    if sec is None or sec.status == "failed":
        return sec
    sec.paragraph(_INTRO)
    block = blocks["guidance"]
    _table(sec, block, "guidance")
    if not isinstance(block, BaseException):
        for mission, hist in (getattr(block, "data", None) or {}).get("histories", {}).items():
            add_figure(sec, guidance_caption(mission),
                       lambda h=hist, m=mission: guidance_figure(h, m),
                       key=f"guidance-{mission}")
    if "guidance_q_cap" in blocks:
        _table(sec, blocks["guidance_q_cap"], "guidance_q_cap")
    else:
        sec.paragraph("The convex law's dynamic-pressure ceiling against propellant "
                      "(validation block guidance_q_cap, one convex flight per ceiling) is "
                      "not recomputed here: see docs/validation.md.")
    return sec
