"""Simulation result: time histories, events and phases (``Trajectory``)."""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rlvstab.errors import ConfigError
from rlvstab.io_utils import to_jsonable

__all__ = ["Trajectory"]

_MAGIC = "# rlvstab-trajectory v1"


@dataclass(frozen=True)
class Trajectory:
    """Time histories of a simulation.

    Parameters
    ----------
    time_s : numpy.ndarray
        Sample times, s, non-decreasing (a time may repeat at a state reset, e.g. stage
        separation: the first row is before, the second after the reset).
    columns : dict of str to numpy.ndarray
        One array per quantity, each with ``len(time_s)`` rows (names carry units).
    events : dict of str to float
        Time of (the first occurrence of) each event, s.
    phases : list of (str, float, float)
        ``(name, t_start_s, t_end_s)`` of each phase flown.
    meta : dict
        Run metadata (step, integrator, termination, seed, ...).
    """

    time_s: np.ndarray
    columns: dict
    events: dict = field(default_factory=dict)
    phases: list = field(default_factory=list)
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        t = np.asarray(self.time_s, dtype=float)
        if t.ndim != 1 or t.size == 0:
            raise ConfigError("time_s must be a non-empty 1-D array", key="time_s",
                              value=t.shape)
        if t.size > 1 and np.any(np.diff(t) < 0.0):
            raise ConfigError("time_s must be non-decreasing", key="time_s",
                              value=float(np.min(np.diff(t))))
        object.__setattr__(self, "time_s", t)
        cols = {}
        for name, col in self.columns.items():
            a = np.asarray(col)
            if a.shape[:1] != t.shape:
                raise ConfigError(f"column must have {t.size} rows like time_s", key=name,
                                  value=a.shape)
            cols[str(name)] = a
        object.__setattr__(self, "columns", cols)
        object.__setattr__(self, "events", {str(k): float(v) for k, v in self.events.items()})
        object.__setattr__(self, "phases", [(str(p[0]), float(p[1]), float(p[2]))
                                            for p in self.phases])
        object.__setattr__(self, "meta", dict(self.meta))

    # ------------------------------------------------------------------ access
    def __getitem__(self, name: str) -> np.ndarray:
        """Column ``name`` (``"t_s"`` or ``"time_s"`` give the time)."""
        if name in self.columns:
            return self.columns[name]
        if name in ("t_s", "time_s"):
            return self.time_s
        raise KeyError(f"no column {name!r}; available: {', '.join(self.columns)}")

    def __contains__(self, name: str) -> bool:
        return name in self.columns or name in ("t_s", "time_s")

    def __len__(self) -> int:
        return int(self.time_s.size)

    @property
    def names(self) -> list[str]:
        """Column names."""
        return list(self.columns)

    @property
    def t0_s(self) -> float:
        """First time, s."""
        return float(self.time_s[0])

    @property
    def tf_s(self) -> float:
        """Last time, s."""
        return float(self.time_s[-1])

    def at(self, t_s: float) -> dict:
        """All numeric columns linearly interpolated at ``t_s`` (plus ``"t_s"``).

        At a repeated time (state reset) the value after the reset is returned.

        Raises
        ------
        ConfigError
            If ``t_s`` is outside ``[t0, tf]``.
        """
        t = float(t_s)
        t0, tf = self.t0_s, self.tf_s
        if not (t0 <= t <= tf) or math.isnan(t):
            raise ConfigError(f"time {t!r} s is outside the trajectory's range "
                              f"[{t0}, {tf}] s", key="t_s", value=t)
        ts = self.time_s
        i = int(np.searchsorted(ts, t, side="right")) - 1
        i = min(max(i, 0), ts.size - 1)
        out = {"t_s": t}
        if i == ts.size - 1 or ts[i + 1] == ts[i]:
            for name, col in self.columns.items():
                out[name] = col[i].item() if col.ndim == 1 else col[i].copy()
            return out
        w = (t - ts[i]) / (ts[i + 1] - ts[i])
        for name, col in self.columns.items():
            if np.issubdtype(col.dtype, np.number) and not np.issubdtype(col.dtype,
                                                                          np.integer):
                v = col[i] + w * (col[i + 1] - col[i])
            else:  # integer codes / labels: the value of the segment's start
                v = col[i] if w < 1.0 else col[i + 1]
            out[name] = v.item() if np.ndim(v) == 0 else v
        return out

    def slice(self, t0_s: float, t1_s: float) -> "Trajectory":
        """Rows with ``t0_s <= t <= t1_s``, with the events and phases in that window."""
        t0, t1 = float(t0_s), float(t1_s)
        if not t1 >= t0:
            raise ConfigError(f"slice end must not be before its start {t0} s", key="t1_s",
                              value=t1)
        mask = (self.time_s >= t0) & (self.time_s <= t1)
        if not mask.any():
            raise ConfigError(f"no samples in [{t0}, {t1}] s; the trajectory covers "
                              f"[{self.t0_s}, {self.tf_s}] s", key="t_s", value=(t0, t1))
        phases = [(n, max(a, t0), min(b, t1)) for n, a, b in self.phases
                  if b >= t0 and a <= t1]
        return Trajectory(self.time_s[mask], {k: v[mask] for k, v in self.columns.items()},
                          {k: v for k, v in self.events.items() if t0 <= v <= t1},
                          phases, dict(self.meta))

    # ------------------------------------------------------------------ export
    def to_dict(self, as_lists: bool = False) -> dict:
        """Plain dictionary ``{"time_s", "columns", "events", "phases", "meta"}``.

        Parameters
        ----------
        as_lists : bool
            Give the arrays as Python lists (JSON-ready) instead of copies of the arrays.
        """
        conv = (lambda a: a.tolist()) if as_lists else (lambda a: a.copy())
        return {"time_s": conv(self.time_s),
                "columns": {k: conv(v) for k, v in self.columns.items()},
                "events": dict(self.events),
                "phases": [list(p) for p in self.phases],
                "meta": to_jsonable(self.meta, fallback=str) if as_lists
                else dict(self.meta)}

    def to_csv(self, path) -> Path:
        """Write the trajectory as CSV (atomically: temporary file, then ``os.replace``).

        The header lines starting with ``#`` hold the events, phases, metadata and column
        types as JSON, so that :meth:`from_csv` restores the object.  Values are written
        with ``repr`` precision (round trip exact).  Only 1-D columns are written.

        Returns
        -------
        pathlib.Path
            The path written.
        """
        path = Path(path)
        names = [k for k, v in self.columns.items() if v.ndim == 1]
        dtypes = {k: ("int" if np.issubdtype(self.columns[k].dtype, np.integer) else
                      "bool" if self.columns[k].dtype == bool else
                      "float" if np.issubdtype(self.columns[k].dtype, np.number) else "str")
                  for k in names}
        buf = io.StringIO()
        buf.write(_MAGIC + "\n")
        buf.write("# events: " + json.dumps(self.events) + "\n")
        buf.write("# phases: " + json.dumps([list(p) for p in self.phases]) + "\n")
        buf.write("# meta: " + json.dumps(to_jsonable(self.meta, fallback=str)) + "\n")
        buf.write("# dtypes: " + json.dumps(dtypes) + "\n")
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["t_s", *names])
        cols = [self.time_s.tolist()] + [self.columns[k].tolist() for k in names]
        for row in zip(*cols):
            w.writerow([repr(v) if isinstance(v, float) else v for v in row])
        from rlvstab.io_utils import atomic_write_text
        return atomic_write_text(path, buf.getvalue())

    @classmethod
    def from_csv(cls, path) -> "Trajectory":
        """Read a CSV written by :meth:`to_csv` (or any CSV with a ``t_s`` column).

        Raises
        ------
        ConfigError
            If the file is missing, has no ``t_s`` column or holds a non-numeric value in
            a numeric column.
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise ConfigError(f"cannot read trajectory CSV: {exc.strerror}",
                              source=str(path)) from exc
        header, body = {}, []
        for line in text.splitlines():
            if line.startswith("#"):
                key, _, val = line[1:].partition(":")
                if val.strip():
                    try:
                        header[key.strip()] = json.loads(val)
                    except json.JSONDecodeError:
                        pass
            elif line.strip():
                body.append(line)
        rows = list(csv.reader(body))
        if not rows or "t_s" not in rows[0]:
            raise ConfigError("trajectory CSV needs a header row with a 't_s' column",
                              source=str(path), key="t_s")
        names = rows[0]
        data = rows[1:]
        dtypes = header.get("dtypes", {})
        cols = {}
        for j, name in enumerate(names):
            raw = [r[j] for r in data]
            kind = dtypes.get(name, "float")
            try:
                if kind == "int":
                    cols[name] = np.array([int(v) for v in raw], dtype=np.int64)
                elif kind == "bool":
                    cols[name] = np.array([v == "True" for v in raw], dtype=bool)
                elif kind == "str":
                    cols[name] = np.array(raw, dtype=str)
                else:
                    cols[name] = np.array([float(v) for v in raw], dtype=float)
            except ValueError as exc:
                raise ConfigError(f"non-numeric value in column: {exc}", source=str(path),
                                  key=name) from exc
        t = cols.pop("t_s")
        return cls(time_s=t, columns=cols, events=header.get("events", {}),
                   phases=[tuple(p) for p in header.get("phases", [])],
                   meta=header.get("meta", {}))
