"""Fixtures of the command-line tests."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def module_cache(tmp_path_factory):
    """A private mission cache for one test module (``$RLVSTAB_CACHE``; a flight the
    module needs is simulated once, and the user's cache is left alone)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("RLVSTAB_CACHE", str(tmp_path_factory.mktemp("cache")))
    yield
    mp.undo()
