"""Fixtures of the command-line tests."""

from __future__ import annotations

import os

import pytest


@pytest.fixture(scope="session")
def shared_cache_dir(tmp_path_factory):
    """One mission cache for the command-line tests of a session that do not test the
    cache itself (``$RLVSTAB_CACHE``).  Its entries are keyed on every input of a flight
    (vehicle, mission files, options, code), so a test reading a flight another test
    stored gets the flight it would have computed; the closed-loop DRL with the convex
    law (several closed-loop flights of the gain iteration) is then flown once per
    session instead of once per module.  The user's cache is left alone.

    Under pytest-xdist (the README's ``-n``) the workers of one session share the folder
    beside their own temporary ones: an entry is computed by one process under a lock on
    it (:meth:`rlvstab.cache.DiskCache.get_or_compute`) and read by the others, so the
    test modules of two workers do not each fly the closed loop."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        folder = tmp_path_factory.getbasetemp().parent / "cli-cache"
        folder.mkdir(exist_ok=True)
        return folder
    return tmp_path_factory.mktemp("cli-cache")


@pytest.fixture(scope="module")
def module_cache(shared_cache_dir):
    """Point ``$RLVSTAB_CACHE`` at the session's command-line cache for one test module
    (:func:`shared_cache_dir`)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("RLVSTAB_CACHE", str(shared_cache_dir))
    yield
    mp.undo()
