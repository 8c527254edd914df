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
    # the flight, its recovery pad and plan, the convex law's first plan (the default) and
    # its subproblems' index layouts (memory only)
    assert store.hits == 1 and store.misses == 4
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


def test_store_on_a_disk_cache_shares_the_persisted_kinds(tmp_path):
    """Two memos on one disk cache (two worker processes): a persisted kind (a recovery
    plan) is computed once and read by the other, a result of None included; other kinds
    stay in each memo; a memo sent to another process leaves its disk cache behind."""
    import pickle

    from rlvstab.studies.store import PERSISTED_KINDS
    disk, calls = DiskCache(tmp_path), []

    def compute(value):
        def run():
            calls.append(value)
            return value
        return run
    a, b = Store(disk=disk), Store(disk=disk)
    assert "recovery-plan" in PERSISTED_KINDS and "trim-limits" not in PERSISTED_KINDS
    plan = a.get("recovery-plan", ("drl", 1.0), compute({"lat": 0.5}))
    assert b.get("recovery-plan", ("drl", 1.0), compute({"lat": 9.9})) == plan
    assert a.get("convex-first-plan", ("drl",), compute(None)) is None   # infeasible
    assert b.get("convex-first-plan", ("drl",), compute("other")) is None
    a.get("trim-limits", (1,), compute(1.0))
    b.get("trim-limits", (1,), compute(2.0))
    assert calls == [{"lat": 0.5}, None, 1.0, 2.0]
    assert pickle.loads(pickle.dumps(a)).disk is None and a.disk is disk


def test_options_at_the_simulators_defaults_give_the_same_flight_key(tmp_path):
    """The report's closed-loop stage passes its design (w_n = 4, zeta = 0.8, the
    defaults), the validation blocks pass none: one key, one flight for both."""
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions import load_mission
    disk, v, m = DiskCache(tmp_path), load_vehicle(), load_mission("drl")
    assert flights.canonical_options("closed-loop", {"wn": 4.0, "zeta": 0.8}) == {}
    assert flights.canonical_options("closed-loop", {"wn": 4, "sigma_d_s": 0.2}) == {}
    assert flights.canonical_options("closed-loop", {"wn": 5.0, "zeta": 0.8}) == {"wn": 5.0}
    assert flights.canonical_options("perfect", {"pad": None}) == {"pad": None}
    design = flights.flight_key(disk, v, m, "closed-loop", options={"wn": 4.0, "zeta": 0.8})
    assert design == flights.flight_key(disk, v, m, "closed-loop")
    assert design != flights.flight_key(disk, v, m, "closed-loop", options={"wn": 5.0})


def test_the_schedule_design_takes_the_memos_perfect_flight(monkeypatch):
    """default_schedule designs on the perfect-attitude flight of studies.flights.fly (the
    store's memo): a flight the caller flew already is not flown again."""
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions import load_mission
    from rlvstab.studies import schedules
    flown, used = [], []

    class Flight:
        pass

    def fake_simulate(vehicle, mission, attitude, wind, seed, options, store=None):
        flown.append(attitude)
        return Flight()

    def fake_history(vehicle, result, c_n_alpha="difference"):
        used.append(result)
        raise RuntimeError("designed")
    monkeypatch.setattr(flights, "_simulate", fake_simulate)
    monkeypatch.setattr(schedules, "mu_alpha_history", fake_history)
    store, v, m = Store(), load_vehicle(), load_mission("drl")
    first = flights.fly(v, m, store=store)
    with pytest.raises(RuntimeError, match="designed"):
        schedules.default_schedule(v, m, store=store)
    assert flown == ["perfect"] and used == [first]
