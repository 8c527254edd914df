"""Validation blocks: what they share to run once is what they would compute alone."""

from __future__ import annotations

import dataclasses

from rlvstab.config.loader import load_vehicle
from rlvstab.missions import load_mission
from rlvstab.missions.runner import plan_recovery
from rlvstab.studies.flights import fly


def test_terminal_variant_flies_the_same_with_the_mission_files_plan():
    """The cut-off rule and the finer step act in the last seconds of the recovery burn,
    after the pad is placed: a terminal-block variant flown to the mission file's recovery
    plan (planned once per mission) is the flight it makes planning its own."""
    v, m = load_vehicle(), load_mission("drl")
    rec = dataclasses.replace(m.recovery, cutoff_before_tf_s=0.5, terminal_window_s=3.0,
                              terminal_step_s=0.02)
    variant = m.replace(recovery=rec)
    own = fly(v, variant)
    shared = fly(v, variant, options={"plan": plan_recovery(v, m)})
    assert own.indicators == shared.indicators and own.pad == shared.pad
    for k, col in own.trajectory.columns.items():
        assert shared.trajectory.columns[k].tobytes() == col.tobytes(), k
