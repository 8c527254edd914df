"""Disk cache: objects stored and read back, LRU eviction under $RLVSTAB_CACHE_MAX_MB."""

from __future__ import annotations

import os

import pytest

from rlvstab.cache import DEFAULT_MAX_MB, DiskCache, cache_max_bytes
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
