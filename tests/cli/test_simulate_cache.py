"""``rlvstab simulate`` reads the disk cache: a second identical command does not fly the
mission again (perfect and closed-loop attitude) and prints and writes exactly the same;
``RLVSTAB_CACHE=off`` flies every time and stores nothing."""

from __future__ import annotations

import pytest

from rlvstab.cli import main
from rlvstab.studies import flights


@pytest.fixture
def flown(monkeypatch):
    """Count the flights actually simulated (``flights._simulate`` calls)."""
    calls = []
    real = flights._simulate

    def counting(*a, **k):
        calls.append(a[2])          # the attitude mode
        return real(*a, **k)

    monkeypatch.setattr(flights, "_simulate", counting)
    return calls


def _simulate(capsys, folder, *argv):
    folder.mkdir()
    j, c = folder / "r.json", folder / "r.csv"
    assert main(["simulate", *argv, "--json", str(j), "--csv", str(c)]) == 0
    return capsys.readouterr().out, j.read_bytes(), c.read_bytes()


# the closed loop with ctv-drag: the convex law's iterated schedule flies it 6 times cold
@pytest.mark.parametrize("argv", [(), ("--attitude", "closed-loop", "--guidance", "ctv-drag"),
                                  ("--wind", "severe", "--seed", "3")],
                         ids=["perfect", "closed-loop", "severe-seed-3"])
def test_second_identical_simulate_reads_the_cache_same_output(tmp_path, monkeypatch,
                                                               capsys, flown, argv):
    cache = tmp_path / "cache"
    monkeypatch.setenv("RLVSTAB_CACHE", str(cache))
    cold = _simulate(capsys, tmp_path / "cold", *argv)
    # the closed loop's schedule is designed on the perfect-attitude flight, which it asks
    # of the same function (studies.flights.fly) within the command's memo
    expected = ["closed-loop", "perfect"] if "closed-loop" in argv else ["perfect"]
    assert flown == expected and len(list(cache.iterdir())) == 1
    warm = _simulate(capsys, tmp_path / "warm", *argv)
    assert flown == expected                    # not flown again
    assert warm == cold                         # table, JSON and CSV byte for byte


def test_a_different_input_is_a_different_entry(tmp_path, monkeypatch, capsys, flown):
    cache = tmp_path / "cache"
    monkeypatch.setenv("RLVSTAB_CACHE", str(cache))
    for seed in ("1", "2"):
        assert main(["simulate", "--wind", "light", "--seed", seed]) == 0
    assert len(flown) == 2 and len(list(cache.iterdir())) == 2


def test_cache_off_flies_every_time_and_stores_nothing(tmp_path, monkeypatch, capsys,
                                                       flown):
    monkeypatch.setenv("RLVSTAB_CACHE", "off")
    monkeypatch.setenv("HOME", str(tmp_path))   # the default folder would be under HOME
    for _ in range(2):
        assert main(["simulate"]) == 0
    assert len(flown) == 2 and list(tmp_path.iterdir()) == []
