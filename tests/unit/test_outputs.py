"""``rlvstab.commands.outputs.check_output_path``: an output path is refused before any
work (ConfigError naming the flag, the value and what is allowed) and nothing is created."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from rlvstab.commands.outputs import check_output_path
from rlvstab.errors import ConfigError


def _tree(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.fixture
def place(tmp_path, monkeypatch):
    (tmp_path / "notes.txt").write_text("x\n")
    (tmp_path / "old").mkdir()
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("path,kind", [
    ("new.json", "file"), ("notes.txt", "file"), ("a/b/c.json", "file"),
    ("mc", "dir"), ("old", "dir"), ("a/b/mc", "dir"), ("old/x.csv", "file"),
])
def test_writable_paths_pass_and_nothing_is_created(place, path, kind):
    before = _tree(place)
    assert check_output_path(path, "--out", kind) == Path(path)
    assert _tree(place) == before


@pytest.mark.parametrize("path,kind,why", [
    ("old", "file", "'old' is an existing folder, where a file is expected"),
    ("notes.txt", "dir", "'notes.txt' is an existing file, where a folder is expected"),
    ("notes.txt/sub", "dir", "cannot be created: notes.txt is a file, not a folder"),
    ("notes.txt/a/b.json", "file", "cannot be created: notes.txt is a file, not a folder"),
    ("/proc/rlvstab-x", "dir", "cannot be created: /proc is on the kernel file system 'proc'"),
    ("/proc/self/status", "file", "cannot be written: /proc/self is on the kernel file"),
    ("", "file", "'' is empty"),
])
def test_unusable_paths_name_the_flag_value_and_what_is_allowed(place, path, kind, why):
    before = _tree(place)
    with pytest.raises(ConfigError) as err:
        check_output_path(path, "--json", kind)
    text = str(err.value)
    what = "a file" if kind == "file" else "a folder"
    assert text.startswith("--json: ") and why in text
    assert text.endswith(f"; allowed: {what} path in a writable folder")
    assert err.value.source == "--json" and err.value.value == path
    assert _tree(place) == before


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0,
                    reason="root may write anywhere")
def test_a_folder_without_write_permission_is_refused(place):
    ro = place / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(ConfigError, match="cannot be created: ro is not writable"):
            check_output_path("ro/mc", "--out", "dir")
    finally:
        ro.chmod(0o755)


def test_kind_must_be_file_or_dir():
    with pytest.raises(ValueError):
        check_output_path("x", "--out", "folder")
