"""Disk cache: objects stored and read back, LRU eviction under $RLVSTAB_CACHE_MAX_MB."""

from __future__ import annotations

import os

import pytest

from rlvstab.cache import DEFAULT_MAX_MB, DiskCache, cache_max_bytes, code_fingerprint
from rlvstab.errors import ConfigError


def test_object_round_trip_and_miss(tmp_path):
    disk = DiskCache(tmp_path)
    key = disk.key("stage", 1.5, {"a": [1, 2]})
    assert disk.load_object(key) is None
    disk.save_object(key, {"x": [1.0, 2.0]})
    assert disk.load_object(key) == {"x": [1.0, 2.0]}
    assert disk.key("stage", 1.5, {"a": [1, 3]}) != key        # another input, another key
    (tmp_path / key / "object.pkl").write_bytes(b"damaged")
    assert disk.load_object(key) is None                       # damaged entry: a miss


def test_the_code_fingerprint_follows_every_python_source(tmp_path):
    """Every ``*.py`` and ``*.toml`` under the package counts by its relative path and
    bytes (a changed simulator, an edited packaged parameter file: other keys); other
    files and the bytecode folders do not."""
    (tmp_path / "sim").mkdir()
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "sim" / "engine.py").write_text("dt = 0.01\n")
    first = code_fingerprint(tmp_path)
    assert code_fingerprint(tmp_path) == first and len(first) == 16
    (tmp_path / "notes.txt").write_text("not a source")
    (tmp_path / "sim" / "__pycache__").mkdir()
    (tmp_path / "sim" / "__pycache__" / "engine.py").write_text("stale")
    assert code_fingerprint(tmp_path) == first
    (tmp_path / "sim" / "engine.py").write_text("dt = 0.02\n")         # one byte changed
    changed = code_fingerprint(tmp_path)
    assert changed != first
    (tmp_path / "sim" / "engine.py").rename(tmp_path / "sim" / "kernel.py")  # renamed
    assert code_fingerprint(tmp_path) not in (first, changed)
    (tmp_path / "sim" / "kernel.py").rename(tmp_path / "sim" / "engine.py")
    assert code_fingerprint(tmp_path) == changed
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "closed_loop.toml").write_text("trim_margin = 0.8\n")
    with_data = code_fingerprint(tmp_path)
    assert with_data != changed
    (tmp_path / "data" / "closed_loop.toml").write_text("trim_margin = 0.7\n")  # edited
    assert code_fingerprint(tmp_path) not in (changed, with_data)


def test_lru_eviction_keeps_the_total_under_the_limit(tmp_path, monkeypatch):
    disk = DiskCache(tmp_path)
    blob = b"x" * 400_000
    for i, k in enumerate(("a", "b", "c")):
        disk.save_object(k, blob)
        os.utime(tmp_path / k, (1000 + i, 1000 + i))           # a oldest, c newest
    disk.load_object("a")                                      # a used last: now newest
    monkeypatch.setenv("RLVSTAB_CACHE_MAX_MB", "1.0")
    disk.save_object("d", blob)                                # 4 x 0.4 MB > 1 MB
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "d"]
    assert disk.size_bytes() <= 1_000_000


def test_entry_larger_than_the_limit_is_kept(tmp_path, monkeypatch):
    monkeypatch.setenv("RLVSTAB_CACHE_MAX_MB", "0.1")
    disk = DiskCache(tmp_path)
    disk.save_object("big", b"x" * 300_000)
    assert disk.load_object("big") == b"x" * 300_000


def test_size_limit_from_the_environment(monkeypatch):
    monkeypatch.delenv("RLVSTAB_CACHE_MAX_MB", raising=False)
    assert cache_max_bytes() == int(DEFAULT_MAX_MB * 1e6)
    monkeypatch.setenv("RLVSTAB_CACHE_MAX_MB", "250")
    assert cache_max_bytes() == 250_000_000
    for bad in ("0", "-5", "lots", "inf"):
        monkeypatch.setenv("RLVSTAB_CACHE_MAX_MB", bad)
        with pytest.raises(ConfigError, match="RLVSTAB_CACHE_MAX_MB"):
            cache_max_bytes()


def _compute_once_worker(folder, marker, delay_s):
    """One process asking for the same entry (module level: picklable for spawn)."""
    import time

    def compute():
        with open(marker, "a") as fh:
            fh.write(f"{os.getpid()}\n")
        time.sleep(delay_s)
        return {"value": 42.0, "pid": os.getpid()}
    return DiskCache(folder).get_or_compute("shared-entry", compute)


def test_get_or_compute_computes_once_among_processes(tmp_path):
    """Processes sharing a cache folder: the first computes under the entry's lock, the
    others wait for it and read its result (the report's workers and main process)."""
    import concurrent.futures as cf
    marker = tmp_path / "computed.txt"
    with cf.ProcessPoolExecutor(max_workers=3) as pool:
        results = list(pool.map(_compute_once_worker, [tmp_path / "cache"] * 3,
                                [marker] * 3, [0.5] * 3))
    assert len(marker.read_text().split()) == 1            # computed by one process
    assert results[0] == results[1] == results[2]          # the others read its result
    assert DiskCache(tmp_path / "cache").get_or_compute("shared-entry", dict) == results[0]


def test_get_or_compute_without_a_writable_folder_still_computes(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    disk = DiskCache(blocker / "cache")                    # cannot be created
    assert disk.get_or_compute("k", lambda: 3.5) == 3.5
    assert disk.load_object("k") is None


def test_mission_results_are_stored_whole(tmp_path):
    """A flight read back is the one computed, to the bit: every column (2-D ones too),
    the indicators and the metadata with their types."""
    import numpy as np

    from rlvstab.missions.results import MissionResult
    from rlvstab.sim.trajectory import Trajectory
    t = np.linspace(0.0, 1.0, 11)
    traj = Trajectory(t, {"x_m": np.sin(t) / 3.0, "r_m": np.outer(t, [1.0, 2.0, 3.0]) / 7.0},
                      {"ignition": 0.3}, [("burn", 0.3, 1.0)], {"mission": "drl"})
    res = MissionResult(traj, {"landed": True, "events": {"t": (1.0, 2.0)}},
                        {"latitude_rad": 0.1}, {"outcome": "landed", "seed": None})
    disk = DiskCache(tmp_path)
    disk.save("k", res)
    back = disk.load("k")
    assert back is not res
    assert set(back.trajectory.columns) == {"x_m", "r_m"}
    for k, v in res.trajectory.columns.items():
        assert back.trajectory.columns[k].tobytes() == v.tobytes()
    assert back.indicators == res.indicators and back.meta == res.meta
    assert back.indicators["events"]["t"] == (1.0, 2.0)     # a tuple stays a tuple
    disk.save("other", {"not": "a flight"})
    assert disk.load("other") is None                      # not a MissionResult: a miss


def test_busy_while_the_entry_is_locked(tmp_path):
    disk = DiskCache(tmp_path)
    assert not disk.busy("k") and not disk.has("k")
    with disk.locked("k"):
        assert disk.busy("k")                              # being computed
    assert not disk.busy("k")
    disk.save_object("k", 1)
    assert disk.has("k") and not disk.has("k", result=True)


def test_a_cache_that_does_not_wait_skips_only_the_outermost_busy_entry(tmp_path):
    """``wait=False`` (the report's flights flown ahead of their blocks): a flight another
    process is flying raises EntryBusy at once; what a flight needs on the way is waited
    for, not skipped."""
    from rlvstab.cache import EntryBusy
    holder, ahead = DiskCache(tmp_path), DiskCache(tmp_path, wait=False)
    with holder.locked("flight"):
        with pytest.raises(EntryBusy):
            ahead.get_or_compute("flight", lambda: 1.0)
    assert not ahead.has("flight")

    def flight():
        # the nested entry is free here; what matters is that it is asked for waiting
        return ahead.get_or_compute("plan", lambda: 2.0) + 1.0
    assert ahead.get_or_compute("flight", flight) == 3.0
    assert holder.load_object("plan") == 2.0 and ahead._depth == 0
