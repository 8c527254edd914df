"""Command-line interface: ``rlvstab <command> [options]``.

Sub-commands live in :mod:`rlvstab.commands`, one module each, discovered at start-up.
Each command module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and
``run(args) -> int``.  Every error derived from :class:`rlvstab.errors.RlvstabError`, and
every argument error, is printed as one line on stderr with exit code 2; no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from rlvstab import __version__
from rlvstab.errors import RlvstabError

EXIT_OK = 0
EXIT_ANALYSIS_FAILED = 1
EXIT_USAGE = 2


class _OneLineParser(argparse.ArgumentParser):
    """Argument parser whose errors are one line and exit code 2."""

    def error(self, message):  # noqa: D401 - argparse API
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def add_vehicle_argument(parser: argparse.ArgumentParser) -> None:
    """Add the ``--vehicle FILE`` option shared by every command."""
    parser.add_argument("--vehicle", metavar="FILE", default=None,
                        help="vehicle TOML file (default: the embedded reference booster)")


def _command_modules():
    import rlvstab.commands as pkg
    mods = []
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"rlvstab.commands.{info.name}")
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    order = getattr(pkg, "ORDER", [])
    mods.sort(key=lambda m: (order.index(m.NAME) if m.NAME in order else len(order), m.NAME))
    return mods


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every discovered sub-command."""
    parser = _OneLineParser(
        prog="rlvstab",
        description="Flight mechanics, guidance and control benchmark of a reusable VTVL "
                    "booster: missions, control effectiveness, gains, trim, Monte-Carlo "
                    "and stability reports.",
    )
    parser.add_argument("--version", action="version", version=f"rlvstab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_OneLineParser)
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP,
                           description=getattr(mod, "DESCRIPTION", mod.HELP))
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv=None) -> int:
    """Entry point of the ``rlvstab`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return EXIT_OK
    try:
        return int(args._run(args) or EXIT_OK)
    except RlvstabError as exc:
        print(f"rlvstab {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"rlvstab {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
