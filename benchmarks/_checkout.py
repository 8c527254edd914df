"""A source tree of another revision for the benchmarks' before/after runs."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def checkout_tree(rev: str, stack: list) -> Path:
    """The source tree of ``rev``: a directory as given, else a temporary git worktree
    (its removal appended to ``stack``, to be called when the run ends)."""
    if Path(rev).is_dir():
        return Path(rev).resolve()
    tmp = Path(tempfile.mkdtemp(prefix="bench-before-"))
    tree = tmp / "tree"
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), rev],
                   check=True, capture_output=True)

    def remove():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                       check=False, capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
    stack.append(remove)
    return tree
