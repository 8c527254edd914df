"""The lock of a campaign directory: ``montecarlo.lock``, one writer at a time.

The lock is an exclusive ``flock`` on ``out_dir/montecarlo.lock``, which holds the PID and
host of its holder.  The holder removes the file when it releases the lock (at the end of
a campaign: finished, failed or interrupted), so a lock file left in a folder means its
holder was killed (SIGKILL, power cut); the next campaign takes it over and says so.  The
kernel drops the ``flock`` itself when the process ends, whatever ends it.
"""

from __future__ import annotations

import os
import socket
import time
from pathlib import Path
from typing import Callable

from rlvstab.errors import ConfigError

__all__ = ["LOCK_FILE", "DirLock", "pid_alive"]

LOCK_FILE = "montecarlo.lock"


def pid_alive(pid: int) -> bool:
    """True if a process ``pid`` exists on this host (``kill(pid, 0)``)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by another user
        return True
    except OSError:  # pragma: no cover - e.g. pid out of range
        return False
    return True


def _holder(fh) -> tuple[int | None, str | None]:
    """``(pid, host)`` written in the lock file (None where absent or unreadable)."""
    try:
        fh.seek(0)
        parts = fh.read().split()
    except OSError:  # pragma: no cover
        return None, None
    pid = int(parts[0]) if parts and parts[0].isdigit() else None
    return pid, (parts[1] if len(parts) > 1 else None)


def _same_file(path: Path, fh) -> bool:
    """True while ``path`` still names the file open in ``fh`` (not removed or replaced)."""
    try:
        a, b = os.stat(path), os.fstat(fh.fileno())
    except OSError:
        return False
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


class DirLock:
    """Exclusive lock of ``out_dir`` while a campaign writes there.

    Parameters
    ----------
    out_dir : Path
        The campaign directory (created by :meth:`acquire` if missing).
    timeout_s : float or None
        How long :meth:`acquire` waits for a live holder (None: until it ends).
    notify : callable, optional
        ``notify(line)`` receives the one-line notice of a stale lock taken over
        (default: nothing is said).

    On platforms without :mod:`fcntl` no locking is done.
    """

    def __init__(self, out_dir: Path, timeout_s: float | None,
                 notify: Callable[[str], None] | None = None):
        self.path = Path(out_dir) / LOCK_FILE
        self.timeout_s = timeout_s
        self.notify = notify
        self.fh = None

    def _say(self, pid: int | None, why: str) -> None:
        if self.notify is not None:
            self.notify(f"montecarlo: taking over the stale lock {self.path} of pid {pid} "
                        f"({why})")

    def acquire(self) -> None:
        """Take the lock; take over a stale one; wait or raise ConfigError if it is held
        by a live process."""
        try:
            import fcntl
        except ImportError:  # pragma: no cover - Windows
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        deadline = None if self.timeout_s is None else time.monotonic() + self.timeout_s
        host = socket.gethostname()
        suspect = None  # (pid, inode) of a held lock whose pid was seen not running
        while True:
            fh = open(self.path, "a+", encoding="utf-8")
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                pid, where = _holder(fh)
                dead = pid is not None and where in (None, host) and not pid_alive(pid)
                seen = (pid, os.fstat(fh.fileno()).st_ino) if dead else None
                if dead and seen == suspect and _same_file(self.path, fh):
                    # held, but not by its writer (e.g. a descendant kept the file open);
                    # seen twice, so not a new holder that has not written its pid yet
                    self._say(pid, "not running")
                    os.unlink(self.path)
                    fh.close()
                    continue
                suspect = seen
                fh.close()
                if (not dead and deadline is not None and time.monotonic() >= deadline):
                    raise ConfigError(f"{self.path.parent} is in use by another campaign "
                                      f"process (pid {pid if pid is not None else '?'}); wait "
                                      "for it to end or choose another --out", source="--out",
                                      value=str(self.path.parent)) from None
                time.sleep(0.2)
                continue
            if not _same_file(self.path, fh):  # its last holder removed it meanwhile
                fh.close()
                continue
            pid, _ = _holder(fh)
            fh.seek(0)
            fh.truncate()
            fh.write(f"{os.getpid()} {host}\n")
            fh.flush()
            if not _same_file(self.path, fh):  # taken over meanwhile: start again
                fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
                fh.close()
                continue
            if pid is not None:  # left by a holder that could not remove it (killed)
                self._say(pid, "no longer holds it" if pid_alive(pid) else "not running")
            self.fh = fh
            return

    def release(self) -> None:
        """Remove the lock file and release the lock (no-op if not held)."""
        if self.fh is None:
            return
        import fcntl
        try:
            if _same_file(self.path, self.fh):
                os.unlink(self.path)
        except OSError:  # pragma: no cover - the folder was removed meanwhile
            pass
        fcntl.flock(self.fh.fileno(), fcntl.LOCK_UN)
        self.fh.close()
        self.fh = None
