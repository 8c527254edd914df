"""Shared fixtures: locations of the reference data the validation tests read."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
#: NASA NESC check-case files shipped with the tests (public data, TM-2015-218675; see
#: ``tests/data/nesc/README.md`` for the citation).
NESC_DIR = Path(__file__).resolve().parent / "data" / "nesc"


@pytest.fixture(scope="session")
def nesc_dir() -> Path:
    """Folder of the NESC check-case files shipped under ``tests/data/nesc``."""
    if not NESC_DIR.is_dir():  # a broken checkout, not a user's normal machine
        pytest.fail(f"NESC check cases missing at {NESC_DIR}: they ship with the tests")
    return NESC_DIR


#: Test tiers by folder (``pytest -m unit`` runs the fast tier).
TIERS = ("unit", "integration", "validation", "cli")


def pytest_collection_modifyitems(config, items):
    """Mark every test with its tier, the name of the folder it lives in."""
    root = Path(__file__).resolve().parent
    for item in items:
        try:
            tier = Path(str(item.fspath)).resolve().relative_to(root).parts[0]
        except ValueError:
            continue
        if tier in TIERS:
            item.add_marker(getattr(pytest.mark, tier))
