"""Command-line interface: ``rlvstab <command> [options]``.

Sub-commands live in :mod:`rlvstab.commands`, one module each, discovered at start-up.
Each command module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and
``run(args) -> int``.  Every error derived from :class:`rlvstab.errors.RlvstabError`, and
every argument error, is printed as one line on stderr with exit code 2; no traceback.

Start-up (issue 13's speed targets): every command module is imported to list the
commands, so a command module imports nothing heavy at module level (numpy, the
analyses, the missions: inside its functions), and :func:`main` adds a command's options
(its ``add_arguments``, which may import the lists it offers) only for the command that
runs: ``rlvstab --help`` imports no numpy, and ``rlvstab gains`` does not import the
Monte-Carlo campaign to list ``montecarlo``'s options.

A command module may set ``BLAS_THREADS = n``: when that command runs and numpy is not
imported yet, OpenBLAS (numpy's linear algebra) is started with ``n`` threads
(``OPENBLAS_NUM_THREADS``) unless the user set ``OPENBLAS_NUM_THREADS``,
``GOTO_NUM_THREADS`` or ``OMP_NUM_THREADS``.  ``gains`` and ``trim`` set 1: their
arrays are small, and the pool numpy's import starts otherwise keeps a thread spinning
on the second core for the whole of such a short command (measured on a 2-core
machine: ``gains`` on a cached trajectory 0.63 -> 0.29 s CPU, 0.52 -> 0.29 s wall, the
same output to the byte; ``benchmarks/RESULTS.md``).
"""

from __future__ import annotations

import argparse
import importlib
import os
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


#: Environment variables that set OpenBLAS's thread count (any of them: the user's choice).
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def limit_blas_threads(n: int) -> bool:
    """Have numpy's OpenBLAS start with ``n`` threads: set ``OPENBLAS_NUM_THREADS`` when
    numpy is not imported yet and none of :data:`BLAS_THREAD_VARIABLES` is set.  Returns
    whether it was set (child processes inherit it)."""
    if "numpy" in sys.modules or any(v in os.environ for v in BLAS_THREAD_VARIABLES):
        return False
    os.environ["OPENBLAS_NUM_THREADS"] = str(int(n))
    return True


def add_vehicle_argument(parser: argparse.ArgumentParser) -> None:
    """Add the ``--vehicle FILE`` option shared by every command."""
    parser.add_argument("--vehicle", metavar="FILE", default=None,
                        help="vehicle TOML file (default: the embedded reference booster)")


class _CommandParser(_OneLineParser):
    """A sub-command's parser whose options are added when it is first used.

    ``add_arguments(parser)`` is called before the parser parses (the command runs, or
    ``rlvstab COMMAND --help``) or formats its help or usage, never for the commands
    that only appear in the list of ``rlvstab --help``.  ``blas_threads``: the command's
    ``BLAS_THREADS`` (:func:`limit_blas_threads` before it parses), or None."""

    def __init__(self, *args, add_arguments=None, blas_threads=None, **kwargs):
        super().__init__(*args, **kwargs)
        self._add_arguments = add_arguments
        self._blas_threads = blas_threads

    def add_command_arguments(self) -> None:
        """Add the command's options now (once)."""
        add, self._add_arguments = self._add_arguments, None
        if add is not None:
            add(self)

    def parse_known_args(self, args=None, namespace=None):  # noqa: D102 - argparse API
        if self._blas_threads is not None:   # this command runs: before numpy's import
            limit_blas_threads(self._blas_threads)
        self.add_command_arguments()
        return super().parse_known_args(args, namespace)

    def format_usage(self):  # noqa: D102 - argparse API
        self.add_command_arguments()
        return super().format_usage()

    def format_help(self):  # noqa: D102 - argparse API
        self.add_command_arguments()
        return super().format_help()


def _command_names(pkg) -> list[str]:
    """Names of the modules of package ``pkg`` (``.py`` files and sub-packages not
    starting with ``_``), sorted; a directory listing, as :func:`pkgutil.iter_modules`
    (which imports :mod:`inspect`, ~15 ms) gives for a package on disk."""
    names = set()
    for folder in pkg.__path__:
        try:
            entries = os.listdir(folder)
        except OSError:
            continue
        for entry in entries:
            stem, ext = os.path.splitext(entry)
            if entry.startswith("_") or not stem.isidentifier():
                continue
            if ext == ".py" or (not ext and os.path.isfile(
                    os.path.join(folder, entry, "__init__.py"))):
                names.add(stem)
    return sorted(names)


def _command_modules():
    import rlvstab.commands as pkg
    mods = []
    for name in _command_names(pkg):
        mod = importlib.import_module(f"rlvstab.commands.{name}")
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    order = getattr(pkg, "ORDER", [])
    mods.sort(key=lambda m: (order.index(m.NAME) if m.NAME in order else len(order), m.NAME))
    return mods


def build_parser(*, lazy: bool = False) -> argparse.ArgumentParser:
    """Build the top-level parser with every discovered sub-command.

    ``lazy``: a command's options are added when its parser is first used (what
    :func:`main` does, so that start-up imports only what the command that runs needs);
    by default every command's options are added now."""
    parser = _OneLineParser(
        prog="rlvstab",
        description="Flight mechanics, guidance and control benchmark of a reusable VTVL "
                    "booster: missions, control effectiveness, gains, trim, Monte-Carlo "
                    "and stability reports.",
    )
    parser.add_argument("--version", action="version", version=f"rlvstab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND",
                                parser_class=_CommandParser)
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP,
                           description=getattr(mod, "DESCRIPTION", mod.HELP),
                           add_arguments=mod.add_arguments,
                           blas_threads=getattr(mod, "BLAS_THREADS", None))
        if not lazy:
            p.add_command_arguments()
        p.set_defaults(_run=mod.run)
    return parser


def main(argv=None) -> int:
    """Entry point of the ``rlvstab`` console script."""
    parser = build_parser(lazy=True)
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
