"""Files of a campaign directory: ``campaign.json``, ``runs.jsonl`` and its lock.

``campaign.json``
    ``{"schema", "definition", "definition_hash", "rlvstab_version", "created_utc"}``,
    written first and atomically.
``runs.jsonl``
    one JSON object per line and per finished run, in completion order:
    ``{"run", "seed": {"entropy", "spawn_key"}, "inputs", "landed", "error",
    "indicators", "touchdown", "trajectory"}`` (plus any extra key ``run_one`` returns).
    Lines are written by the parent process only, each with one ``write`` followed by
    ``fsync``.
``summary.json``
    the statistics of :func:`rlvstab.campaign.stats.summarize_runs` over the runs sorted
    by index, plus the campaign identity (written when the campaign completes).
``montecarlo.lock``
    held (``flock``) while a process writes into the directory, removed when it ends
    (:mod:`rlvstab.campaign.lock`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping

from rlvstab.campaign.definition import Campaign, hash_definition
from rlvstab.campaign.lock import LOCK_FILE, DirLock
from rlvstab.errors import ConfigError

__all__ = ["RUNS_FILE", "CAMPAIGN_FILE", "SUMMARY_FILE", "LOCK_FILE", "SCHEMA", "dump_line",
           "read_runs", "load_runs", "inspect_out_dir", "stored_campaign", "DirLock"]

RUNS_FILE = "runs.jsonl"
CAMPAIGN_FILE = "campaign.json"
SUMMARY_FILE = "summary.json"
SCHEMA = "rlvstab.montecarlo/1"


def dump_line(record: dict) -> bytes:
    """One ``runs.jsonl`` line (compact JSON, newline-terminated, UTF-8)."""
    return (json.dumps(record, allow_nan=False, separators=(",", ":")) + "\n").encode("utf-8")


def read_runs(path) -> tuple[dict[int, dict], bool]:
    """Parse ``runs.jsonl``: ``({run: record}, truncated)``.

    An incomplete last line (an interrupted write) is ignored and reported by
    ``truncated``; a corrupt line elsewhere raises ConfigError.  A run recorded twice
    keeps its first record.
    """
    path = Path(path)
    records: dict[int, dict] = {}
    if not path.exists():
        return records, False
    data = path.read_bytes()
    lines = data.split(b"\n")
    truncated = False
    if lines and lines[-1] == b"":
        lines.pop()
    elif lines:  # no final newline: the last write did not complete
        truncated = True
        lines.pop()
    for i, raw in enumerate(lines):
        try:
            rec = json.loads(raw)
            k = int(rec["run"])
        except (ValueError, KeyError, TypeError):
            if i == len(lines) - 1 and not truncated:
                truncated = True
                continue
            raise ConfigError(f"line {i + 1} is not a run record; the file is corrupt",
                              source=str(path)) from None
        records.setdefault(k, rec)
    return records, truncated


def load_runs(out_dir) -> list[dict]:
    """All run records of a campaign directory, sorted by run index."""
    records, _ = read_runs(Path(out_dir) / RUNS_FILE)
    return [records[k] for k in sorted(records)]


def _diff_definitions(old: Mapping, new: Mapping) -> str:
    keys = sorted(set(old) | set(new))
    parts = [f"{k} {old.get(k)!r} -> {new.get(k)!r}" for k in keys if old.get(k) != new.get(k)]
    return "; ".join(parts) or "definition differs"


def stored_campaign(out_dir, flag: str = "--resume") -> Campaign:
    """The campaign stored in ``out_dir/campaign.json`` (to resume it).

    Raises
    ------
    ConfigError
        Naming ``flag`` and the folder, when it does not exist, is not a folder, holds no
        ``campaign.json`` or an unreadable one.
    """
    out_dir = Path(out_dir)
    allowed = f"allowed: the folder of an earlier campaign (it holds {CAMPAIGN_FILE})"
    if not out_dir.exists():
        raise ConfigError(f"folder {str(out_dir)!r} does not exist, so there is no campaign "
                          f"to resume; {allowed}, or leave out {flag} to start one",
                          source=flag, value=str(out_dir))
    cpath = out_dir / CAMPAIGN_FILE
    if not out_dir.is_dir() or not cpath.is_file():
        what = "is not a folder" if not out_dir.is_dir() else f"holds no {CAMPAIGN_FILE}"
        raise ConfigError(f"{str(out_dir)!r} {what}, so there is no campaign to resume; "
                          f"{allowed}", source=flag, value=str(out_dir))
    try:
        return Campaign.from_dict(json.loads(cpath.read_text(encoding="utf-8"))["definition"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"cannot read the stored campaign {cpath}: {exc}; {allowed}",
                          source=flag, value=str(out_dir)) from None


def inspect_out_dir(out_dir: Path, campaign: Campaign, resume: bool):
    """Read-only check of ``out_dir``; return ``(records, truncated)`` to resume from."""
    if not out_dir.exists():
        return {}, False
    if not out_dir.is_dir():
        raise ConfigError(f"{out_dir} is not a directory", source="--out", value=str(out_dir))
    cpath, rpath = out_dir / CAMPAIGN_FILE, out_dir / RUNS_FILE
    if not cpath.exists():
        if rpath.exists():
            raise ConfigError(f"{out_dir} holds {RUNS_FILE} but no {CAMPAIGN_FILE}, so its "
                              "campaign is "
                              "unknown; choose another --out", source="--out",
                              value=str(out_dir))
        return {}, False
    try:
        stored = json.loads(cpath.read_text(encoding="utf-8"))
        old_def = stored["definition"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"cannot read {cpath}: {exc}", source="--out",
                          value=str(out_dir)) from None
    new_def = campaign.to_dict()
    if hash_definition(old_def) != campaign.definition_hash():
        raise ConfigError(f"{out_dir} holds a different campaign "
                          f"({_diff_definitions(old_def, new_def)}); "
                          "choose another --out, or rerun with the same definition and "
                          "--resume", source="--out", value=str(out_dir))
    records, truncated = read_runs(rpath)
    if not resume:
        raise ConfigError(f"{out_dir} already holds this campaign ({len(records)} of "
                          f"{campaign.runs} "
                          "runs done); pass --resume to continue it, or choose another --out",
                          source="--out", value=str(out_dir))
    bad = [k for k in records if not 0 <= k < campaign.runs]
    if bad:
        raise ConfigError(f"{rpath} holds run {bad[0]} outside 0..{campaign.runs - 1}",
                          source="--out", value=str(out_dir))
    return records, truncated
