"""Markdown of validation blocks and their merge into ``docs/validation.md``."""

from __future__ import annotations

from collections.abc import Mapping

from rlvstab.validation.model import Block

__all__ = ["render_markdown", "merge_blocks"]


def _cell(value) -> str:
    """A table cell: a ``|`` in the text (``|v_z|``) escaped, so it does not split it."""
    return str(value).replace("|", "\\|")


def render_markdown(block: Block) -> str:
    """Markdown table of a block (with its notes)."""
    lines = [f"**{block.title}**", "",
             "| " + " | ".join(_cell(c) for c in block.columns) + " |",
             "|" + "|".join("---" for _ in block.columns) + "|"]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in block.rows]
    for n in block.notes:
        lines += ["", f"*{n}*"]
    return "\n".join(lines)


def merge_blocks(text: str, rendered: Mapping[str, str]) -> str:
    """Replace the generated blocks of a document; append blocks that have no markers."""
    for name, body in rendered.items():
        begin, end = f"<!-- BEGIN GENERATED: {name} -->", f"<!-- END GENERATED: {name} -->"
        new = f"{begin}\n{body}\n{end}"
        if begin in text and end in text:
            a = text.index(begin)
            b = text.index(end) + len(end)
            text = text[:a] + new + text[b:]
        else:
            text = text.rstrip("\n") + f"\n\n{new}\n"
    return text
