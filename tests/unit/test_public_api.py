"""The public API: every exported name resolves, and the study entry points are typed."""

from __future__ import annotations

import inspect

import pytest

import rlvstab


@pytest.mark.parametrize("name", rlvstab.__all__)
def test_every_exported_name_resolves(name):
    assert getattr(rlvstab, name) is not None


def test_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        rlvstab.nope  # noqa: B018


@pytest.mark.parametrize("func", [
    "rlvstab.studies.flights:fly", "rlvstab.studies.gains:load_result",
    "rlvstab.studies.gains:iterate", "rlvstab.studies.trim:trim_study",
    "rlvstab.studies.trim:trim_at_times", "rlvstab.studies.vehicle:summary",
])
def test_study_entry_points_have_type_hints(func):
    import importlib
    module, name = func.split(":")
    sig = inspect.signature(getattr(importlib.import_module(module), name))
    assert sig.return_annotation is not inspect.Signature.empty
    untyped = [p for p in sig.parameters.values()
               if p.annotation is inspect.Parameter.empty]
    assert not untyped, f"{func}: parameters without a type hint: {untyped}"
