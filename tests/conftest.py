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
