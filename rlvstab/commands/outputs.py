"""Output paths of the commands, checked before any work starts.

A command that would write ``--json FILE`` or ``--out DIR`` at the end of a long run calls
:func:`check_output_path` first, so that a path that cannot be written fails at once as
one line (:class:`~rlvstab.errors.ConfigError`: exit code 2 in :mod:`rlvstab.cli`) instead
of a traceback after the work.  The check only looks (``os.stat``, ``os.access``, the mount
table): it creates nothing, so a refused path leaves nothing behind.
"""

from __future__ import annotations

import os
from pathlib import Path

from rlvstab.errors import ConfigError

__all__ = ["OUTPUT_KINDS", "check_output_flags", "check_output_path"]

#: What an output path names: a file to be written or a folder to be created (or reused).
OUTPUT_KINDS = ("file", "dir")

#: Kernel pseudo-file systems where nothing can be written (``mkdir /proc/x`` fails even for
#: root, although ``os.access`` says yes).
_PSEUDO_FS = frozenset({"proc", "sysfs", "devpts", "cgroup", "cgroup2", "debugfs", "tracefs",
                        "securityfs", "configfs", "pstore", "bpf", "fusectl", "efivarfs",
                        "binfmt_misc", "autofs", "nsfs"})

_WHAT = {"file": "a file", "dir": "a folder"}


def check_output_path(path, flag: str, kind: str = "file") -> Path:
    """Check that ``path`` can be written, before any work starts; create nothing.

    Parameters
    ----------
    path : str or os.PathLike
        The output path as given on the command line.
    flag : str
        The command-line flag it came from (``"--out"``, ``"--json"``), named by the error.
    kind : {'file', 'dir'}
        ``'file'``: a file to be written (an existing file is replaced; an existing
        folder is refused).  ``'dir'``: a folder to be created, or reused if it exists
        (an existing file is refused).

    Returns
    -------
    Path
        ``path`` as a :class:`~pathlib.Path` (not resolved).

    Raises
    ------
    ConfigError
        Naming ``flag``, the value and what is allowed, when: the path is empty; it is an
        existing folder where a file is expected (or an existing file where a folder is);
        a parent on the way is a file; the nearest existing folder (or the target itself)
        is not writable, or is on a read-only or kernel pseudo-file system (``/proc``).

    Examples
    --------
    >>> check_output_path("reports/run.json", "--json")             # doctest: +SKIP
    PosixPath('reports/run.json')
    >>> check_output_path("/proc/mc", "--out", kind="dir")          # doctest: +SKIP
    Traceback (most recent call last):
    ConfigError: --out: '/proc/mc' cannot be created: /proc is on the kernel file system
    'proc'; allowed: a folder path in a writable folder
    >>> check_output_path("notes.txt/sub", "--out", kind="dir")     # doctest: +SKIP
    Traceback (most recent call last):
    ConfigError: --out: 'notes.txt/sub' cannot be created: notes.txt is a file, not a
    folder; allowed: a folder path in a writable folder
    """
    if kind not in OUTPUT_KINDS:
        raise ValueError(f"kind must be one of {OUTPUT_KINDS}, got {kind!r}")
    text = os.fspath(path) if path is not None else ""
    allowed = f"{_WHAT[kind]} path in a writable folder"

    def refuse(why: str):
        return ConfigError(f"{text!r} {why}; allowed: {allowed}", source=flag, value=text)

    if not str(text).strip():
        raise refuse("is empty")
    target = Path(text)
    try:
        existing = _nearest_existing(target)
    except _NotAFolder as exc:
        raise refuse(f"cannot be created: {exc.args[0]} is a file, not a folder") from None
    except OSError as exc:
        raise refuse(f"cannot be used ({exc.strerror or exc})") from None
    if existing == target:
        _check_existing_target(target, kind, refuse)
        folder = target if kind == "dir" else (target.parent if target.parent != target
                                               else target)
    else:
        folder = existing
        if not folder.is_dir():
            raise refuse(f"cannot be created: {folder} is a file, not a folder")
    verb = "cannot be written" if existing == target else "cannot be created"
    fs = _filesystem_type(folder)
    if fs in _PSEUDO_FS:
        raise refuse(f"{verb}: {folder} is on the kernel file system {fs!r}")
    if not _writable(folder):
        raise refuse(f"{verb}: {folder} is not writable"
                     + (" (read-only file system)" if _read_only(folder) else ""))
    return target


def check_output_flags(args, *names: str) -> dict[str, Path]:
    """:func:`check_output_path` (a file) on each option of ``args`` that is given.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.
    names : str
        Attribute names of file-output options (``"json"``, ``"csv"``, ``"plot"``); the
        flag named by an error is ``--<name>`` with ``_`` as ``-``.  A name ``args`` does
        not have, or whose value is ``None``, is skipped.

    Returns
    -------
    dict
        ``{name: Path}`` of the options given.

    Raises
    ------
    ConfigError
        From :func:`check_output_path`, for the first unusable path.
    """
    checked = {}
    for name in names:
        value = getattr(args, name, None)
        if value is not None:
            checked[name] = check_output_path(value, "--" + name.replace("_", "-"))
    return checked


class _NotAFolder(Exception):
    """A parent of the target exists and is not a folder (its path in ``args[0]``)."""


def _nearest_existing(target: Path) -> Path:
    """``target`` if it exists, else its nearest existing ancestor (relative paths end at
    ``.``).  Raises :class:`_NotAFolder` if an existing ancestor is not a folder."""
    p = target
    while True:
        try:
            os.stat(p)
            return p
        except FileNotFoundError:
            pass
        except NotADirectoryError:  # a component above is a file: find which
            q = p.parent
            while q != q.parent and not q.exists():
                q = q.parent
            raise _NotAFolder(str(q)) from None
        parent = p.parent
        if parent == p:  # pragma: no cover - the root always exists
            return p
        if parent == Path(""):
            parent = Path(".")
        p = parent


def _check_existing_target(target: Path, kind: str, refuse) -> None:
    if kind == "file" and target.is_dir():
        raise refuse("is an existing folder, where a file is expected")
    if kind == "dir" and not target.is_dir():
        raise refuse("is an existing file, where a folder is expected")
    if kind == "file" and not _writable(target, folder=False):
        raise refuse("cannot be written: the file is not writable")


def _writable(path: Path, folder: bool = True) -> bool:
    mode = os.W_OK | (os.X_OK if folder else 0)
    eff = os.access in os.supports_effective_ids
    return os.access(path, mode, effective_ids=eff)


def _read_only(path: Path) -> bool:
    try:
        return bool(os.statvfs(path).f_flag & os.ST_RDONLY)
    except (OSError, AttributeError):  # pragma: no cover - no statvfs
        return False


def _filesystem_type(path: Path) -> str | None:
    """Type of the file system holding ``path`` (Linux ``/proc/self/mountinfo``), or None."""
    try:
        lines = Path("/proc/self/mountinfo").read_text(encoding="utf-8").splitlines()
        real = os.path.realpath(path)
    except OSError:
        return None
    best, fstype = "", None
    for line in lines:
        left, sep, right = line.partition(" - ")
        fields = left.split()
        if not sep or len(fields) < 5 or not right.split():
            continue
        mount = fields[4].replace("\\040", " ").replace("\\011", "\t").replace("\\134", "\\")
        inside = real == mount or real.startswith(mount.rstrip("/") + "/")
        if inside and len(mount) >= len(best):
            best, fstype = mount, right.split()[0]
    return fstype
