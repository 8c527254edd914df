"""The kernels the report's workers compile ahead (issue 13, the first report after an
install) are the ones the flights call: one signature each."""

from __future__ import annotations

import pytest

from rlvstab.vehicle.compiled import numba_available

if not numba_available():
    pytest.skip("numba not installed", allow_module_level=True)


@pytest.mark.slow
def test_kernels_compiled_ahead_are_the_ones_the_flights_call(monkeypatch):
    """The report's workers compile the perfect-attitude and the closed-loop steps ahead
    (pipeline.compile_ahead) on arguments of their own; a closed-loop flight and a
    perfect-attitude flight then call those same signatures: each kernel has one."""
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions import attitude as attitude_mod
    from rlvstab.missions import booster_kernel as bk
    from rlvstab.missions import translational_kernel as tk
    from rlvstab.missions.config import load_mission
    from rlvstab.missions.laws import with_guidance
    from rlvstab.missions.runner import simulate_mission
    from rlvstab.reporting import pipeline
    from rlvstab.studies.schedules import simulate_closed_loop
    from rlvstab.studies.store import Store
    assert pipeline.COMPILED_AHEAD == ("translational", "booster")
    for kernel in pipeline.COMPILED_AHEAD:
        assert pipeline.compile_ahead(kernel, None, "drl")
    ahead = (set(tk._compiled().signatures), set(bk._compiled().signatures))
    vehicle, store = load_vehicle(), Store()
    mission = with_guidance(load_mission("drl"), "ctv-drag", "guidance")
    monkeypatch.setattr(attitude_mod, "use_compiled", lambda: True)
    simulate_mission(vehicle, mission, wind="severe", seed=3, store=store)
    simulate_closed_loop(vehicle, mission, schedule="perfect", store=store)
    assert len(ahead[0]) == len(ahead[1]) == 1
    assert set(tk._compiled().signatures) == ahead[0]
    assert set(bk._compiled().signatures) == ahead[1]
