"""Validation tables: rlvstab's numbers beside the paper's published ones.

Each block is produced from simulations (never typed in), as a list of rows, and rendered
as Markdown by :func:`render_markdown`.  ``rlvstab validate`` writes them into
``docs/validation.md`` between ``<!-- BEGIN GENERATED: name -->`` and
``<!-- END GENERATED: name -->`` markers, leaving the hand-written explanations around
them untouched; the report's validation appendix renders the same rows.

Modules: :mod:`~rlvstab.validation.paper` (the paper's published numbers, the only place
they are typed in), :mod:`~rlvstab.validation.model` (:class:`Block`),
:mod:`~rlvstab.validation.mission_blocks` and :mod:`~rlvstab.validation.control_blocks`
(the builders), :mod:`~rlvstab.validation.context` (the flights shared by the blocks),
:mod:`~rlvstab.validation.runner` (:data:`BLOCKS`, :func:`run_blocks`),
:mod:`~rlvstab.validation.markdown` and :mod:`~rlvstab.validation.summary` (the terminal
summary of a mission beside Table 4).
"""

from rlvstab.validation import paper
from rlvstab.validation.context import ValidationContext
from rlvstab.validation.markdown import merge_blocks, render_markdown
from rlvstab.validation.model import Block
from rlvstab.validation.runner import BLOCKS, run_blocks

__all__ = ["paper", "Block", "ValidationContext", "BLOCKS", "render_markdown", "merge_blocks",
           "run_blocks"]
