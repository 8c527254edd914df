"""Studies: the one place that chooses and runs flights, schedules, trims and campaigns.

Layer above ``missions``, ``analysis`` and ``campaign`` (see ``tests/unit/test_layers.py``):
a caller (the CLI, the report, validation) asks a study for a result and passes the
:class:`~rlvstab.studies.store.Store` that memoises expensive intermediate results.  No
module-level caches: every memo lives in a store object the caller owns.
"""

from rlvstab.studies.store import Store, content_key

__all__ = ["Store", "content_key"]
