"""``rlvstab.io_utils``: atomic writes get the umask's mode; JSON ends with a newline."""

from __future__ import annotations

import json
import os
import stat

import numpy as np
import pytest

from rlvstab.io_utils import atomic_write_bytes, atomic_write_text, write_json


@pytest.fixture
def umask():
    old = os.umask(0o022)
    yield lambda m: os.umask(m)
    os.umask(old)


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600),
                                        (0o002, 0o664)])
def test_new_and_replaced_files_get_0666_less_the_umask(tmp_path, umask, mask, mode):
    umask(mask)
    p = atomic_write_bytes(tmp_path / "a.bin", b"x")
    assert stat.S_IMODE(p.stat().st_mode) == mode
    os.chmod(p, 0o600)
    atomic_write_text(p, "y")                       # a replaced file too
    assert stat.S_IMODE(p.stat().st_mode) == mode and p.read_text() == "y"
    assert [q.name for q in tmp_path.iterdir()] == ["a.bin"]   # no temporary left


@pytest.mark.parametrize("indent", [None, 1, 2])
def test_json_ends_with_one_newline(tmp_path, indent):
    p = write_json(tmp_path / "d.json", {"a": np.arange(3), "b": float("nan")}, indent=indent)
    text = p.read_text()
    assert text.endswith("}\n") and not text.endswith("\n\n")
    assert json.loads(text) == {"a": [0, 1, 2], "b": None}
