"""Options shared by several commands (their parsing only; the flight applies them).

:func:`add_guidance_argument` adds ``--guidance convex|ctv|ctv-drag`` to ``simulate``,
``gains``, ``trim``, ``montecarlo``, ``report`` and ``validate``: it overrides the mission
file's ``[recovery]`` law and is passed to :func:`rlvstab.studies.flights.fly` (where it
becomes part of the mission's content, hence of every cache key).  A value outside the
list is an argument error: one line, exit code 2 (:mod:`rlvstab.cli`).

Nothing is imported at start-up (every command module imports this one, and the CLI
imports every command module to list them): the list of laws is read when a command's
parser is built.
"""

from __future__ import annotations

__all__ = ["add_guidance_argument", "guidance_text"]


def add_guidance_argument(parser) -> None:
    """Add ``--guidance {convex,ctv,ctv-drag}`` (default ``None``: the mission file's)."""
    from rlvstab.studies.flights import GUIDANCES
    parser.add_argument("--guidance", default=None, choices=GUIDANCES,
                        metavar="|".join(GUIDANCES),
                        help="recovery guidance law, overriding the mission file's "
                             "[recovery] choice: convex (powered-descent, base first), ctv "
                             "(the paper's Eqs. 47-49) or ctv-drag (drag-aware CTV)")


def guidance_text(mission) -> str:
    """``"guidance ctv-drag"``: the law a loaded mission flies, for a command's first line."""
    from rlvstab.studies.flights import guidance_of
    return f"guidance {guidance_of(mission)}"
