"""studies.flights: the one place that picks the simulator; the disk cache only stores."""

from __future__ import annotations

import numpy as np
import pytest

from rlvstab.cache import DiskCache, code_fingerprint
from rlvstab.errors import ConfigError
from rlvstab.studies import Store
from rlvstab.studies import flights


def test_unknown_attitude_is_a_config_error():
    with pytest.raises(ConfigError, match="allowed: perfect, closed-loop"):
        flights.fly(mission="drl", attitude="sideways")


def test_store_memoises_and_disk_round_trips(tmp_path):
    store, disk = Store(), DiskCache(tmp_path)
    a = flights.fly(mission="drl", store=store, disk=disk)
    assert flights.fly(mission="drl", store=store, disk=disk) is a
    assert store.hits == 1 and store.misses == 2     # the flight and its recovery plan
    b = flights.fly(mission="drl", disk=disk)      # a fresh memo: read from the disk
    assert b is not a and len(list(tmp_path.iterdir())) == 1
    np.testing.assert_array_equal(a.trajectory.time_s, b.trajectory.time_s)
    assert a.indicators == b.indicators


def test_disk_key_depends_on_every_input(tmp_path):
    import dataclasses
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions import load_mission
    disk, v, m = DiskCache(tmp_path), load_vehicle(), load_mission("drl")
    k = disk.key(v, m, "perfect", "none", None)
    heavier = dataclasses.replace(v, dry=dataclasses.replace(v.dry, mass_kg=v.dry.mass_kg + 1))
    assert disk.key(heavier, m, "perfect", "none", None) != k   # same input_hash, new key
    assert disk.key(v, m, "closed-loop", "none", None) != k
    assert disk.key(v, m, "perfect", "none", None) == k
    assert disk.fingerprint == code_fingerprint()
