"""Progress of a running campaign on stderr: a bar with rate and ETA, or plain lines."""

from __future__ import annotations

import math
import sys
import time

__all__ = ["format_duration", "Progress"]


def format_duration(seconds: float) -> str:
    """``'2 min 52 s'``, ``'45 s'``, ``'1 h 03 min'``."""
    if not math.isfinite(seconds):
        return "?"
    s = int(round(max(seconds, 0.0)))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s" if s % 60 else f"{s // 60} min"
    return f"{s // 3600} h {(s % 3600) // 60:02d} min"


class Progress:
    """Bar with rate and ETA on a TTY; plain periodic lines otherwise (stderr)."""

    def __init__(self, total: int, done: int, enabled: bool = True, stream=None,
                 interval_s: float | None = None):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.total, self.done, self.start_done = total, done, done
        self.t0 = time.monotonic()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval_s = interval_s if interval_s is not None else (0.2 if self.tty else 10.0)
        self._last = -math.inf

    def _text(self):
        elapsed = time.monotonic() - self.t0
        new = self.done - self.start_done
        rate = new / elapsed if elapsed > 0 and new else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        return rate, eta

    def update(self, done: int, force: bool = False):
        self.done = done
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last < self.interval_s:
            return
        self._last = now
        rate, eta = self._text()
        if self.tty:
            width = 30
            filled = int(width * self.done / max(self.total, 1))
            bar = "#" * filled + "." * (width - filled)
            self.stream.write(f"\rmontecarlo [{bar}] {self.done}/{self.total} runs, "
                              f"{rate:.1f} runs/s, ETA {format_duration(eta)}   ")
        else:
            self.stream.write(f"montecarlo: {self.done}/{self.total} runs, {rate:.1f} runs/s, "
                              f"ETA {format_duration(eta)}\n")
        self.stream.flush()

    def close(self):
        if self.enabled:
            self.update(self.done, force=True)
            if self.tty:
                self.stream.write("\n")
                self.stream.flush()


